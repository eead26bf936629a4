#include "mmt/core/units.h"

#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt {

double ParseLength(const std::string& text) {
  std::string t;
  for (char c : text) {
    if (c != ' ') t.push_back(c);
  }
  double scale = 1.0;
  for (const auto& [suffix, s] : {std::pair<const char*, double>{"mm", 1e-3}, {"cm", 1e-2}, {"m", 1.0}}) {
    const std::string suf(suffix);
    if (t.size() > suf.size() && t.compare(t.size() - suf.size(), suf.size(), suf) == 0) {
      t.resize(t.size() - suf.size());
      scale = s;
      break;
    }
  }
  double v = 0;
  if (ParseNumber(t, &v) != NumberStatus::kOk || !(v > 0)) throw Error("'" + text + "' is not a positive length (e.g. 5mm, 1cm, 0.005)");
  return v * scale;
}

}  // namespace mmt
