#include "mmt/dist/work_queue.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/resume.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/schedule.h"

namespace mmt::dist {
namespace {

// Each call of RunItems is a round with tags of its own, so that a rank already asking for the
// next round's items is not answered by this round's queue, still waiting for the others' last
// results. Every rank calls RunItems in the same order (a collective), so the rounds agree.
// Per round: worker -> rank 0 "<done item> <ms>\n<result>" (done item -1: the first request), and
// rank 0 -> worker the next item, -1 when there is none.
int g_round = 0;
int RequestTag(int round) { return 7200 + 2 * (round % 4000); }
int AssignTag(int round) { return RequestTag(round) + 1; }

// Items inside an item (mmt bench all's model stage runs mmt bench model's items) run on the rank
// that runs the outer item, in turn.
thread_local int g_inside_item = 0;

std::vector<RoundLog> g_log;

// The round's items and their runs (without results) in the log.
void Log(const std::vector<WorkItem>& items, const std::vector<ItemRun>& runs) {
  RoundLog r;
  r.items = items;
  for (const ItemRun& run : runs) r.runs.push_back({std::string(), run.rank, run.ms});
  g_log.push_back(std::move(r));
}

// The innermost KeepFinishedItems open (only the thread that runs the job's rounds uses it).
KeepFinishedItems* g_keep = nullptr;

// What a rank says when the launcher stops the job (SIGTERM: Open MPI's mpirun sends it to every
// rank when one has died, SLURM when the time limit is reached): the items in progress, so that
// beside the launcher's line naming the rank that died the item it was running is named too. The
// text is made when items change hands (two buffers, switched atomically) and only written out
// in the handler (write(2) is safe there).
struct StopNote {
  char text[2][16384] = {};
  std::atomic<int> current{0};
  std::atomic<size_t> length{0};
  void Set(const std::string& s) {
    const int next = 1 - current.load();
    const size_t n = std::min(s.size(), sizeof(text[next]) - 1);
    std::memcpy(text[next], s.data(), n);
    text[next][n] = '\0';
    length.store(0);
    current.store(next);
    length.store(n);
  }
};
StopNote g_note;

// Rank 0 knows every rank's item, but when rank 0 itself dies nobody else does: it notes the item
// it works on in a file (Rank0NoteFile), which rank 1 prints when the launcher stops it. Either of
// them removes the file then; rank 0 also when it has no item left in the round, or before it ends
// the job over an item's error.
char g_rank0_file[4096] = {};  // rank 0 and rank 1, while a round runs
bool g_print_rank0_file = false;  // rank 1
// The kept items' folder and its parent when the note is in it: removed after the note when that
// leaves them empty (rank 0 died before any item finished).
char g_rank0_dirs[2][4096] = {};

// Removes rank 0's note, and the kept items' folder and its parent when that leaves them empty
// (no item had finished). Only calls that are safe in a signal handler.
void RemoveRank0Note() {
  if (g_rank0_file[0] == '\0') return;
  ::unlink(g_rank0_file);
  for (const char* dir : g_rank0_dirs)
    if (dir[0] != '\0') ::rmdir(dir);  // only when empty
}

extern "C" void OnStop(int sig) {
  const int c = g_note.current.load();
  const size_t n = g_note.length.load();
  if (n > 0) {
    const ssize_t ignored = ::write(2, g_note.text[c], n);
    (void)ignored;
  }
  if (g_print_rank0_file && g_rank0_file[0] != '\0') {
    const int fd = ::open(g_rank0_file, O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      static char line[4096];
      const ssize_t got = ::read(fd, line, sizeof line);
      ::close(fd);
      if (got > 0) {
        const ssize_t ignored = ::write(2, line, static_cast<size_t>(got));
        (void)ignored;
      }
    }
  }
  RemoveRank0Note();
  std::signal(sig, SIG_DFL);
  ::raise(sig);
}

class StopHandler {
 public:
  // `rank0_file`: where rank 0 notes its item (empty: nowhere), for `rank` 0 and 1; `kept_dir`:
  // the kept items' folder when the note is in it.
  StopHandler(int rank, const std::filesystem::path& rank0_file, const std::filesystem::path& kept_dir) {
    if ((rank == 0 || rank == 1) && Copy(rank0_file, g_rank0_file)) {
      g_print_rank0_file = rank == 1;
      if (!kept_dir.empty() && rank0_file.parent_path() == kept_dir) {
        Copy(kept_dir, g_rank0_dirs[0]);
        Copy(kept_dir.parent_path(), g_rank0_dirs[1]);
      }
    }
    struct sigaction sa = {};
    sa.sa_handler = OnStop;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGTERM, &sa, &old_);
  }
  ~StopHandler() {
    ::sigaction(SIGTERM, &old_, nullptr);
    g_note.Set("");
    g_rank0_file[0] = '\0';
    g_print_rank0_file = false;
    for (char* dir : g_rank0_dirs) dir[0] = '\0';
  }
  StopHandler(const StopHandler&) = delete;
  StopHandler& operator=(const StopHandler&) = delete;

