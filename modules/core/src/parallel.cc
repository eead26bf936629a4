#include "mmt/core/parallel.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>

namespace mmt {
namespace {

std::atomic<int> g_default_threads{0};

// One ParallelFor call: its items, handed out by `next`, and the workers helping with it.
struct Job {
  const std::function<void(int)>* fn = nullptr;
  int n = 0;
  std::atomic<int> next{0};
  int helpers = 0;  // workers inside Work(), guarded by the pool's mutex
  std::condition_variable done;  // helpers fell to 0
  std::mutex error_mutex;
  std::exception_ptr error;

  void Work() {
    for (int i = next++; i < n; i = next++) {
      try {
        (*fn)(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  }
};

class Pool {
 public:
  // Never destroyed: at exit its workers may still be waiting for work.
  static Pool& Get() {
    static Pool* pool = new Pool;
    return *pool;
  }

  // Offers the job to `helpers` workers, works on it here, and returns when no worker is inside it
  // (entries no worker took are withdrawn: by then every item has been taken).
  void Run(Job* job, int helpers) {
    {
      std::lock_guard lock(mutex_);
      while (workers_ < helpers) {
        std::thread([this] { Serve(); }).detach();
        ++workers_;
      }
      for (int k = 0; k < helpers; ++k) queue_.push_back(job);
    }
    work_.notify_all();
    job->Work();
    std::unique_lock lock(mutex_);
    std::erase(queue_, job);
    job->done.wait(lock, [job] { return job->helpers == 0; });
  }

 private:
  void Serve() {
    std::unique_lock lock(mutex_);
    for (;;) {
      work_.wait(lock, [this] { return !queue_.empty(); });
      Job* job = queue_.front();
      queue_.pop_front();
      ++job->helpers;
      lock.unlock();
      job->Work();
      lock.lock();
      if (--job->helpers == 0) job->done.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable work_;
  std::deque<Job*> queue_;
  int workers_ = 0;
};

}  // namespace

void ParallelFor(int n, const std::function<void(int)>& fn, int threads) {
  const int t = std::min(ThreadCount(threads), n);
  if (t <= 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  Job job;
  job.fn = &fn;
  job.n = n;
  Pool::Get().Run(&job, t - 1);
  if (job.error) std::rethrow_exception(job.error);
}

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  const int d = g_default_threads.load(std::memory_order_relaxed);
  if (d > 0) return d;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void SetDefaultThreadCount(int threads) { g_default_threads.store(std::max(0, threads), std::memory_order_relaxed); }

}  // namespace mmt
