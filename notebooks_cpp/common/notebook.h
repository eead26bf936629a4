#pragma once
// What every notebook shares: its command line (--out DIR, --quick), a Markdown report it appends
// to, and the CSV files the benches write, read back for tables.

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mmt/core/atomic_file.h"
#include "mmt/core/text.h"

namespace nb {

struct Args {
  std::filesystem::path out;
  bool quick = false;
};

inline Args Parse(int argc, char** argv, const char* default_out) {
  Args a;
  a.out = default_out;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      a.out = argv[++i];
    else if (!std::strcmp(argv[i], "--quick"))
      a.quick = true;
    else {
      std::fprintf(stderr, "usage: %s --out DIR [--quick]\n", argv[0]);
      std::exit(2);
    }
  }
  std::filesystem::create_directories(a.out);
  return a;
}

inline std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

// A CSV file as rows of cells (the header first).
inline std::vector<std::vector<std::string>> ReadCsv(const std::filesystem::path& path) {
  std::vector<std::vector<std::string>> rows;
  const std::string text = mmt::ReadTextFile(path);  // SplitLines views into it
  for (const auto line : mmt::SplitLines(text)) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream in{std::string(line)};
    while (std::getline(in, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// A CSV file as a Markdown table (numbers shortened to 4 significant digits).
inline std::string CsvTable(const std::filesystem::path& path) {
  const auto rows = ReadCsv(path);
  std::string md;
  for (size_t r = 0; r < rows.size(); ++r) {
    md += "|";
    for (const auto& c : rows[r]) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      md += " " + (r > 0 && end && *end == 0 && !c.empty() ? Fmt("%.4g", v) : c) + " |";
    }
    md += "\n";
    if (r == 0) {
      md += "|";
      for (size_t k = 0; k < rows[0].size(); ++k) md += "---|";
      md += "\n";
    }
  }
  return md;
}

// main() of a notebook: its arguments parsed, `body` run, any error printed as one line (exit 1).
template <typename Body>
int Main(int argc, char** argv, const char* default_out, Body body) {
  const Args a = Parse(argc, argv, default_out);
  try {
    body(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return 0;
}

inline void WriteReport(const Args& a, const std::string& md) {
  mmt::WriteFileAtomic(a.out / "report.md", md);
  std::printf("wrote %s\n", (a.out / "report.md").string().c_str());
}

}  // namespace nb

#include "mmt/core/report.h"
#include "mmt/viz/chart.h"

namespace nb {

// The metrics of a bench report whose keys start with `prefix` (all when empty) as a table.
inline std::string MetricsTable(const mmt::BenchReport& r, const std::string& prefix = "", size_t max_rows = 40) {
  std::string md = "| key | value |\n|---|---|\n";
  size_t n = 0;
  for (const auto& [k, v] : r.metrics) {
    if (k.rfind(prefix, 0) != 0) continue;
    if (++n > max_rows) break;
    md += "| `" + k + "` | " + Fmt("%.4g", v) + " |\n";
  }
  return md;
}

inline std::string TimingsTable(const mmt::BenchReport& r) {
  std::string md = "| step | ms |\n|---|---|\n";
  for (const auto& [k, v] : r.timings_ms) md += "| " + k + " | " + Fmt("%.1f", v) + " |\n";
  return md;
}

// A VTK chart into <out>/images/<name>.png (needs an X display: ctest runs notebooks under xvfb-run);
// returns the Markdown that shows it.
inline std::string Chart(const Args& a, const std::string& name, const mmt::viz::ChartSpec& spec) {
  mmt::viz::RenderChart(spec, 900, 560, a.out / "images" / (name + ".png"));
  return "![" + spec.title + "](images/" + name + ".png)\n\n";
}

// One point per name (each its own curve, so the legend names it): accuracy against time.
inline mmt::viz::ChartSpec Scatter(const std::string& title, const std::string& x, const std::string& y,
                                   const std::vector<std::pair<std::string, std::pair<double, double>>>& points) {
  mmt::viz::ChartSpec c;
  c.title = title;
  c.x_label = x;
  c.y_label = y;
  for (size_t i = 0; i < points.size(); ++i) {
    mmt::viz::ChartSeries s;
    s.name = points[i].first;
    s.x = {points[i].second.first};
    s.y = {points[i].second.second};
    const double h = static_cast<double>(i) / std::max<size_t>(1, points.size());
    s.color =
        Eigen::Vector3d(0.5 + 0.5 * std::cos(6.283 * h), 0.5 + 0.5 * std::cos(6.283 * (h - 0.333)), 0.5 + 0.5 * std::cos(6.283 * (h - 0.667))) * 0.85;
    c.series.push_back(s);
  }
  return c;
}

// A scene of the project's datasets_synthetic/scenes (run from the source tree, as ctest does).
inline std::filesystem::path Scene(const std::string& name) { return std::filesystem::path("datasets_synthetic/scenes") / (name + ".yaml"); }

}  // namespace nb
