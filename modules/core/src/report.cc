#include "mmt/core/report.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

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

const ConfigValue* BenchReport::Config(const std::string& key) const {
  for (const auto& [k, v] : config) {
    if (k == key) return &v;
  }
  return nullptr;
}

std::string BenchReport::ConfigText(const std::string& key, const std::string& otherwise) const {
  const ConfigValue* v = Config(key);
  return v && std::holds_alternative<std::string>(*v) ? std::get<std::string>(*v) : otherwise;
}

ConfigValue ConfigValueOfText(const std::string& text) {
  if (text.empty()) return text;
  char* end = nullptr;
  errno = 0;
  const long long i = std::strtoll(text.c_str(), &end, 10);
  if (errno == 0 && *end == '\0') return static_cast<int64_t>(i);
  errno = 0;
  const double d = std::strtod(text.c_str(), &end);
  if (errno == 0 && *end == '\0' && std::isfinite(d)) return d;
  return text;
}

std::string ToJson(const BenchReport& report) {
  nlohmann::ordered_json j;
  j["stage"] = report.stage;
  j["scene"] = report.scene;
  if (!report.requested.empty()) {
    j["requested"] = nlohmann::ordered_json::object();
    for (const auto& [k, v] : report.requested) j["requested"][k] = v;
  }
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

void WriteJson(const BenchReport& report, const std::filesystem::path& path) { WriteFileAtomic(path, ToJson(report)); }

BenchReport ParseReport(std::string_view text, const std::string& file) {
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::ordered_json::parse_error& e) {
    // e.byte is 1-based, where parsing stopped: a truncated file stops past its end.
    ThrowInputError(file, LineOfOffset(text, e.byte ? e.byte - 1 : 0), "",
                    e.byte >= text.size() ? "not valid JSON: it ends too early (truncated?)" : "not valid JSON");
  } catch (const nlohmann::ordered_json::exception& e) {  // a number beyond double's range (found by fuzz_report)
    ThrowInputError(file, 0, "", std::string("not valid JSON: ") + (e.id == 406 ? "a number too large" : "a malformed value"));
  }
  if (!j.is_object()) ThrowInputError(file, 0, "", "not a JSON object {stage, scene, config, metrics, timings_ms}");
  BenchReport r;
  auto text_of = [&](const char* key) {
    if (!j.contains(key)) return std::string();
    if (!j[key].is_string()) ThrowInputError(file, 0, key, "must be text");
    return j[key].get<std::string>();
  };
  r.stage = text_of("stage");
  r.scene = text_of("scene");
  auto object = [&](const char* key) -> const nlohmann::ordered_json& {
    static const nlohmann::ordered_json empty = nlohmann::ordered_json::object();
    if (!j.contains(key)) return empty;
    if (!j[key].is_object()) ThrowInputError(file, 0, key, "must be an object");
    return j[key];
  };
  for (const auto& [k, v] : object("requested").items()) {
    if (!v.is_string()) ThrowInputError(file, 0, "requested." + Excerpt(k), "must be text");
    r.requested.emplace_back(k, v.get<std::string>());
  }
  for (const auto& [k, v] : object("config").items()) {
    if (v.is_boolean())
      r.config.emplace_back(k, v.get<bool>());
    else if (v.is_number_integer())
      r.config.emplace_back(k, v.get<int64_t>());
    else if (v.is_number())
      r.config.emplace_back(k, v.get<double>());
    else if (v.is_string())
      r.config.emplace_back(k, v.get<std::string>());
    else
      ThrowInputError(file, 0, "config." + Excerpt(k), "must be a bool, a number or text");
  }
  auto numbers = [&](const char* key, std::vector<std::pair<std::string, double>>* out) {
    for (const auto& [k, v] : object(key).items()) {
      if (v.is_null())
        out->emplace_back(k, std::numeric_limits<double>::quiet_NaN());
      else if (v.is_number())
        out->emplace_back(k, v.get<double>());
      else
        ThrowInputError(file, 0, std::string(key) + "." + Excerpt(k), "must be a number");
    }
  };
  numbers("metrics", &r.metrics);
  numbers("timings_ms", &r.timings_ms);
  return r;
}

BenchReport ReadReport(const std::filesystem::path& path) { return ParseReport(ReadTextFile(path), path.string()); }

}  // namespace mmt
