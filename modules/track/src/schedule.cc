// The tracker's schedule (schedule.h).

#include "schedule.h"

#include <algorithm>

#include "mmt/core/parallel.h"
#include "solvers.h"

namespace mmt::track {

std::vector<Stage> ScheduleStages(const Settings& settings, const std::array<bool, kNumParts>& frozen) {
  std::vector<Stage> out;
  auto all = [&] {
    Stage st;
    for (int d = 0; d < kNumDof; ++d) st.dofs.push_back(d);
    st.parts.fill(true);
    return st;
  };
  if (!settings.hierarchical) {
    out.push_back(all());
  } else {
    Stage torso;
    for (int d = 0; d < 6; ++d) torso.dofs.push_back(d);
    torso.parts[body::kTorso] = true;
    out.push_back(torso);
    // Per limb: the ball joint from the whole limb (the lower part moving with it), then the
    // hinge from the lower part, then (unless strict) both joints together.
    for (int l = 0; l < 4; ++l) {
      const body::JointInfo& ball = body::JointTable(2 * l);
      const body::JointInfo& hinge = body::JointTable(2 * l + 1);
      Stage a, b, both;
      for (int k = 0; k < 3; ++k) a.dofs.push_back(ball.pose_offset + k);
      a.parts[ball.child_part] = a.parts[hinge.child_part] = true;
      b.dofs.push_back(hinge.pose_offset);
      b.parts[hinge.child_part] = true;
      both.dofs = a.dofs;
      both.dofs.push_back(hinge.pose_offset);
      both.parts = a.parts;
      out.push_back(a);
      out.push_back(b);
      out.push_back(settings.limb_refine ? both : Stage{});
    }
    if (settings.polish) out.push_back(all());
  }
  // Parts no camera sees keep their DOFs (the prediction).
  for (Stage& st : out) {
    std::vector<int> keep;
    for (int d : st.dofs) {
      int part = -1;
      for (int j = 0; j < body::kNumJoints; ++j) {
        const body::JointInfo& info = body::JointTable(j);
        if (d >= info.pose_offset && d < info.pose_offset + info.dof) part = info.child_part;
      }
      if (part >= 0 && frozen[part]) continue;
      keep.push_back(d);
    }
    st.dofs = keep;
    for (int p = 0; p < kNumParts; ++p)
      if (frozen[p]) st.parts[p] = false;
  }
  return out;
}

int FitSchedule(const Objective& objective, body::Pose* q, int iterations_scale, const std::array<bool, kNumParts>& frozen,
                const std::vector<uint32_t>* visible_at_start) {
  const TrackOptions& o = objective.options();
  const Settings& s = objective.settings();
  const int updates = std::max(1, o.correspondence_updates);
  const int per = std::max(1, o.iterations * iterations_scale / updates);
  std::vector<uint32_t> visible;  // once per fit: it changes little
  if (visible_at_start) {
    visible = *visible_at_start;
  } else {
    Posed start;
    PoseModel(objective.model().body, *q, &start);
    visible = objective.Visibility(start);
  }
  // One stage: `updates` times the correspondences at the pose, then a solve.
  auto run = [&](const Stage& st, int it, body::Pose* pose) {
    int taken = 0;
    if (st.dofs.empty()) return taken;
    for (int u = 0; u < updates; ++u) {
      Posed posed;
      PoseModel(objective.model().body, *pose, &posed);
      const Correspondences c = objective.Correspond(posed, st, visible);
      taken += s.ceres ? SolveCeres(objective, st, c, it, pose) : SolveLm(objective, st, c, it, pose);
    }
    return taken;
  };
  const std::vector<Stage> stages = ScheduleStages(s, frozen);
  if (!s.hierarchical) {
    int taken = 0;
    for (const Stage& st : stages) taken += run(st, per, q);
    return taken;
  }
  int taken = run(stages[0], per, q);  // the torso base
  // Then each limb, the ball joint before the hinge: the four limbs are independent once the
  // torso is placed, so they run side by side (each on its own copy of the pose).
  std::array<body::Pose, 4> limb;
  std::array<int, 4> limb_taken{};
  ParallelFor(
      4,
      [&](int l) {
        limb[l] = *q;
        for (int k = 1; k <= 3; ++k) limb_taken[l] += run(stages[3 * l + k], per, &limb[l]);
      },
      s.ceres ? 1 : o.threads);
  for (int l = 0; l < 4; ++l) {
    taken += limb_taken[l];
    for (int j = 2 * l; j <= 2 * l + 1; ++j) {
      const body::JointInfo& info = body::JointTable(j);
      for (int k = 0; k < info.dof; ++k) (*q)[info.pose_offset + k] = limb[l][info.pose_offset + k];
    }
  }
  if (s.polish) taken += run(stages[13], std::max(1, per / 2), q);
  return taken;
}

}  // namespace mmt::track
