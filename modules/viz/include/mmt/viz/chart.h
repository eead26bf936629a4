#pragma once
// VTK charts (accuracy against time and the like), rendered offscreen to PNG (needs an X display:
// xvfb-run -a).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace mmt::viz {

enum class ChartMarker { kCircle, kDiamond, kCross, kSquare };

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  Eigen::Vector3d color = Eigen::Vector3d(0.12, 0.47, 0.71);
  // false: the points' markers alone (points that are not a curve: each strategy's default, say).
  bool line = true;
  ChartMarker marker = ChartMarker::kCircle;
};

struct ChartSpec {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  bool log_x = false;
  bool log_y = false;
};

// Lines with point markers (or the markers alone), one per series, with a legend; written atomically.
void RenderChart(const ChartSpec& chart, int width, int height, const std::filesystem::path& png);

}  // namespace mmt::viz
