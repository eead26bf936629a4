#pragma once
// Edits a test fixture text, failing loudly when the piece to replace is not there (so a fixture
// that drifted cannot make a test pass vacuously).

#include <stdexcept>
#include <string>

namespace mmt::testing {

inline std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  if (p == std::string::npos) throw std::logic_error("test text not found: " + from);
  return s.replace(p, from.size(), to);
}

}  // namespace mmt::testing
