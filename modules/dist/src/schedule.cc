#include "mmt/dist/schedule.h"

#include <algorithm>
#include <numeric>

#include "mmt/core/error.h"

namespace mmt::dist {

std::vector<int> LongestFirst(const std::vector<double>& costs) {
  std::vector<int> order(costs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return costs[a] > costs[b]; });
  return order;
}

Schedule SimulateLongestFirst(const std::vector<double>& costs, int workers, double overhead) {
  if (workers < 1) throw Error("schedule: needs at least one worker, got " + std::to_string(workers));
  for (size_t i = 0; i < costs.size(); ++i) {
    if (!(costs[i] >= 0)) throw Error("schedule: item " + std::to_string(i) + " has a negative or undefined cost");
  }
  Schedule s;
  s.worker.assign(costs.size(), -1);
  s.start.assign(costs.size(), 0);
  s.finish.assign(costs.size(), 0);
  s.load.assign(workers, 0);
  std::vector<double> free_at(workers, 0);
  for (const int i : LongestFirst(costs)) {
    const int w = static_cast<int>(std::min_element(free_at.begin(), free_at.end()) - free_at.begin());
    s.worker[i] = w;
    s.start[i] = free_at[w];
    free_at[w] += costs[i] + overhead;
    s.finish[i] = free_at[w];
    s.load[w] += costs[i] + overhead;
  }
  // The last to finish (of equals, the longest): the item a better split would have to move.
  for (size_t i = 0; i < costs.size(); ++i) {
    const int l = s.last_item;
    if (l < 0 || s.finish[i] > s.finish[l] || (s.finish[i] == s.finish[l] && costs[i] > costs[l])) s.last_item = static_cast<int>(i);
  }
  if (s.last_item >= 0) s.makespan = s.finish[s.last_item];
  return s;
}

}  // namespace mmt::dist
