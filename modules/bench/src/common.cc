#include "mmt/bench/common.h"

#include <cstdio>
#include <exception>

#include "mmt/core/atomic_file.h"

namespace mmt::bench {

std::filesystem::path EffectsScenePath(const std::filesystem::path& scene, const std::filesystem::path& given) {
  if (!given.empty()) return given;
  return scene.parent_path() / (scene.stem().string() + "_effects.yaml");
}

void RenderChartOrSay(const viz::ChartSpec& chart, const std::filesystem::path& png, const std::string& stage, std::vector<std::string>* wrote) {
  try {
    viz::RenderChart(chart, 900, 560, png);
    wrote->push_back(png.string());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: no chart (%s); the CSV has the figures\n", stage.c_str(), e.what());
  }
}

void WriteSweep(const std::filesystem::path& dir, const std::string& name, const std::string& csv, const viz::ChartSpec& chart,
                const std::string& stage, std::vector<std::string>* wrote) {
  std::filesystem::create_directories(dir / "images");
  WriteFileAtomic(dir / (name + ".csv"), csv);
  wrote->push_back((dir / (name + ".csv")).string());
  RenderChartOrSay(chart, dir / "images" / (name + ".png"), stage, wrote);
}

}  // namespace mmt::bench
