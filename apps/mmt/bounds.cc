#include <cmath>
#include <cstdlib>
#include <string>

#include "commands.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/core/units.h"

namespace mmt::cli {
namespace {

std::string Range(double lo, double hi, const char* unit) { return "[" + FormatDouble(lo) + unit + ", " + FormatDouble(hi) + unit + "]"; }

}  // namespace

CLI::Validator Bounded(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0;
        if (ParseNumber(text, &v) != NumberStatus::kOk) return "'" + Excerpt(text) + "' is not a finite number";
        if (v < lo || v > hi) return Excerpt(text) + " is outside " + Range(lo, hi, "");
        return {};
      },
      "in " + Range(lo, hi, ""), "BOUNDED");
}

CLI::Validator BoundedLength(double lo_m, double hi_m) {
  return CLI::Validator(
      [lo_m, hi_m](std::string& text) -> std::string {
        double v = 0;
        try {
          v = ParseLength(text);
        } catch (const Error& e) {
          return e.what();
        }
        if (!(v >= lo_m && v <= hi_m)) return Excerpt(text) + " is outside " + Range(1000 * lo_m, 1000 * hi_m, " mm");
        return {};
      },
      "in " + Range(1000 * lo_m, 1000 * hi_m, " mm"), "LENGTH");
}

}  // namespace mmt::cli
