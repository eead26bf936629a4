#pragma once
// A job's independent work items spread over the ranks of the world (cluster.h), longest first:
// rank 0 keeps the queue (on a thread of its own, while it works on items too), every rank asks
// for the next item when it is free, and each item's result (bytes: a JSON text, say) goes back
// to rank 0 with the request for the next. In a world of one the items simply run in turn. What
// an item computes must not depend on the rank or the threads that compute it, so that every
// result is the same under any number of ranks.

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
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
  bool kept = false;  // taken from a run before (KeepFinishedItems): rank and time are that run's
};

// Runs fn(i) for every item, longest first. Rank 0 gets every item's run in item order; the other
// ranks get an empty vector. An exception thrown by fn on any rank ends the job on every rank with
// that message, naming the rank and the item.
std::vector<ItemRun> RunItems(const std::vector<WorkItem>& items, const std::function<std::string(int)>& fn);

// A job's finished items kept for a rerun (docs/scale.md, "Resuming"). While one is open, each
// round RunItems runs outside items saves every finished item's result, rank and time in a file
// of its own under `base`/<what>-<digest of what and settings>/ (rank 0 writes it, renamed into
// place, as the result arrives), and takes the result of an item that a run before with the same
// `what` and `settings` saved instead of running that item again. An item is known by its name
// and how many items of that name came before it under this scope (so a round that runs under
// some numbers of ranks only, such as the demo's syntheses, moves no other item's key).
// `settings` is everything the results depend on (mmt's command line, its binary and the files
// it names); empty, nothing is kept. Every rank opens it at the same point with the same
// arguments. Done() once the job's outputs are written removes the saved results; a job that
// stops (an error, a killed rank, a time limit) leaves them for the next run. Items are kept as
// results: what an item wrote to files beside its result is there from the run that kept it.
class KeepFinishedItems {
 public:
  KeepFinishedItems(const std::filesystem::path& base, const std::string& what, const std::string& settings);
  ~KeepFinishedItems();
  KeepFinishedItems(const KeepFinishedItems&) = delete;
  KeepFinishedItems& operator=(const KeepFinishedItems&) = delete;
  const std::filesystem::path& dir() const { return dir_; }  // empty when nothing is kept
  void Done();
  // The file an item's run is kept in: the item's next occurrence under this scope (RunItems').
  std::filesystem::path NextFile(const std::string& item_name);
  // Saves an item's run there (RunItems' rank 0, from either of its threads); the folder and its
  // settings.txt are made with the first, so a job that stops before any item (bad input) leaves
  // nothing behind.
  void Save(const std::filesystem::path& file, const std::string& item_name, const ItemRun& run);
  // The run saved there, when it is whole and of that item (else the item runs again).
  bool Load(const std::filesystem::path& file, const std::string& item_name, ItemRun* run) const;

 private:
  std::filesystem::path dir_;
  std::string about_;  // what and settings, for settings.txt
  std::once_flag described_;
  std::atomic<bool> failed_{false};
  std::map<std::string, int> seen_;  // items of each name so far
  KeepFinishedItems* outer_ = nullptr;
};

// Every round of items this process ran (alone) or served (rank 0), outside items: each item's
// name, rank and time, for the simulation of more ranks (mmt bench scale, docs/scale.md). The
// other ranks' log is empty.
struct RoundLog {
  std::vector<WorkItem> items;
  std::vector<ItemRun> runs;  // results left out
};
const std::vector<RoundLog>& ItemLog();
void ClearItemLog();
// Whether this thread runs inside a work item (its own rounds then run in turn and are not logged).
bool InsideItem();

// The ranks RunItems spreads items over from here: the world's, or 1 inside a work item (whose own
// items run in turn on its rank).
int ItemRanks();

// Whether this thread writes a spreading job's reports: alone, on rank 0, or inside a work item
// (whose rank runs the item's own items in turn, as alone).
bool WritesOutputs();

// Every rank waits here until every other has come here too (a no-op inside a work item): after
// rank 0 has written what the others read next.
void SyncRanks();

// The same, and then every rank gets every item's run (rank 0 sends them out): for a step whose
// results the next step's items need wherever they run.
std::vector<ItemRun> RunItemsForAll(const std::vector<WorkItem>& items, const std::function<std::string(int)>& fn);

}  // namespace mmt::dist
