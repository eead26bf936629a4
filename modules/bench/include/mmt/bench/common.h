#pragma once
// What the stage benches share: the effects scene beside a scene, and charts that may be missing
// (no X display) without failing a bench.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mmt/core/report.h"
#include "mmt/viz/chart.h"

namespace mmt::bench {

// `given` when set, else <scene's folder>/<scene's stem>_effects.yaml ("none" stays "none").
std::filesystem::path EffectsScenePath(const std::filesystem::path& scene, const std::filesystem::path& given);

// Renders the chart (900x560) into `png` and adds it to `wrote`; without a display it says so on
// stderr, naming `stage`, and the bench goes on (its CSV has the figures).
void RenderChartOrSay(const viz::ChartSpec& chart, const std::filesystem::path& png, const std::string& stage, std::vector<std::string>* wrote);

// A sweep's figures: <dir>/<name>.csv (atomically) and its chart <dir>/images/<name>.png.
void WriteSweep(const std::filesystem::path& dir, const std::string& name, const std::string& csv, const viz::ChartSpec& chart,
                const std::string& stage, std::vector<std::string>* wrote);

// The work items this bench ran (dist::ItemLog) as timings "items.<round>.<item>" (ms, on the rank
// that ran it), for mmt bench scale; the log is cleared. Nothing inside another bench's item
// (mmt bench all's stages: their items are the stage's).
void AddItemTimes(BenchReport* report);

// A sweep's table and chart as a work item makes them wherever it runs, for rank 0 to write
// (WriteSweep) once the items are in: every report, table and chart is rank 0's (docs/scale.md).
struct SweepFiles {
  std::string name;  // <dir>/<name>.csv, <dir>/images/<name>.png
  std::string csv;
  viz::ChartSpec chart;
};
std::string PackSweep(const SweepFiles& sweep);
SweepFiles UnpackSweep(std::string_view bytes);

// Named figures (a report's metrics, say) as bytes and back, bit for bit.
std::string PackFigures(const std::vector<std::pair<std::string, double>>& figures);
std::vector<std::pair<std::string, double>> UnpackFigures(std::string_view bytes);

}  // namespace mmt::bench