 private:
  // A path into one of the handler's buffers, when it is not empty and fits.
  static bool Copy(const std::filesystem::path& path, char (&to)[4096]) {
    const std::string s = path.string();
    if (s.empty() || s.size() >= sizeof to) return false;
    std::memcpy(to, s.c_str(), s.size() + 1);
    return true;
  }

  struct sigaction old_ = {};
};

// A part of a file name: letters and digits as they are, anything else '_'.
std::string FileNamePart(const std::string& s) {
  std::string name;
  for (char c : s) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name;
}

// Where rank 0 notes its item: in the kept items' folder when the job keeps them (on the cache,
// which every rank reaches), else in the temporary folder under the job's id (PMIx's namespace,
// as Open MPI and SLURM's srun set it, or SLURM's job and step), which the ranks on rank 0's node
// share; empty without either. Every rank finds the same.
std::filesystem::path Rank0NoteFile() {
  if (g_keep && !g_keep->dir().empty()) return g_keep->dir() / "rank0_item.txt";
  std::string job;
  if (const char* ns = std::getenv("PMIX_NAMESPACE")) {
    job = ns;
  } else if (const char* id = std::getenv("SLURM_JOB_ID")) {
    const char* step = std::getenv("SLURM_STEP_ID");
    job = std::string(id) + "." + (step ? step : "0");
  }
  if (job.empty()) return {};
  std::error_code ec;
  const std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);
  if (ec) return {};
  return tmp / ("mmt-" + FileNamePart(job) + "-rank0_item.txt");
}

// Rank 0's note of the item it works on ("": none, the note is removed). Best effort: a note that
// cannot be written costs only that line, once said.
void NoteRank0Item(const std::filesystem::path& file, const std::string& item_name) {
  if (file.empty()) return;
  if (item_name.empty()) {
    std::error_code ec;
    std::filesystem::remove(file, ec);
    return;
  }
  try {
    WriteFileAtomic(file, "mmt: rank 0 (" + Current().node + ") was on work item '" + item_name + "' (as it noted in " + file.string() + ")\n");
  } catch (const std::exception& e) {
    static std::once_flag said;
    std::call_once(said, [&] { std::fprintf(stderr, "mmt: rank 0's work item is not noted for the other ranks (%s)\n", e.what()); });
  }
}

// A blocking MPI receive busy-polls (Open MPI's default): a rank waiting for its next item, or for
// rank 0 to finish the round, would spin a core the working ranks on its node could use (a model
// build's turntable went 4.9 -> 6.7 s beside a waiting rank here). This one sleeps 1 ms between
// looks.
std::string ReceiveWaiting(int from_rank, int tag) {
  while (!Waiting(from_rank, tag)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return Receive(from_rank, tag);
}

std::string InProgress(const std::vector<WorkItem>& items, const std::vector<int>& running) {
  std::string s;
  for (size_t r = 0; r < running.size(); ++r) {
    if (running[r] < 0) continue;
    s += (s.empty() ? "" : "; ") + std::string("rank ") + std::to_string(r) + ": '" + items[running[r]].name + "'";
  }
  if (s.empty()) return "";
  return "mmt: the job was stopped with work items in progress (" + s +
         "); the items that finished are kept: the same command again resumes from them (docs/scale.md)\n";
}

ItemRun RunOne(const std::vector<WorkItem>& items, const std::function<std::string(int)>& fn, int i) {
  ItemRun r;
  r.rank = Current().rank;
  Timer t;
  struct Inside {
    Inside() { ++g_inside_item; }
    ~Inside() { --g_inside_item; }
  } inside;
  try {
    r.result = fn(i);
  } catch (const std::exception& e) {
    const World& w = Current();
    if (w.size == 1) throw;
    if (w.rank == 0) RemoveRank0Note();  // the error names the item
    AbortJob("mmt: rank " + std::to_string(w.rank) + " (" + w.node + "), work item '" + items[i].name + "': " + e.what());
  }
  r.ms = t.ElapsedMs();
  return r;
}

}  // namespace

