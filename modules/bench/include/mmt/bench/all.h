#pragma once
// `mmt bench all`: every stage's bench with its sweep, one CSV per stage and VTK charts (PNG) of
// accuracy against time (strategies as curves where a stage has strategies), the alignment
// strategies side by side, and a summary table of every stage's headline figures written into
// docs/benchmarks.md between the markers "<!-- bench all: begin -->" and "<!-- bench all: end -->".

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"

namespace mmt::bench {

struct BenchAllOptions {
  bool quick = false;  // small scenes and sweeps (for tests)
  std::filesystem::path out_dir = "docs/bench_all";  // <stage>_sweep.csv, images/<stage>_sweep.png, alignment_table.md, bench_<stage>.json
  std::filesystem::path benchmarks_md = "docs/benchmarks.md";  // the summary goes in here
  std::filesystem::path cache = "runs/cache";
  std::filesystem::path model_dir = "runs/bench_model";
  std::vector<std::string> stages;  // empty: motion synth hull align model track mesh render
  // Model and track: clean scenes only (mmt bench model / track run the effects scenes too).
  int threads = 0;
  // An earlier run's bench_all_summary.csv: its figures and this run's side by side go into
  // benchmarks_md's comparison block (CompareBenchAll), labelled so. Empty: none.
  std::filesystem::path baseline;
  std::string baseline_label = "before";
  std::string label = "after";
};

struct BenchAllResult {
  std::vector<BenchReport> reports;  // one per stage run, in order
  std::string summary_md;  // the table written into benchmarks_md
  std::string comparison_md;  // with a baseline: the two runs side by side
  std::vector<std::filesystem::path> written;
};

BenchAllResult BenchAll(const BenchAllOptions& options);

// Replaces the text between the bench-all markers of `md` (appends the block when absent).
std::string ReplaceBenchAllBlock(const std::string& md, const std::string& block);

// Two runs' headline figures side by side, from their bench_all_summary.csv files: a Markdown
// table (stage, figure, each run's value, after / before) of every key either has, in the
// stages' order. Throws InputError naming the file and line of a malformed summary.
std::string CompareBenchAll(const std::filesystem::path& before_csv, const std::string& before_label, const std::filesystem::path& after_csv,
                            const std::string& after_label);

// Replaces the text between the comparison markers ("<!-- bench all compared: begin -->" and
// "... end -->") of `md`; when absent the block goes at the top, after the title and its first
// paragraph.
std::string ReplaceComparisonBlock(const std::string& md, const std::string& block);

}  // namespace mmt::bench
