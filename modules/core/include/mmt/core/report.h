#pragma once
// The record every bench-like command writes with --json FILE:
//   {"stage": ..., "scene": ..., "requested": {...}, "config": {...}, "metrics": {...}, "timings_ms": {...}}
// ("requested", the settings asked for, only when a stage records them apart from those used.)
// Later issues name the metric keys each stage must report.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace mmt {

using ConfigValue = std::variant<bool, int64_t, double, std::string>;

struct BenchReport {
  std::string stage;  // e.g. "motion", "hull", "track"
  std::string scene;  // scene file, capture folder or input file the figures come from
  std::vector<std::pair<std::string, std::string>> requested;  // settings asked for (when recorded apart from config)
  std::vector<std::pair<std::string, ConfigValue>> config;  // settings that produced the figures
  std::vector<std::pair<std::string, double>> metrics;  // NaN is written as null
  std::vector<std::pair<std::string, double>> timings_ms;

  // Set or replace a key, keeping first-insertion order.
  void SetConfig(const std::string& key, ConfigValue value);
  void SetMetric(const std::string& key, double value);
  void SetTiming(const std::string& key, double ms);

  // Value of a metric, NaN when absent.
  double Metric(const std::string& key) const;
  // A setting, or null when absent.
  const ConfigValue* Config(const std::string& key) const;
  // A setting that is text, or `otherwise` when absent or not text.
  std::string ConfigText(const std::string& key, const std::string& otherwise = "") const;
};

// A setting written as text (a registry's value) as the JSON type it reads as: an integer, a
// number, else the text itself.
ConfigValue ConfigValueOfText(const std::string& text);

// Pretty-printed JSON text of the report.
std::string ToJson(const BenchReport& report);

// Writes ToJson(report) atomically to `path`.
void WriteJson(const BenchReport& report, const std::filesystem::path& path);

// Reads what ToJson writes (mmt view reads render.json and transfer.json so). Throws InputError
// naming `file`, the line for text that is not JSON, and the field: a config value that is not a
// bool, integer, number or text, a metric or timing that is not a number (null reads as NaN).
BenchReport ParseReport(std::string_view text, const std::string& file);
BenchReport ReadReport(const std::filesystem::path& path);

}  // namespace mmt
