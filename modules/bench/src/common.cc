#include "mmt/bench/common.h"

#include <cstdio>
#include <exception>

#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"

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

void AddItemTimes(BenchReport* report) {
  if (dist::InsideItem()) return;
  const std::vector<dist::RoundLog>& log = dist::ItemLog();
  for (size_t r = 0; r < log.size(); ++r)
    for (size_t i = 0; i < log[r].items.size(); ++i) report->SetTiming("items." + std::to_string(r) + "." + log[r].items[i].name, log[r].runs[i].ms);
  dist::ClearItemLog();
}

std::string PackSweep(const SweepFiles& sweep) {
  ByteWriter w;
  w.PutString(sweep.name);
  w.PutString(sweep.csv);
  const viz::ChartSpec& c = sweep.chart;
  w.PutString(c.title);
  w.PutString(c.x_label);
  w.PutString(c.y_label);
  w.Put(c.log_x);
  w.Put(c.log_y);
  w.Put<uint64_t>(c.series.size());
  for (const viz::ChartSeries& s : c.series) {
    w.PutString(s.name);
    w.PutVector(s.x);
    w.PutVector(s.y);
    w.Put(s.color);
    w.Put(s.line);
    w.Put(s.marker);
  }
  return w.bytes();
}

SweepFiles UnpackSweep(std::string_view bytes) {
  ByteReader r(bytes);
  SweepFiles sweep;
  sweep.name = r.GetString();
  sweep.csv = r.GetString();
  viz::ChartSpec& c = sweep.chart;
  c.title = r.GetString();
  c.x_label = r.GetString();
  c.y_label = r.GetString();
  c.log_x = r.Get<bool>();
  c.log_y = r.Get<bool>();
  c.series.resize(r.GetCount(1));
  for (viz::ChartSeries& s : c.series) {
    s.name = r.GetString();
    s.x = r.GetVector<double>();
    s.y = r.GetVector<double>();
    s.color = r.Get<Eigen::Vector3d>();
    s.line = r.Get<bool>();
    s.marker = r.Get<viz::ChartMarker>();
  }
  return sweep;
}

std::string PackFigures(const std::vector<std::pair<std::string, double>>& figures) {
  ByteWriter w;
  w.PutNamed(figures);
  return w.bytes();
}

std::vector<std::pair<std::string, double>> UnpackFigures(std::string_view bytes) { return ByteReader(bytes).GetNamed(); }

}  // namespace mmt::bench
