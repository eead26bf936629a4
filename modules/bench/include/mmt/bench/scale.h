#pragma once
// `mmt bench scale`: what more ranks would give a job, from the measured time of each of its work
// items (docs/scale.md): list scheduling longest first (dist::SimulateLongestFirst) on 1 to 64
// ranks, each item costing its time plus a per-item overhead (the queue's round trip, the result
// sent back), plus the gathering rank 0 does once at the end. Rounds run one after the other (a
// model's exercises wait for its turntable). The largest speed-up the items allow is the total
// over the sum of each round's longest item; the item that ends last bounds each makespan.

#include <filesystem>
#include <string>
#include <vector>

namespace mmt::bench {

struct ScaleItem {
  std::string name;
  double ms = 0;  // measured, on the rank that ran it
  int round = 0;  // items of a round wait for the round before to end (a job's steps)
};

struct ScaleRow {
  int ranks = 0;
  double makespan_ms = 0, speedup = 0, efficiency = 0;
  std::string bound;  // the item that ends last
};

struct ScaleResult {
  std::vector<ScaleItem> items;
  double total_ms = 0, longest_ms = 0, max_speedup = 0;
  std::string longest;
  std::vector<ScaleRow> rows;
};

// The items of an `mmt bench all` run from its out folder: every bench_<stage>.json with the
// stage's time on its rank (config bench_all_stage_ms). Throws naming the folder when there is none.
std::vector<ScaleItem> BenchAllItems(const std::filesystem::path& out_dir);
// What rank 0 took to gather that run (moving the stages' files, writing the reports and the
// summary: bench_all_timing.json's timings_ms.gather), 0 when the run did not record it.
double BenchAllGatherMs(const std::filesystem::path& out_dir);

// The items of a spread bench's report (mmt bench model|track|hull|mesh --json): its timings
// "items.<round>.<item>". With `whole_builds`, each model build's turntable and exercises are one
// item again (in the first of the build's rounds), as the builds were before they were split.
// Throws naming the file when it has no items.
std::vector<ScaleItem> ReportItems(const std::filesystem::path& json, bool whole_builds);
// What rank 0 did alone in that run besides its items (timings_ms.gather), 0 when not recorded.
double ReportGatherMs(const std::filesystem::path& json);

// Makespans on each count of `ranks`, round after round; speed-ups against one rank running every item in turn.
ScaleResult SimulateScale(const std::vector<ScaleItem>& items, const std::vector<int>& ranks, double overhead_ms_per_item, double gather_ms);

// The table as Markdown, the CSV (ranks,makespan_s,speedup,efficiency,bound), and the chart of
// speed-up against ranks beside the ideal and the items' bound (PNG; needs an X display).
std::string ScaleMarkdown(const ScaleResult& result);
std::string ScaleCsv(const ScaleResult& result);
void WriteScaleChart(const ScaleResult& result, const std::filesystem::path& png, std::vector<std::string>* wrote);

}  // namespace mmt::bench
