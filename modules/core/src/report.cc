#include "mmt/core/report.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "mmt/core/atomic_file.h"

namespace mmt {
namespace {

template <typename V>
void Upsert(std::vector<std::pair<std::string, V>>& list, const std::string& key, V value) {
  for (auto& [k, v] : list) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  list.emplace_back(key, std::move(value));
}

nlohmann::ordered_json Number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

}  // namespace

void BenchReport::SetConfig(const std::string& key, ConfigValue value) { Upsert(config, key, std::move(value)); }
void BenchReport::SetMetric(const std::string& key, double value) { Upsert(metrics, key, value); }
void BenchReport::SetTiming(const std::string& key, double ms) { Upsert(timings_ms, key, ms); }

double BenchReport::Metric(const std::string& key) const {
  for (const auto& [k, v] : metrics) {
    if (k == key) return v;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::string ToJson(const BenchReport& report) {
  nlohmann::ordered_json j;
  j["stage"] = report.stage;
  j["scene"] = report.scene;
  j["config"] = nlohmann::ordered_json::object();
  for (const auto& [k, v] : report.config) {
    const std::string& key = k;  // clang 14 cannot capture a structured binding
    std::visit([&](const auto& x) { j["config"][key] = x; }, v);
  }
  j["metrics"] = nlohmann::ordered_json::object();
  for (const auto& [k, v] : report.metrics) j["metrics"][k] = Number(v);
  j["timings_ms"] = nlohmann::ordered_json::object();
  for (const auto& [k, v] : report.timings_ms) j["timings_ms"][k] = Number(v);
  return j.dump(2) + "\n";
}

void WriteJson(const BenchReport& report, const std::filesystem::path& path) {
  WriteFileAtomic(path, ToJson(report));
}

}  // namespace mmt
