#pragma once
// Checks on the JSON records the commands write ({"stage", "metrics": {...}}).

#include <gtest/gtest.h>

#include <initializer_list>
#include <nlohmann/json.hpp>

namespace mmt::testing {

// Whether the record's metrics hold every key, each a number (failures name the key).
inline bool HasNumericMetrics(const nlohmann::json& record, std::initializer_list<const char*> keys) {
  bool ok = true;
  for (const char* k : keys) {
    const bool good = record["metrics"].contains(k) && record["metrics"][k].is_number();
    EXPECT_TRUE(good) << k;
    ok = ok && good;
  }
  return ok;
}

}  // namespace mmt::testing
