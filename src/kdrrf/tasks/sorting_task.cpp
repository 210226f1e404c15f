#include "kdrrf/tasks/sorting_task.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

namespace kdrrf {
namespace {

double hingeSquared(double t) { return t > 0 ? t * t : 0.0; }

}  // namespace

SortingTask::SortingTask(const Scene& scene, const SortingParams& params) : params_(params) {
  std::map<int, std::vector<int>> by_class;
  for (size_t j = 0; j < scene.objects.size(); ++j) {
    by_class[scene.objects[j].class_id].push_back(static_cast<int>(j));
    size_x_.push_back(scene.objects[j].size_x);
    size_y_.push_back(scene.objects[j].size_y);
  }
  if (by_class.size() < 2)
    throw std::invalid_argument(
        fmt::format("task 'sorting': needs objects of at least two classes, the scene has {}", by_class.size()));
  // rho_i = mean half edge * sqrt(n_i): the radius about the centroid that a square packing of the
  // class's objects needs; R_i = rho_i + largest half diagonal bounds the class's footprints.
  for (const auto& [id, members] : by_class) {
    ClassInfo c;
    c.class_id = id;
    c.members = members;
    double half_edge = 0, half_diag = 0;
    for (int j : members) {
      half_edge += (size_x_[j] + size_y_[j]) / 4;
      half_diag = std::max(half_diag, std::hypot(size_x_[j], size_y_[j]) / 2);
    }
    half_edge /= static_cast<double>(members.size());
    c.rho = half_edge * std::sqrt(static_cast<double>(members.size()));
    c.enclosing_radius = c.rho + half_diag;
    classes_.push_back(std::move(c));
  }
}

std::vector<Point2> SortingTask::centroids(const State& q) const {
  std::vector<Point2> c(classes_.size(), Point2::Zero());
  for (size_t i = 0; i < classes_.size(); ++i) {
    for (int j : classes_[i].members) c[i] += Point2(q.object(j).x, q.object(j).y);
    c[i] /= static_cast<double>(classes_[i].members.size());
  }
  return c;
}

std::vector<Polygon2> SortingTask::classHulls(const State& q) const {
  std::vector<Polygon2> hulls;
  hulls.reserve(classes_.size());
  std::vector<Point2> corners;
  for (const ClassInfo& c : classes_) {
    corners.clear();
    for (int j : c.members) {
      const auto r = rectangleCorners(q.object(j), size_x_[j], size_y_[j]);
      corners.insert(corners.end(), r.begin(), r.end());
    }
    hulls.push_back(convexHull(corners));
  }
  return hulls;
}

double SortingTask::minHullDistance(const State& q) const {
  const std::vector<Polygon2> hulls = classHulls(q);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < hulls.size(); ++i)
    for (size_t k = i + 1; k < hulls.size(); ++k) best = std::min(best, convexPolygonDistance(hulls[i], hulls[k]));
  return best;
}

bool SortingTask::goal(const State& q, const Pose2&) const {
  const std::vector<Polygon2> hulls = classHulls(q);
  for (size_t i = 0; i < hulls.size(); ++i)
    for (size_t k = i + 1; k < hulls.size(); ++k)
      if (convexPolygonDistance(hulls[i], hulls[k]) < params_.eps_d) return false;
  return true;
}

double SortingTask::heuristic(const State& q, const Pose2&) const {
  const std::vector<Point2> c = centroids(q);
  double compact = 0, separate = 0;
  for (size_t i = 0; i < classes_.size(); ++i) {
    for (int j : classes_[i].members) {
      const Point2 p(q.object(j).x, q.object(j).y);
      compact += hingeSquared((p - c[i]).norm() - classes_[i].rho);
    }
    for (size_t k = i + 1; k < classes_.size(); ++k) {
      const double needed = params_.eps_d + classes_[i].enclosing_radius + classes_[k].enclosing_radius;
      separate += hingeSquared(needed - (c[i] - c[k]).norm());
    }
  }
  return params_.w_compact * compact + params_.w_separate * separate;
}

std::vector<Eigen::Vector3d> SortingTask::objectGradients(const State& q, const Pose2&) const {
  std::vector<Eigen::Vector3d> grad(q.numObjects(), Eigen::Vector3d::Zero());
  const std::vector<Point2> c = centroids(q);
  // dh/dc_i of the separation term, collected per class, then spread over the members
  // (dc_i/dp_j = I / n_i). A unit vector is taken as 0 where its distance vanishes.
  std::vector<Point2> d_centroid(classes_.size(), Point2::Zero());
  for (size_t i = 0; i < classes_.size(); ++i) {
    for (size_t k = i + 1; k < classes_.size(); ++k) {
      const Point2 v = c[i] - c[k];
      const double d = v.norm();
      const double needed = params_.eps_d + classes_[i].enclosing_radius + classes_[k].enclosing_radius;
      if (d <= 0 || d >= needed) continue;
      const Point2 g = -params_.w_separate * 2 * (needed - d) * v / d;
      d_centroid[i] += g;
      d_centroid[k] -= g;
    }
  }
  for (size_t i = 0; i < classes_.size(); ++i) {
    const ClassInfo& cls = classes_[i];
    const double n = static_cast<double>(cls.members.size());
    // Compactness: d/dp_j sum_m phi(e_m) = phi'(e_j) u_j - (1/n) sum_m phi'(e_m) u_m.
    Point2 mean_term = Point2::Zero();
    std::vector<Point2> own(cls.members.size(), Point2::Zero());
    for (size_t m = 0; m < cls.members.size(); ++m) {
      const Point2 r = Point2(q.object(cls.members[m]).x, q.object(cls.members[m]).y) - c[i];
      const double len = r.norm();
      if (len <= cls.rho) continue;  // hinge inactive (also covers len == 0)
      own[m] = params_.w_compact * 2 * (len - cls.rho) * r / len;
      mean_term += own[m];
    }
    mean_term /= n;
    for (size_t m = 0; m < cls.members.size(); ++m)
      grad[cls.members[m]].head<2>() = own[m] - mean_term + d_centroid[i] / n;
  }
  return grad;
}

}  // namespace kdrrf
