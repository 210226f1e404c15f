// The settings of transit planning and of leaving a contact (TransitPlanner, ContactExit).
#pragma once

namespace kdrrf {

// Which way a transit start that touches objects separates from them (transit_separation).
enum class SeparationAxis {
  Sum,     // the unit sum of the contact normals
  Widest,  // the direction that opens the least-opened contact fastest (widestOpening)
};

// The members of the planner's parameters named transit_* are declared in
// planners/planner_parameters.cpp, and their initialisers here are those parameters' defaults; the
// other members are fixed settings of the transit planner.
struct TransitParams {
  long transit_iterations = 2000;      // RRT-Connect iterations per ExistsPath query
  double check_resolution = 0.02;      // rad (joint-space L2) between checked states while planning
  double final_check_resolution = 0.005;  // rad, dense re-check of the returned path
  int shortcut_attempts = 40;          // random shortcuts tried on a found path
  double retreat_height = 0.08;        // m, straight-up retreat when backing off is impossible
  double backoff_step = 0.005;         // m, increments of the horizontal back-off from touched objects
  double backoff_max = 0.03;           // m, the farthest the tool backs off before lifting
  // m: a transit start backs off (within backoff_max) until no object is this close beside the
  // arm (nearObjects), a free start this close to one too; where one is also this close under the
  // palm, the back-off rises at 45 degrees. Where that cannot be had, it ends where the arm first
  // touches nothing. A root this close to an object is rejected (isClear). The executor's objects
  // are not quite where the planner sees them, so a hand the model sees just clear may still drag
  // them (ours). 0: back off only from contact, until free; roots free as the paper's Q^R_free.
  double transit_clearance = 0;
  // m, 0 = off: a start that touches objects first moves this far straight out of every contact
  // (separate()), then backs off as above: fingers that slide along the face they touch faster
  // than they open it drag the box.
  double transit_separation = 0.002;
  // Sum: taken only where it is within 45 degrees of each normal, with straight up where an object
  // is within transit_clearance under the palm. Widest: within 45 degrees of every contact (each
  // opens at least as fast as it slips), coming within half its gap of no untouched object, at
  // transit_separation, else at half or a quarter of it; else (fingers wedged between boxes) within
  // 84 degrees, opening each at a tenth of the speed or more. An object within transit_clearance
  // under the palm counts as a contact straight up.
  SeparationAxis transit_separation_axis = SeparationAxis::Widest;
  // m, 0 = off: how far the executor's objects may be from where the model has them (observation
  // noise, larger or taller boxes). The start's separation opens every object within this distance
  // of the arm as if it touched it (normal: the pair's separating axis), and an object whose top is
  // within it below a hand geom, within it sideways too, counts as under the palm (nearObjects).
  double transit_contact_margin = 0.008;
  double leave_distance = 0.05;        // m, the longest line out of a static contact (leaveStaticContact)
  // Where a start that is not free has neither a back-off nor a straight-up retreat, one
  // joint-space line to the tool upright, a little higher and drawn in towards the base
  // (uprightNearby): a push stopped at a joint limit leaves the hand tilted, and no other transit
  // starts from there.
  bool transit_upright_recovery = true;
  // The executed path (executedPath): lift by transit_lift above the higher end, move across,
  // descend; a second try at twice the height clears the scene's obstacles.
  bool lift_move_descend = true;
  double transit_lift = 0.08;          // m, above the push height: clears the objects' tops
  double waypoint_spacing = 0.02;      // m of tool travel between the primitive's IK waypoints
  // 0 = off: how many times a tool line's step may be halved where the IK's next waypoint jumps
  // too far from the last (appendToolLine), as it does by the base where the arm is folded.
  int transit_line_refinement = 4;
  int executed_shortcut_attempts = 300;  // shortcuts of an RRT-Connect path that is executed
};

}  // namespace kdrrf
