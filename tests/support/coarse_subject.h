#pragma once
// A built-in synthetic subject polygonised coarsely (1.5 cm grid), built once per edge length and
// test binary: quick enough for tests that need a real body surface with part labels.

#include <map>

#include "mmt/synth/subject.h"

namespace mmt::testing {

inline const synth::Subject& CoarseSubject(double target_edge_m) {
  static std::map<double, synth::Subject> built;
  auto it = built.find(target_edge_m);
  if (it == built.end()) {
    synth::SubjectSpec spec = synth::BuiltinSubject("subject1");
    spec.cell_m = 0.015;
    spec.target_edge_m = target_edge_m;
    it = built.emplace(target_edge_m, synth::MakeSubject(spec)).first;
  }
  return it->second;
}

}  // namespace mmt::testing
