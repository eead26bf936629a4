#pragma once
// The tracking strategies' settings (strategies.cc): what each strategy fixes, and how a
// TrackOptions' strategy and overrides resolve to the settings the tracker uses. Private to the
// track module; the registry is public in track.h (ListTrackStrategies, ListTrackSettings).

#include "mmt/track/track.h"

namespace mmt::track {

struct Settings {
  bool hierarchical = true;  // schedule: torso, then each limb (else all 22 DOFs at once)
  bool polish = true;  // a short joint polish of all 22 DOFs after the limbs
  bool limb_refine = true;  // each limb's ball joint and hinge together after them one by one
  bool ceres = false;  // solver: Ceres (else the hand-written Levenberg-Marquardt)
  bool plane = true;  // hull correspondences point-to-plane (else point-to-point)
  bool color = true;  // the colour term
};

// The strategy's settings with the options' overrides; throws mmt::Error naming an unknown
// strategy (with the known ones) or a value an override does not take.
Settings ResolveSettings(const TrackOptions& options);

}  // namespace mmt::track
