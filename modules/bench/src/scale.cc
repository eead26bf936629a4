#include "mmt/bench/scale.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <variant>

#include "mmt/bench/common.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"
#include "mmt/dist/schedule.h"
#include "mmt/viz/chart.h"

namespace mmt::bench {
namespace fs = std::filesystem;

double BenchAllGatherMs(const fs::path& out_dir) {
  const fs::path f = out_dir / "bench_all_timing.json";
  if (!fs::exists(f)) return 0;
  for (const auto& [k, v] : ReadReport(f).timings_ms) {
    if (k == "gather") return v;
  }
  return 0;
}

std::vector<ScaleItem> BenchAllItems(const fs::path& out_dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(out_dir)) {
    for (const auto& e : fs::directory_iterator(out_dir)) {
      const std::string n = e.path().filename().string();
      if (e.is_regular_file() && n.rfind("bench_", 0) == 0 && n != "bench_all_timing.json" && e.path().extension() == ".json")
        files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  // A stage the ranks ran together (the model stage: bench_all_rank -1) is its own items, in its
  // rounds (items.<round>.<item>), before the other stages' round.
  std::vector<ScaleItem> items, together;
  for (const auto& f : files) {
    const BenchReport r = ReadReport(f);
    const ConfigValue* ms = r.Config("bench_all_stage_ms");
    if (!ms) continue;  // not a stage of bench all (an older run's, or another bench's)
    if (!std::holds_alternative<double>(*ms)) throw InputError(f.string(), 0, "config.bench_all_stage_ms", "not a number");
    const ConfigValue* rank = r.Config("bench_all_rank");
    const bool all_ranks = rank && std::holds_alternative<int64_t>(*rank) && std::get<int64_t>(*rank) < 0;
    bool expanded = false;
    if (all_ranks) {
      const int base = together.empty() ? 0 : together.back().round + 1;
      for (const ScaleItem& it : ReportItems(f, false)) together.push_back({r.stage + ": " + it.name, it.ms, base + it.round});
      expanded = true;
    }
    if (!expanded) items.push_back({r.stage, std::get<double>(*ms)});
  }
  if (!together.empty()) {
    const int after = together.back().round + 1;
    for (ScaleItem& it : items) it.round = after;
    items.insert(items.begin(), together.begin(), together.end());
  }
  if (items.empty()) {
    throw InputError(out_dir.string(), 0, "", "no bench_<stage>.json with config.bench_all_stage_ms (the out folder of an mmt bench all run)");
  }
  return items;
}

std::vector<ScaleItem> ReportItems(const fs::path& json, bool whole_builds) {
  const BenchReport r = ReadReport(json);
  std::vector<ScaleItem> items;
  std::map<std::string, size_t> builds;  // whole_builds: the build's name -> its item
  for (const auto& [k, ms] : r.timings_ms) {
    if (k.rfind("items.", 0) != 0) continue;
    const size_t dot = k.find('.', 6);
    if (dot == std::string::npos) throw InputError(json.string(), 0, "timings_ms." + k, "expected items.<round>.<item>");
    ScaleItem it{k.substr(dot + 1), ms, std::atoi(k.substr(6, dot - 6).c_str())};
    if (whole_builds) {
      // pipeline::BuildModels' items: "model turntable <build>", "model <build> joint <joint>".
      std::string build;
      if (it.name.rfind("model turntable ", 0) == 0) build = it.name.substr(16);
      const size_t joint = it.name.rfind(" joint ");
      if (build.empty() && it.name.rfind("model ", 0) == 0 && joint != std::string::npos) build = it.name.substr(6, joint - 6);
      if (!build.empty()) {
        const auto found = builds.find(build);
        if (found != builds.end()) {
          items[found->second].ms += it.ms;
          continue;
        }
        it.name = "model " + build;
        builds[build] = items.size();
      }
    }
    items.push_back(it);
  }
  if (items.empty())
    throw InputError(json.string(), 0, "timings_ms", "no items.<round>.<item> timings (a report of a bench that spreads its work items)");
  return items;
}

double ReportGatherMs(const fs::path& json) {
  for (const auto& [k, v] : ReadReport(json).timings_ms)
    if (k == "gather") return v;
  return 0;
}

ScaleResult SimulateScale(const std::vector<ScaleItem>& items, const std::vector<int>& ranks, double overhead_ms, double gather_ms) {
  if (items.empty()) throw Error("bench scale: no work items");
  ScaleResult res;
  res.items = items;
  // The rounds in order, each its items' indices.
  std::map<int, std::vector<int>> rounds;
  for (size_t i = 0; i < items.size(); ++i) rounds[items[i].round].push_back(static_cast<int>(i));
  double bound_ms = 0;  // every round's longest item, one after the other
  for (const auto& [round, idx] : rounds) {
    double longest = 0;
    for (const int i : idx) {
      res.total_ms += items[i].ms;
      longest = std::max(longest, items[i].ms);
      if (items[i].ms > res.longest_ms) {
        res.longest_ms = items[i].ms;
        res.longest = items[i].name;
      }
    }
    bound_ms += longest + overhead_ms;
  }
  // One rank runs every item in turn, with no queue to ask.
  const double serial = res.total_ms + gather_ms;
  res.max_speedup = serial / (bound_ms + gather_ms);
  for (const int n : ranks) {
    if (n < 1) throw Error("bench scale: ranks must be at least 1, got " + std::to_string(n));
    ScaleRow row;
    row.ranks = n;
    double slowest_round = -1;
    for (const auto& [round, idx] : rounds) {
      std::vector<double> costs;
      for (const int i : idx) costs.push_back(items[i].ms);
      const dist::Schedule s = dist::SimulateLongestFirst(costs, n, n > 1 ? overhead_ms : 0.0);
      row.makespan_ms += s.makespan;
      if (s.makespan > slowest_round && s.last_item >= 0) {
        slowest_round = s.makespan;
        row.bound = items[idx[s.last_item]].name;
      }
    }
    row.makespan_ms += gather_ms;
    row.speedup = serial / row.makespan_ms;
    row.efficiency = row.speedup / n;
    res.rows.push_back(row);
  }
  return res;
}

std::string ScaleMarkdown(const ScaleResult& r) {
  std::ostringstream md;
  char buf[256];
  md << "| ranks | makespan | speed-up | efficiency | ends last |\n|---|---|---|---|---|\n";
  for (const auto& row : r.rows) {
    std::snprintf(buf, sizeof(buf), "| %d | %.1f s | %.2f | %.2f | %s |\n", row.ranks, row.makespan_ms / 1000, row.speedup, row.efficiency,
                  row.bound.c_str());
    md << buf;
  }
  int rounds = 0;
  for (size_t i = 0; i < r.items.size(); ++i) rounds = std::max(rounds, r.items[i].round + 1);
  std::snprintf(buf, sizeof(buf),
                "\n%zu items in %d round%s, %.1f s in all; the longest, %s, %.1f s: at most %.2f times faster on any number of ranks.\n",
                r.items.size(), rounds, rounds == 1 ? "" : "s", r.total_ms / 1000, r.longest.c_str(), r.longest_ms / 1000, r.max_speedup);
  md << buf;
  return md.str();
}

std::string ScaleCsv(const ScaleResult& r) {
  std::ostringstream csv;
  csv.precision(10);
  csv << "ranks,makespan_s,speedup,efficiency,bound\n";
  for (const auto& row : r.rows)
    csv << row.ranks << ',' << row.makespan_ms / 1000 << ',' << row.speedup << ',' << row.efficiency << ',' << row.bound << '\n';
  return csv.str();
}

void WriteScaleChart(const ScaleResult& r, const fs::path& png, std::vector<std::string>* wrote) {
  viz::ChartSpec chart;
  chart.title = "Simulated speed-up (list scheduling, longest first) from the items' measured times";
  chart.x_label = "ranks (log scale)";
  chart.y_label = "speed-up over one rank";
  chart.log_x = true;
  viz::ChartSeries sim{"simulated", {}, {}, Eigen::Vector3d(0.12, 0.47, 0.71)};
  viz::ChartSeries bound{"bound: all items over the longest of each round (" + r.longest + ")", {}, {}, Eigen::Vector3d(0.84, 0.15, 0.16)};
  for (const auto& row : r.rows) {
    sim.x.push_back(row.ranks);
    sim.y.push_back(row.speedup);
    bound.x.push_back(row.ranks);
    bound.y.push_back(r.max_speedup);
  }
  chart.series = {sim, bound};
  RenderChartOrSay(chart, png, "bench scale", wrote);
}

}  // namespace mmt::bench
