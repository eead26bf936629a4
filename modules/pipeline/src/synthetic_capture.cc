#include "mmt/pipeline/synthetic_capture.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include "mmt/body/body_model.h"
#include "mmt/core/error.h"
#include "mmt/core/file_lock.h"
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

std::vector<std::string> ModelSequences(const synth::Scene& scene) {
  std::vector<std::string> seqs = {TurntableSequences(scene).front()};
  for (int j = 0; j < body::kNumJoints; ++j) seqs.push_back(std::string("exercise_") + body::JointTable(j).name);
  for (size_t i = 1; i < seqs.size(); ++i) {
    bool found = false;
    for (const auto& s : scene.sequences) found = found || s.name == seqs[i];
    if (!found) throw Error(scene.path.string() + ": sequences: no '" + seqs[i] + "' (a kinematic model needs every joint's exercise)");
  }
  return seqs;
}

std::filesystem::path SyntheticCapture(const synth::Scene& scene, const std::string& subject, const std::vector<std::string>& sequences,
                                       const std::filesystem::path& cache, int threads, bool progress) {
  synth::SynthOptions so;
  so.out = cache / scene.name;
  so.subjects = {subject};
  so.sequences = sequences;
  so.threads = threads;
  so.progress = progress;
  // One process at a time makes a subject's capture (the ranks of a job, benches sharing the
  // cache): the others wait for the lock and then find the views complete, so a capture is made
  // once. The kernel releases the lock when its holder ends, killed or not.
  const std::filesystem::path dir = so.out / subject;
  // What this process has made or found complete already is not looked over again: a spread
  // bench asks once per work item, and a look costs a second or two (the subject's world, every
  // view's file checked, the truth files written again).
  static std::mutex mutex;
  static std::map<std::string, std::set<std::string>> made;  // capture folder and scene text -> sequences
  const std::string key = std::filesystem::absolute(dir).string() + "\n" + scene.text;
  {
    const std::lock_guard<std::mutex> guard(mutex);
    const auto it = made.find(key);
    bool all = it != made.end() && !sequences.empty();
    for (const auto& q : sequences) all = all && it->second.count(q);
    if (all) return dir;
  }
  std::filesystem::create_directories(dir);
  const FileLock lock(dir / ".synthesis.lock");
  synth::Synthesize(scene, so);
  const std::lock_guard<std::mutex> guard(mutex);
  made[key].insert(sequences.begin(), sequences.end());
  return dir;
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
