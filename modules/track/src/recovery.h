#pragma once
// How the tracker judges a frame's fit and where it starts (recovery.cc): the residual statistics
// of a pose, the failure test, which of two fits to keep, the first frame's starts and the retries
// of a failed frame.

#include <vector>

#include "objective.h"

namespace mmt::track {

// Residual statistics of pose q over every part, in f (full-resolution pixels, metres, levels):
// the silhouette and colour residuals, the hull's RMS distance (capped at hull_trim_m), the share
// of silhouette no posed point covers, each part's confidence, and the cost starts are compared by.
void ScoreFit(const Objective& objective, const body::Pose& q, FrameFit* f);

// The failure test: the silhouette residual and the unexplained share within the options' limits.
bool Passes(const TrackOptions& o, const FrameFit& f);

// Which of two fits of one frame to keep: one that passes the failure test; between two that
// pass, the one whose colours agree clearly better (a body turned front to back fits the
// silhouettes as well); else the lower cost.
bool Better(const Objective& objective, const FrameFit& a, const FrameFit& b);

// The first frame from no guess: the rest pose standing on the hull's floor print, headings every
// 90 degrees, each with the legs together and striding either way (two legs that start together
// can both settle in one leg's silhouette).
std::vector<body::Pose> InitialStarts(const Objective& objective);

// The starts a failed frame is retried from: the last pose without velocity and the failed fit
// with its limbs at rest (or, on the first frame, every initial start).
std::vector<body::Pose> RetryStarts(const Objective& objective, const std::vector<body::Pose>& history, const body::Pose& failed);

}  // namespace mmt::track