std::vector<ItemRun> RunItems(const std::vector<WorkItem>& items, const std::function<std::string(int)>& fn) {
  const World& w = Current();
  std::vector<double> costs;
  for (const auto& it : items) costs.push_back(it.cost);
  std::vector<ItemRun> runs(items.size());
  // Items a run before kept (KeepFinishedItems): rank 0 reads the kept runs and saves the new ones.
  KeepFinishedItems* keep = g_inside_item == 0 && w.rank == 0 && g_keep && !g_keep->dir().empty() ? g_keep : nullptr;
  std::vector<std::filesystem::path> kept_files;
  if (keep)
    for (const WorkItem& item : items) kept_files.push_back(keep->NextFile(item.name));
  std::vector<int> order;
  int kept = 0;
  for (const int i : LongestFirst(costs)) {
    if (keep && keep->Load(kept_files[i], items[i].name, &runs[i])) {
      ++kept;
    } else {
      order.push_back(i);
    }
  }
  if (kept > 0) {
    std::printf("mmt: %d of %zu work items kept from the run before (%s)\n", kept, items.size(), items[0].name.c_str());
    std::fflush(stdout);
  }
  auto save = [&](int i) {
    if (keep) keep->Save(kept_files[i], items[i].name, runs[i]);
  };
  if (!w.mpi || w.size == 1 || g_inside_item > 0) {
    for (const int i : order) {
      runs[i] = RunOne(items, fn, i);
      save(i);
    }
    if (g_inside_item == 0 && !items.empty()) Log(items, runs);
    return runs;
  }
  const std::filesystem::path rank0_file = Rank0NoteFile();
  const StopHandler stop_handler(w.rank, rank0_file, g_keep ? g_keep->dir() : std::filesystem::path());
  const int round = g_round++;
  const int request_tag = RequestTag(round), assign_tag = AssignTag(round);
  if (w.rank != 0) {
    std::string request = "-1 0\n";
    for (;;) {
      Send(0, request_tag, request);
      const int i = std::stoi(ReceiveWaiting(0, assign_tag));
      if (i < 0) break;
      std::vector<int> mine(w.size, -1);
      mine[w.rank] = i;
      g_note.Set(InProgress(items, mine));
      const ItemRun r = RunOne(items, fn, i);
      request = std::to_string(i) + " " + std::to_string(r.ms) + "\n" + r.result;
    }
    return {};
  }
  // Rank 0: the queue is served on a thread of its own (polling, so that it does not spin a core
  // in a blocking receive) while this thread works on items from the same queue.
  std::mutex mutex;
  size_t next = 0;
  std::vector<int> running(w.size, -1);  // the item each rank works on
  auto take = [&](int rank) -> int {
    std::lock_guard lock(mutex);
    running[rank] = next < order.size() ? order[next++] : -1;
    g_note.Set(InProgress(items, running));
    return running[rank];
  };
  std::thread server([&] {
    try {
      int stopped = 0;
      while (stopped < w.size - 1) {
        if (!Waiting(-1, request_tag)) {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
          continue;
        }
        int source = -1;
        const std::string msg = Receive(-1, request_tag, &source);
        const size_t eol = msg.find('\n');
        if (eol == std::string::npos) throw Error("work queue: a malformed request from rank " + std::to_string(source));
        const size_t space = msg.find(' ');
        const int done = std::stoi(msg.substr(0, space));
        if (done >= 0 && done < static_cast<int>(runs.size())) {
          runs[done].rank = source;
          runs[done].ms = std::stod(msg.substr(space + 1, eol - space - 1));
          runs[done].result = msg.substr(eol + 1);
          save(done);
        }
        const int i = take(source);
        Send(source, assign_tag, std::to_string(i));
        if (i < 0) ++stopped;
      }
    } catch (const std::exception& e) {
      // The other ranks wait on this queue: end them all.
      AbortJob(std::string("mmt: rank 0's work queue: ") + e.what());
    }
  });
  // Rank 0's note written outside the queue's lock (the cache may be a slow network file system,
  // and the server thread hands the other ranks their items under it).
  for (int i = take(0); i >= 0; i = take(0)) {
    NoteRank0Item(rank0_file, items[i].name);
    runs[i] = RunOne(items, fn, i);
    save(i);
  }
  NoteRank0Item(rank0_file, "");
  server.join();
  if (!items.empty()) Log(items, runs);
  return runs;
}

