#include "strategies.h"

#include <string>
#include <vector>

#include "mmt/core/error.h"

namespace mmt::track {

namespace {

struct StrategyInfo {
  const char* name;
  const char* description;
  Settings settings;
};

// Every strategy: a name, a line, and the value of each setting (Settings' order: hierarchical,
// polish, limb_refine, ceres, plane, color). A new strategy is a new row.
const std::vector<StrategyInfo>& Strategies() {
  static const std::vector<StrategyInfo> s = {
      {"hierarchical",
       "the paper's order: torso base, then each limb (shoulder/hip from the upper part, elbow/knee from the lower, "
       "then both together), a short polish of all 22; "
       "silhouette + hull point-to-plane + colour; hand-written Levenberg-Marquardt",
       {true, true, true, false, true, true}},
      {"hierarchical_strict",
       "the paper's order only: torso, then per limb the ball joint from the upper part and the hinge from the lower part",
       {true, false, false, false, true, true}},
      {"all_at_once", "all 22 DOFs together from the prediction; hand-written Levenberg-Marquardt", {false, false, false, false, true, true}},
      {"hierarchical_nocolor", "hierarchical without the colour term", {true, true, true, false, true, false}},
      {"hierarchical_point", "hierarchical with point-to-point hull correspondences", {true, true, true, false, false, true}},
      {"hierarchical_ceres", "hierarchical, every stage solved by Ceres (trust region with bounds)", {true, true, true, true, true, true}},
      {"all_at_once_ceres", "all 22 DOFs together, solved by Ceres", {false, false, false, true, true, true}},
  };
  return s;
}

const StrategyInfo* FindStrategy(const std::string& name) {
  for (const auto& s : Strategies())
    if (name == s.name) return &s;
  return nullptr;
}

std::string StrategyNames() {
  std::string known;
  for (const auto& s : Strategies()) known += std::string(known.empty() ? "" : ", ") + s.name;
  return known;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> ListTrackStrategies() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& s : Strategies()) out.emplace_back(s.name, s.description);
  return out;
}

std::vector<TrackSettingInfo> ListTrackSettings() {
  return {
      {"schedule", "hierarchical | all", "--schedule", "torso first, then each limb, or all 22 DOFs at once"},
      {"polish", "0 | 1", "", "a short joint polish of all 22 DOFs after the limbs (hierarchical only; fixed by the strategy)"},
      {"limb_refine", "0 | 1", "", "each limb's two joints refined together after one by one (fixed by the strategy)"},
      {"solver", "lm | ceres", "--solver", "hand-written Levenberg-Marquardt on the normal equations, or Ceres (trust region with bounds)"},
      {"correspondence", "plane | point", "--correspondence", "hull correspondences point-to-plane or point-to-point"},
      {"color", "0 | 1", "--color", "the colour term (model points' colours in the cameras that see them)"},
  };
}

std::string TrackStrategyHelp() { return "strategy (" + StrategyNames() + "; --list describes them)"; }

void CheckTrackStrategy(const std::string& name) {
  if (!FindStrategy(name)) throw Error("track: unknown strategy '" + name + "' (known: " + StrategyNames() + ")");
}

std::vector<std::pair<std::string, std::string>> RequestedTrackSettings(const TrackOptions& o) {
  std::vector<std::pair<std::string, std::string>> r = {{"strategy", o.strategy}};
  if (!o.schedule.empty()) r.emplace_back("schedule", o.schedule);
  if (!o.solver.empty()) r.emplace_back("solver", o.solver);
  if (!o.correspondence.empty()) r.emplace_back("correspondence", o.correspondence);
  if (o.use_color >= 0) r.emplace_back("color", o.use_color ? "1" : "0");
  return r;
}

Settings ResolveSettings(const TrackOptions& o) {
  CheckTrackStrategy(o.strategy);
  Settings s = FindStrategy(o.strategy)->settings;
  if (!o.solver.empty()) {
    if (o.solver != "lm" && o.solver != "ceres") throw Error("track: solver must be lm or ceres, not '" + o.solver + "'");
    s.ceres = o.solver == "ceres";
  }
  if (!o.schedule.empty()) {
    if (o.schedule != "hierarchical" && o.schedule != "all") throw Error("track: schedule must be hierarchical or all, not '" + o.schedule + "'");
    s.hierarchical = o.schedule == "hierarchical";
  }
  if (!o.correspondence.empty()) {
    if (o.correspondence != "plane" && o.correspondence != "point")
      throw Error("track: correspondence must be plane or point, not '" + o.correspondence + "'");
    s.plane = o.correspondence == "plane";
  }
  if (o.use_color >= 0) s.color = o.use_color != 0;
  return s;
}

}  // namespace mmt::track
