#include "mmt/dist/cluster.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"

#if MMT_HAVE_MPI
#include <mpi.h>
#endif

namespace mmt::dist {
namespace {

World g_world;
bool g_started = false;  // Init ran
bool g_finalized = false;

std::string HostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

// The CPUs this process may run on (its affinity mask: a launcher's binding, a cgroup's cpuset).
int AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof(set), &set) != 0) return 0;
  return CPU_COUNT(&set);
}

// Whether an MPI launcher started this process: Open MPI's mpirun, Hydra (MPICH), SLURM's srun
// through PMI-2 or PMIx.
bool LaunchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

// The node's CPUs shared by the ranks on it, but never more than this process may run on (a
// launcher's binding: Open MPI binds each rank to a core when it starts two or fewer).
void SetThreads(const World& w) {
  const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int allowed = AllowedCpus();
  int threads = std::max(1, hardware / std::max(1, w.local_size));
  if (allowed > 0) threads = std::min(threads, allowed);
  SetDefaultThreadCount(threads == hardware ? 0 : threads);
}

#if MMT_HAVE_MPI
void Check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char msg[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, msg, &len);
  throw Error(std::string("MPI: ") + what + ": " + std::string(msg, len));
}
#endif

}  // namespace

const World& Init(int* argc, char*** argv) {
  if (g_started) return g_world;
  g_started = true;
  g_world.node = HostName();
#if MMT_HAVE_MPI
  if (LaunchedByMpi()) {
    int provided = 0;
    Check(MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
    g_world.mpi = true;
    if (provided < MPI_THREAD_SERIALIZED) throw Error("MPI: this MPI library cannot be called from more than one thread (MPI_THREAD_SERIALIZED)");
    MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_world.size);
    MPI_Comm local;
    Check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, g_world.rank, MPI_INFO_NULL, &local), "MPI_Comm_split_type");
    MPI_Comm_rank(local, &g_world.local_rank);
    MPI_Comm_size(local, &g_world.local_size);
    MPI_Comm_free(&local);
  }
#else
  (void)argc;
  (void)argv;
#endif
  SetThreads(g_world);
  return g_world;
}

const World& Current() { return g_world; }

bool BuiltWithMpi() { return MMT_HAVE_MPI != 0; }

void Finalize() {
#if MMT_HAVE_MPI
  if (g_world.mpi && !g_finalized) MPI_Finalize();
#endif
  g_finalized = true;
}

void Barrier() {
#if MMT_HAVE_MPI
  if (g_world.mpi && g_world.size > 1) Check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
#endif
}

std::vector<std::string> GatherToRoot(const std::string& mine) {
  if (!g_world.mpi || g_world.size == 1) return {mine};
#if MMT_HAVE_MPI
  const int n = static_cast<int>(mine.size());
  std::vector<int> sizes(g_world.rank == 0 ? g_world.size : 0), offsets;
  Check(MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
  std::string all;
  if (g_world.rank == 0) {
    int total = 0;
    for (int s : sizes) {
      offsets.push_back(total);
      total += s;
    }
    all.resize(total);
  }
  Check(MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD), "MPI_Gatherv");
  std::vector<std::string> out;
  for (size_t r = 0; r < sizes.size(); ++r) out.push_back(all.substr(offsets[r], sizes[r]));
  return out;
#else
  return {mine};
#endif
}

std::string BroadcastFromRoot(const std::string& root_bytes) {
  if (!g_world.mpi || g_world.size == 1) return root_bytes;
#if MMT_HAVE_MPI
  int n = static_cast<int>(root_bytes.size());
  Check(MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
  std::string bytes = g_world.rank == 0 ? root_bytes : std::string(n, '\0');
  Check(MPI_Bcast(bytes.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD), "MPI_Bcast");
  return bytes;
#else
  return root_bytes;
#endif
}

void AbortJob(const std::string& message, int code) {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::fflush(stderr);
#if MMT_HAVE_MPI
  if (g_world.mpi && g_world.size > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::_Exit(code);
}

void Send(int to_rank, int tag, const std::string& bytes) {
#if MMT_HAVE_MPI
  if (!g_world.mpi) throw Error("dist::Send: not running under MPI");
  Check(MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_CHAR, to_rank, tag, MPI_COMM_WORLD), "MPI_Send");
#else
  (void)to_rank;
  (void)tag;
  (void)bytes;
  throw Error("dist::Send: built without MPI");
#endif
}

std::string Receive(int from_rank, int tag, int* source) {
#if MMT_HAVE_MPI
  if (!g_world.mpi) throw Error("dist::Receive: not running under MPI");
  MPI_Status st;
  Check(MPI_Probe(from_rank < 0 ? MPI_ANY_SOURCE : from_rank, tag, MPI_COMM_WORLD, &st), "MPI_Probe");
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string bytes(n, '\0');
  Check(MPI_Recv(bytes.data(), n, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  if (source) *source = st.MPI_SOURCE;
  return bytes;
#else
  (void)from_rank;
  (void)tag;
  (void)source;
  throw Error("dist::Receive: built without MPI");
#endif
}

bool Waiting(int from_rank, int tag) {
#if MMT_HAVE_MPI
  if (!g_world.mpi) return false;
  int flag = 0;
  Check(MPI_Iprobe(from_rank < 0 ? MPI_ANY_SOURCE : from_rank, tag, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE), "MPI_Iprobe");
  return flag != 0;
#else
  (void)from_rank;
  (void)tag;
  return false;
#endif
}

std::string RankLabel(int rank) { return Current().size > 1 ? " (rank " + std::to_string(rank) + ")" : ""; }

}  // namespace mmt::dist
