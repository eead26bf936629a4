// A job of seven work items for the work queue's tests under mpirun (dist_test.cc): item i, of
// cost i + 1, sleeps 30 ms a unit of cost and returns a text computed from i alone. Rank 0 prints
// a line per item (its result, the rank that ran it) and the ranks that took part.
// MMT_TEST_FAIL_ITEM=i makes item i throw; MMT_TEST_KILL_ITEM=i makes the rank running it kill
// itself (SIGKILL) once the item has started; MMT_TEST_KILL_RANK0=1 makes rank 0 kill itself on the
// first item it runs, saying which first. MMT_TEST_KEEP_DIR=D keeps the finished items there
// (dist::KeepFinishedItems) and removes them once the job is done.

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"

int main(int argc, char** argv) {
  const mmt::dist::World& w = mmt::dist::Init(&argc, &argv);
  const char* fail = std::getenv("MMT_TEST_FAIL_ITEM");
  const char* kill = std::getenv("MMT_TEST_KILL_ITEM");
  const char* kill_rank0 = std::getenv("MMT_TEST_KILL_RANK0");
  const char* keep_dir = std::getenv("MMT_TEST_KEEP_DIR");
  mmt::dist::KeepFinishedItems keep(keep_dir ? keep_dir : "", "helper job", keep_dir ? "seven items" : "");
  std::vector<mmt::dist::WorkItem> items;
  for (int i = 0; i < 7; ++i) items.push_back({"item " + std::to_string(i), static_cast<double>(i + 1)});
  const auto runs = mmt::dist::RunItems(items, [&](int i) {
    if (kill && std::atoi(kill) == i) ::raise(SIGKILL);
    if (kill_rank0 && w.rank == 0) {
      std::fprintf(stderr, "helper: rank 0 kills itself on item %d\n", i);
      std::fflush(stderr);
      ::raise(SIGKILL);
    }
    if (fail && std::atoi(fail) == i) throw std::runtime_error("item " + std::to_string(i) + " failed on purpose");
    std::this_thread::sleep_for(std::chrono::milliseconds(30 * (i + 1)));
    unsigned long long h = 1469598103934665603ull;
    for (int k = 0; k <= 1000 * i; ++k) h = (h ^ static_cast<unsigned>(k)) * 1099511628211ull;
    return std::to_string(i) + ":" + std::to_string(h);
  });
  if (w.rank == 0) {
    std::set<int> ranks;
    for (size_t i = 0; i < runs.size(); ++i) {
      std::printf("result %zu %s rank %d kept %d\n", i, runs[i].result.c_str(), runs[i].rank, runs[i].kept ? 1 : 0);
      ranks.insert(runs[i].rank);
    }
    std::printf("ranks %zu of %d\n", ranks.size(), w.size);
  }
  keep.Done();
  mmt::dist::Finalize();
  return 0;
}
