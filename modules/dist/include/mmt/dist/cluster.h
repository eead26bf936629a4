#pragma once
// One process of a job: alone, or one rank of several under MPI (mpirun, srun). The same binary
// does both: MPI is started only when an MPI launcher started the process (its environment says
// so), so `mmt ...` alone never touches MPI, and a build without MPI (-DMMT_WITH_MPI=OFF) is always
// a world of one. One thread at a time talks to MPI (MPI_THREAD_SERIALIZED: the work queue's
// thread on rank 0 while the main thread works); MPI's headers stay in cluster.cc.

#include <string>
#include <vector>

namespace mmt::dist {

struct World {
  int rank = 0, size = 1;  // in the job
  int local_rank = 0, local_size = 1;  // among the ranks on this node
  std::string node;  // this node's host name
  bool mpi = false;  // MPI was started (a launcher started more than a world of one, or one)
};

// Starts MPI when the process was launched by an MPI launcher (Open MPI's mpirun, Hydra, SLURM's
// srun with PMI/PMIx), and sets the default thread count of this rank (ThreadCount(0)): the CPUs
// this process may run on when the launcher bound it to fewer than the node's, else the node's
// divided by the ranks on it. Once per process; later calls return the same world.
const World& Init(int* argc, char*** argv);
// The world (a world of one before Init, or without a launcher).
const World& Current();
// Whether this binary was built with MPI.
bool BuiltWithMpi();
// Ends MPI if Init started it (every rank must call it; a no-op otherwise).
void Finalize();

// " (rank N)" under several ranks, nothing alone: for the lines a rank prints its times on.
std::string RankLabel(int rank);

// Collectives over every rank of the world (no-ops in a world of one).
void Barrier();
// Rank 0 gets every rank's bytes in rank order; the other ranks get an empty vector.
std::vector<std::string> GatherToRoot(const std::string& mine);
// Every rank gets rank 0's bytes.
std::string BroadcastFromRoot(const std::string& root_bytes);
// Ends every rank of the job with `code` after printing `message` on this one.
[[noreturn]] void AbortJob(const std::string& message, int code = 1);

// Point to point, for the work queue (work_queue.cc): bytes with a tag.
void Send(int to_rank, int tag, const std::string& bytes);
// Receives from `from_rank` (-1: any); returns the bytes and sets *source. Blocks.
std::string Receive(int from_rank, int tag, int* source = nullptr);
// Whether a message with `tag` from `from_rank` (-1: any) is waiting (never blocks).
bool Waiting(int from_rank, int tag);

}  // namespace mmt::dist
