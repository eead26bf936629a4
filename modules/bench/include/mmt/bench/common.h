#pragma once
// What the stage benches share: the effects scene beside a scene, and charts that may be missing
// (no X display) without failing a bench.

#include <filesystem>
#include <string>
#include <vector>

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

}  // namespace mmt::bench
