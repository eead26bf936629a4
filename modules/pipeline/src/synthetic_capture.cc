#include "mmt/pipeline/synthetic_capture.h"

#include <algorithm>

#include "mmt/core/error.h"
#include "mmt/synth/synthesize.h"

namespace mmt::pipeline {

std::vector<std::string> TurntableSequences(const synth::Scene& scene) {
  std::vector<std::string> names;
  for (const auto& s : scene.sequences) {
    if (s.type == "turntable") names.push_back(s.name);
  }
  if (names.empty()) throw Error(scene.path.string() + ": sequences: no sequence of type turntable");
  return names;
}

std::filesystem::path SyntheticCapture(const synth::Scene& scene, const std::string& subject,
                                       const std::vector<std::string>& sequences, const std::filesystem::path& cache,
                                       int threads, bool progress) {
  synth::SynthOptions so;
  so.out = cache / scene.name;
  so.subjects = {subject};
  so.sequences = sequences;
  so.threads = threads;
  so.progress = progress;
  synth::Synthesize(scene, so);
  return so.out / subject;
}

std::vector<std::string> ChooseSubjects(const synth::Scene& scene, const std::vector<std::string>& asked) {
  std::vector<std::string> known;
  for (const auto& s : scene.subjects) known.push_back(s.name);
  if (known.empty()) throw Error(scene.path.string() + ": subjects: none");
  if (asked.empty()) return {known.front()};
  if (asked.size() == 1 && asked.front() == "all") return known;
  for (const auto& a : asked) {
    if (std::find(known.begin(), known.end(), a) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw Error(scene.path.string() + ": subjects: no subject '" + a + "' (the scene has " + list + ")");
    }
  }
  return asked;
}

}  // namespace mmt::pipeline