KeepFinishedItems::KeepFinishedItems(const std::filesystem::path& base, const std::string& what, const std::string& settings) : outer_(g_keep) {
  g_keep = this;
  if (settings.empty() || g_inside_item > 0) return;
  about_ = what + "\n" + settings;
  dir_ = base / (FileNamePart(what) + "-" + DigestHex(about_));
}

// An item's saved run: its name (checked on reading: a digest could collide), rank, time, result.
bool KeepFinishedItems::Load(const std::filesystem::path& file, const std::string& item_name, ItemRun* run) const {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return false;
  try {
    const std::string bytes = ReadTextFile(file);
    ByteReader in(bytes);
    if (in.GetString() != item_name) return false;
    ItemRun r;
    r.rank = in.Get<int>();
    r.ms = in.Get<double>();
    r.result = in.GetString();
    if (!in.AtEnd()) return false;
    r.kept = true;
    *run = std::move(r);
    return true;
  } catch (const std::exception&) {
    return false;  // cut short or unreadable: the item runs again
  }
}

void KeepFinishedItems::Save(const std::filesystem::path& file, const std::string& item_name, const ItemRun& run) {
  std::call_once(described_, [&] {
    try {
      // What the folder's results were made with, for a reader (the name's digest is of it).
      WriteFileAtomic(dir_ / "settings.txt", about_);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mmt: finished items are not kept for a rerun (%s)\n", e.what());
      failed_ = true;
    }
  });
  if (failed_) return;
  ByteWriter w;
  w.PutString(item_name);
  w.Put(run.rank);
  w.Put(run.ms);
  w.PutString(run.result);
  try {
    WriteFileAtomic(file, w.bytes());
  } catch (const std::exception& e) {
    // Keeping is for a rerun's sake: a file that cannot be written costs that item's time then.
    std::fprintf(stderr, "mmt: the finished item '%s' is not kept for a rerun (%s)\n", item_name.c_str(), e.what());
  }
}

KeepFinishedItems::~KeepFinishedItems() { g_keep = outer_; }

std::filesystem::path KeepFinishedItems::NextFile(const std::string& item_name) {
  const int occurrence = seen_[item_name]++;
  return dir_ / (DigestHex(item_name) + "-" + std::to_string(occurrence) + ".item");
}

void KeepFinishedItems::Done() {
  if (!dir_.empty() && Current().rank == 0) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    std::filesystem::remove(dir_.parent_path(), ec);  // when no other job's are there
  }
  dir_.clear();
}

const std::vector<RoundLog>& ItemLog() { return g_log; }
void ClearItemLog() { g_log.clear(); }
bool InsideItem() { return g_inside_item > 0; }

bool WritesOutputs() { return g_inside_item > 0 || Current().rank == 0; }

int ItemRanks() { return g_inside_item > 0 ? 1 : Current().size; }

// No items: rank 0 answers each other rank's first request once it is here itself, and leaves
// once every other rank has asked.
void SyncRanks() {
  RunItems({}, [](int) { return std::string(); });
}

std::vector<ItemRun> RunItemsForAll(const std::vector<WorkItem>& items, const std::function<std::string(int)>& fn) {
  std::vector<ItemRun> runs = RunItems(items, fn);
  const World& w = Current();
  if (!w.mpi || w.size == 1 || g_inside_item > 0) return runs;
  // Sent to each rank (not MPI_Bcast, whose wait spins: see ReceiveWaiting), with the round's tag.
  const int tag = AssignTag(g_round - 1);
  if (w.rank == 0) {
    ByteWriter out;
    for (const ItemRun& r : runs) {
      out.PutString(r.result);
      out.Put(r.rank);
      out.Put(r.ms);
    }
    for (int r = 1; r < w.size; ++r) Send(r, tag, out.bytes());
    return runs;
  }
  const std::string all = ReceiveWaiting(0, tag);
  ByteReader in(all);
  runs.resize(items.size());
  for (ItemRun& r : runs) {
    r.result = in.GetString();
    r.rank = in.Get<int>();
    r.ms = in.Get<double>();
  }
  return runs;
}

}  // namespace mmt::dist
