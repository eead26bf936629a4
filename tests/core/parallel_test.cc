// ParallelFor on the process's pool: every item once, nested calls, errors, more threads than
// cores, and the items actually spread over threads.

#include "mmt/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace mmt {
namespace {

TEST(ParallelFor, RunsEveryItemOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8, 0}) {
    for (int n : {0, 1, 2, 7, 1000}) {
      std::vector<std::atomic<int>> hits(n);
      ParallelFor(
          n, [&](int i) { ++hits[i]; }, threads);
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "item " << i << " of " << n << ", " << threads << " threads";
    }
  }
}

TEST(ParallelFor, NestedCallsFinishAndRunEveryItemOnce) {
  constexpr int kOuter = 64, kInner = 33;
  std::vector<std::atomic<int>> hits(kOuter * kInner);
  ParallelFor(
      kOuter,
      [&](int i) {
        ParallelFor(
            kInner,
            [&](int j) {
              ParallelFor(
                  1, [&](int) { ++hits[i * kInner + j]; }, 4);
            },
            4);
      },
      4);
  for (size_t k = 0; k < hits.size(); ++k) ASSERT_EQ(hits[k].load(), 1) << k;
}

TEST(ParallelFor, RethrowsTheFirstErrorAfterEveryHelperStopped) {
  std::atomic<int> running{0}, after{0};
  try {
    ParallelFor(
        10000,
        [&](int i) {
          ++running;
          if (i == 100) throw std::runtime_error("item 100");
          --running;
        },
        4);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 100");
  }
  EXPECT_EQ(running.load(), 1);  // only the item that threw is unfinished: no helper still inside
  // The pool still works afterwards.
  ParallelFor(
      100, [&](int) { ++after; }, 4);
  EXPECT_EQ(after.load(), 100);
}

TEST(ParallelFor, SpreadsItemsOverThreads) {
  // Items that wait for each other can only finish if two threads run them at once.
  std::atomic<int> arrived{0};
  std::mutex m;
  std::set<std::thread::id> ids;
  ParallelFor(
      2,
      [&](int) {
        {
          std::lock_guard lock(m);
          ids.insert(std::this_thread::get_id());
        }
        ++arrived;
        while (arrived.load() < 2) std::this_thread::yield();
      },
      2);
  EXPECT_EQ(ids.size(), 2u);
}

}  // namespace
}  // namespace mmt
