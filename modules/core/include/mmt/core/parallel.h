#pragma once
// Independent work split over threads: frames, views and sweep points.

#include <algorithm>
#include <functional>
#include <thread>

namespace mmt {

// Threads to use: `requested` if positive, else the process's default: the machine's hardware
// threads, unless SetDefaultThreadCount set one (a rank of an MPI job: its share of the node).
int ThreadCount(int requested = 0);
// Sets what ThreadCount(0) returns (0: the hardware threads again).
void SetDefaultThreadCount(int threads);

// Calls fn(i) for i in [0, n) on up to `threads` threads (the caller and threads - 1 helpers),
// items handed out in order. The first exception thrown by any call is rethrown here after every
// helper has stopped. The helpers are the process's pool of workers (started when first needed,
// kept until exit): starting and joining threads per call cost about 44 us a call on these
// machines, and tracking makes about a hundred calls a frame. A call made inside another call's
// item works on its own items and is helped by idle workers only, so it never waits for a busy one.
void ParallelFor(int n, const std::function<void(int)>& fn, int threads = 0);

}  // namespace mmt
