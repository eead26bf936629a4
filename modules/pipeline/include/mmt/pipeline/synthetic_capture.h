#pragma once
// Capture folders of synthetic scenes for the benches: synthesised once into
// <cache>/<scene name>/<subject>/ and reused (a rerun skips complete views; a changed scene
// regenerates the folder, synthesize.h).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/synth/scene.h"

namespace mmt::pipeline {

// The names of the scene's turntable sequences (throws when it has none).
std::vector<std::string> TurntableSequences(const synth::Scene& scene);

// The sequences a kinematic model is built from: the first turntable and every joint's exercise
// (exercise_<joint>); throws naming the first the scene lacks.
std::vector<std::string> ModelSequences(const synth::Scene& scene);

// The capture folder of `subject` holding at least `sequences`.
std::filesystem::path SyntheticCapture(const synth::Scene& scene, const std::string& subject, const std::vector<std::string>& sequences,
                                       const std::filesystem::path& cache, int threads, bool progress);

// The subjects asked for, checked against the scene (empty: the scene's first subject; "all": every one).
std::vector<std::string> ChooseSubjects(const synth::Scene& scene, const std::vector<std::string>& asked);

}  // namespace mmt::pipeline
