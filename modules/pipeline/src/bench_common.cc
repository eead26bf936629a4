#include "mmt/pipeline/bench_common.h"

#include <cstdio>
#include <exception>

namespace mmt::pipeline {

std::filesystem::path EffectsScenePath(const std::filesystem::path& scene, const std::filesystem::path& given) {
  if (!given.empty()) return given;
  return scene.parent_path() / (scene.stem().string() + "_effects.yaml");
}

void RenderChartOrSay(const viz::ChartSpec& chart, const std::filesystem::path& png, const std::string& stage,
                      std::vector<std::string>* wrote) {
  try {
    viz::RenderChart(chart, 900, 560, png);
    wrote->push_back(png.string());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: no chart (%s); the CSV has the figures\n", stage.c_str(), e.what());
  }
}

}  // namespace mmt::pipeline
