#pragma once
// List scheduling, longest first (Graham's LPT): the order a job's work items are handed out in,
// and the makespan that order gives on a number of workers, for docs/scale.md's simulation from
// measured item times.

#include <vector>

namespace mmt::dist {

// Item indices by cost, longest first (equal costs in index order).
std::vector<int> LongestFirst(const std::vector<double>& costs);

struct Schedule {
  double makespan = 0;
  std::vector<int> worker;  // per item: who ran it
  std::vector<double> start, finish;  // per item
  std::vector<double> load;  // per worker: its busy time
  int last_item = -1;  // the item that finishes last: the one that bounds the makespan
};

// Each item, longest first, goes to the worker that is free soonest (the lowest-numbered of
// equals) and costs its time plus `overhead` (the queue's round trip, sending the result).
// `workers` >= 1; costs >= 0.
Schedule SimulateLongestFirst(const std::vector<double>& costs, int workers, double overhead = 0);

}  // namespace mmt::dist
