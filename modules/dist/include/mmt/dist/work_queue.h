#pragma once
// A job's independent work items spread over the ranks of the world (cluster.h), longest first:
// rank 0 keeps the queue (on a thread of its own, while it works on items too), every rank asks
// for the next item when it is free, and each item's result (bytes: a JSON text, say) goes back
// to rank 0 with the request for the next. In a world of one the items simply run in turn. What
// an item computes must not depend on the rank or the threads that compute it, so that every
// result is the same under any number of ranks.

#include <functional>
#include <string>
#include <vector>

namespace mmt::dist {

struct WorkItem {
  std::string name;  // for messages: "model subject2", "render frames 0-29 of rig0"
  double cost = 1;  // an estimate (seconds, or anything proportional): only the order uses it
};

struct ItemRun {
  std::string result;
  int rank = 0;  // who ran it
  double ms = 0;  // its time there
};

// Runs fn(i) for every item, longest first. Rank 0 gets every item's run in item order; the other
// ranks get an empty vector. An exception thrown by fn on any rank ends the job on every rank with
// that message, naming the rank and the item.
std::vector<ItemRun> RunItems(const std::vector<WorkItem>& items, const std::function<std::string(int)>& fn);

}  // namespace mmt::dist
