#include "kdrrf/bench/trial.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/model/random.h"
#include "kdrrf/planners/planner_registry.h"

namespace kdrrf::bench {
namespace {

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

// The seed of a trial's random streams: the scene seed mixed with the task's name.
std::uint64_t trialSeed(const std::string& task, std::uint64_t scene_seed) {
  return deriveSeed(scene_seed, fnv1a(task));
}

}  // namespace

std::string physicsSuffix(const GeneratorOptions& scene) {
  std::string out;
  if (scene.friction_cone == FrictionCone::Elliptic) out += "@elliptic";
  if (scene.robot_friction != GeneratorOptions{}.robot_friction) out += fmt::format("@robot-mu{}", scene.robot_friction);
  return out;
}

std::string trialKey(const std::string& suite, const std::string& task, const std::string& planner,
                     std::uint64_t scene_seed) {
  return fmt::format("{}/{}/{}/seed-{}", suite, task, planner, scene_seed);
}

std::string Trial::key() const {
  const std::string label = variant.empty() ? planner : variant;
  return trialKey(suite, task,
                  label + physicsSuffix(scene) +
                      (executor == ExecutorKind::Full ? "@full" : "") + (perception != "gaussian" ? "@" + perception : "") +
                      (smooth ? "@smooth" : ""),
                  scene_seed);
}

std::uint64_t Trial::plannerSeed() const { return deriveSeed(trialSeed(task, scene_seed), 0); }

std::uint64_t Trial::executorSeed() const { return deriveSeed(trialSeed(task, scene_seed), 1); }

nlohmann::json toJson(const GeneratorOptions& o) {
  nlohmann::json j = {{"setup", o.setup},
                      {"num_objects", o.num_objects},
                      {"num_classes", o.num_classes},
                      {"num_obstacles", o.num_obstacles}};
  if (!o.task_params.empty()) j["task_params"] = o.task_params;
  // Only when not the default, so that the fingerprints of the trials run before it are unchanged.
  if (o.friction_cone != FrictionCone::Pyramidal) j["friction_cone"] = toString(o.friction_cone);
  if (o.robot_friction != GeneratorOptions{}.robot_friction) j["robot_friction"] = o.robot_friction;
  return j;
}

nlohmann::json toJson(const ExecutorPerturbation& p) {
  return {{"friction_spread", p.friction_spread}, {"mass_spread", p.mass_spread},
          {"size_spread", p.size_spread},         {"position_noise", p.position_noise},
          {"yaw_noise", p.yaw_noise},             {"disturbance_period", p.disturbance_period},
          {"disturbance_speed", p.disturbance_speed}};
}

nlohmann::json Trial::settings() const {
  nlohmann::json s = {{"suite", suite},
                       {"task", task},
                       {"planner", planner},
                       {"variant", variant},
                       {"scene_seed", scene_seed},
                       {"scene", toJson(scene)},
                       {"budget_s", budget_s},
                       {"params", params.toJson()},
                       {"perturbation", toJson(perturbation)}};
  // Only when not the default, so that the fingerprints of simple-executor trials are unchanged.
  if (executor != ExecutorKind::Simple) s["executor"] = toString(executor);
  if (perception != "gaussian") s["perception"] = perception;
  if (smooth) s["smooth"] = true;
  return s;
}

std::string Trial::fingerprint() const { return fmt::format("{:016x}", fnv1a(settings().dump())); }

std::vector<Trial> planTrials(const Suite& suite, const TrialRequest& request) {
  if (!(request.budget_scale > 0)) throw std::invalid_argument("--budget-scale must be positive");
  std::vector<const SuiteTask*> tasks;
  if (request.tasks.empty()) {
    for (const SuiteTask& t : suite.tasks) tasks.push_back(&t);
  } else {
    // Suite order, whatever the order on the command line, so the trial list is canonical.
    for (const std::string& name : request.tasks) suiteTask(suite, name);
    for (const SuiteTask& t : suite.tasks)
      for (const std::string& name : request.tasks)
        if (t.task == name) {
          tasks.push_back(&t);
          break;
        }
  }
  // A planner named twice runs once.
  std::vector<std::string> planners;
  for (const std::string& p : request.planners.empty() ? suite.planners : request.planners)
    if (std::find(planners.begin(), planners.end(), p) == planners.end()) planners.push_back(p);
  const int trials = request.trials > 0 ? request.trials : suite.trials;

  for (const std::string& name : planners)
    if (!findVariant(suite, name) && std::find(plannerNames().begin(), plannerNames().end(), name) == plannerNames().end())
      throw std::invalid_argument(fmt::format("unknown planner '{}' (known: {}{}{})", name, fmt::join(plannerNames(), ", "),
                                              suite.variants.empty() ? "" : "; variants of this suite: ",
                                              fmt::join(suite.planners, ", ")));

  // The parameters of a planner or variant on a task, the suite's and the user's overrides applied.
  const auto paramsOf = [&](const std::string& planner, const SuiteVariant* variant, const std::string& task) {
    ParamSet p = plannerParams(planner, task);
    if (variant) {
      for (const std::string& a : variant->params) p.setAssignment(a);
      const ParamSet reference = variant->reference_planner.empty() ? p : plannerParams(variant->reference_planner, task);
      for (const std::string& name : variant->reference_params) p.set(name, reference.text(name));
    }
    for (const std::string& a : suite.params) p.setAssignment(a);
    for (const std::string& a : request.params) p.setAssignment(a);
    return p;
  };

  std::vector<Trial> out;
  for (const SuiteTask* t : tasks) {
    // Parameters once per planner and task: errors surface before anything runs.
    std::vector<ParamSet> params;
    std::vector<std::string> bases, variants;
    for (const std::string& name : planners) {
      const SuiteVariant* v = findVariant(suite, name);
      bases.push_back(v ? v->planner : name);
      variants.push_back(v ? name : "");
      params.push_back(paramsOf(bases.back(), v, t->task));
      // A variant that changes nothing on this task would repeat its planner's trials.
      if (v && params.back().toJson() == paramsOf(v->planner, nullptr, t->task).toJson()) {
        params.pop_back(), bases.pop_back(), variants.pop_back();
      }
    }
    for (int i = 0; i < trials; ++i) {
      for (size_t k = 0; k < params.size(); ++k) {
        Trial trial;
        trial.suite = suite.name;
        trial.task = t->task;
        trial.planner = bases[k];
        trial.variant = variants[k];
        trial.index = i;
        trial.scene_seed = request.first_seed + static_cast<std::uint64_t>(i);
        trial.scene = t->scene;
        trial.scene.friction_cone = request.friction_cone;
        trial.scene.robot_friction = request.robot_friction;
        trial.budget_s = t->budget_s * request.budget_scale;
        trial.params = params[k];
        trial.perturbation = suite.perturbation;
        trial.executor = request.executor;
        trial.perception = request.perception;
        trial.smooth = request.smooth;
        out.push_back(std::move(trial));
      }
    }
  }
  return out;
}

}  // namespace kdrrf::bench
