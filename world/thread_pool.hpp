// A fixed set of worker threads for loops whose iterations are independent: each iteration
// writes only its own results, so what a loop computes does not depend on the threads' timing.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ugvmav::world {

/// Runs the iterations of a loop on `threads` threads: the caller and threads - 1 workers that
/// wait between loops.
class ThreadPool {
 public:
  /// A pool of `threads` threads in all (>= 1; 1: every loop runs on the caller, no worker).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// The threads a loop runs on, the caller included.
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  /// Runs body(i) for every i in [0, count), spread over the pool's threads, and returns when all
  /// have run. An exception thrown by an iteration is rethrown here (of several, the one of the
  /// lowest i) once every iteration has ended.
  void parallelFor(std::size_t count, const std::function<void(std::size_t)>& body);

 private:
  void work();
  // Takes iterations of the current loop until none is left; returns after its last one.
  void drain();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(std::size_t)>* body_ = nullptr;
  std::size_t count_ = 0, next_ = 0, finished_ = 0;
  std::size_t generation_ = 0;
  bool stopping_ = false;
  std::vector<std::exception_ptr> errors_;  ///< per iteration of the current loop
};

/// One worker thread that runs tasks one at a time in the order they were submitted, while the
/// submitter goes on: each task sees what the ones before it wrote, so what they compute does not
/// depend on the threads' timing as long as the submitter touches none of it before `wait()`.
class SerialWorker {
 public:
  SerialWorker();
  /// Waits for the task that is running, drops those not yet started, and ends the thread.
  ~SerialWorker();
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  /// Queues `task` to run after every task submitted before it; returns its ticket, the number of
  /// tasks submitted so far with it (1, 2, ...).
  std::uint64_t submit(std::function<void()> task);
  /// Returns once every submitted task has run. The first exception a task threw is rethrown here
  /// (once; the tasks queued after it are dropped).
  void wait();
  /// Returns once the task with `ticket` and those before it have run (the later ones may still
  /// run meanwhile); rethrows as wait() does.
  void waitFor(std::uint64_t ticket);

 private:
  void work();

  std::mutex mutex_;
  // The worker waits on `work_`; waiters on `done_`, woken only once the lowest ticket any of
  // them waits for (`wake_at_`) has run or an error is held (not after every task).
  std::condition_variable work_, done_;
  std::deque<std::function<void()>> queue_;
  std::uint64_t submitted_ = 0, ended_ = 0;  ///< tasks submitted; tasks run or dropped
  std::uint64_t wake_at_ = UINT64_MAX;
  bool stopping_ = false;
  std::exception_ptr error_;
  std::thread thread_;  ///< last: started once everything it uses exists
};

/// The number of cores this process may run on (its affinity mask), at least 1.
int availableCores();

}  // namespace ugvmav::world
