// A fixed set of worker threads for loops whose iterations are independent: each iteration
// writes only its own results, so what a loop computes does not depend on the threads' timing.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace ugvmav::world {

/// Runs the iterations of a loop on `threads` threads: the caller and threads - 1 workers that
/// wait between loops. Its first worker also runs a queue of tasks in submission order between
/// loops (see SerialWorker), so that a process uses no more threads than it was given.
class ThreadPool {
 public:
  /// A pool of `threads` threads in all (>= 1; 1: every loop runs on the caller, no worker).
  explicit ThreadPool(int threads);
  /// Drops the queued in-order tasks, waits for the one that runs, and ends the workers.
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  /// The threads a loop runs on, the caller included.
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  /// Runs body(i) for every i in [0, count), spread over the pool's threads, and returns when all
  /// have run. An exception thrown by an iteration is rethrown here (of several, the one of the
  /// lowest i) once every iteration has ended. One caller at a time, never an in-order task.
  void parallelFor(std::size_t count, const std::function<void(std::size_t)>& body);

  /// Queues `task` to run on the first worker after every task submitted before it (a loop's
  /// iterations go first: the worker takes up queued tasks only while no loop has iterations
  /// left); returns its ticket, the number of tasks submitted so far with it (1, 2, ...).
  /// Needs a worker (threads() >= 2).
  std::uint64_t submitInOrder(std::function<void()> task);
  /// Returns once the in-order task with `ticket` and those before it have run (the later ones
  /// may still run meanwhile). The first exception such a task threw is rethrown here (once; the
  /// tasks queued after it are dropped).
  void waitInOrderFor(std::uint64_t ticket);
  /// Returns once every in-order task submitted so far has run; rethrows as waitInOrderFor().
  void waitInOrder();
  /// Drops the in-order tasks not yet started and waits for the one that runs, if any.
  void dropInOrder();

 private:
  void work(bool in_order);
  // Takes iterations of the current loop until none is left; returns after its last one.
  void drain();
  // Runs the first queued in-order task; called and returns with `lock` held.
  void runInOrder(std::unique_lock<std::mutex>& lock);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(std::size_t)>* body_ = nullptr;
  std::size_t count_ = 0, next_ = 0, finished_ = 0;
  std::size_t generation_ = 0;
  bool stopping_ = false;
  std::vector<std::exception_ptr> errors_;  ///< per iteration of the current loop

  // The in-order queue. The first worker waits on `queue_work_`; waiters on `queue_done_`, woken
  // only once the lowest ticket any of them waits for (`wake_at_`) has run or an error is held.
  std::condition_variable queue_work_, queue_done_;
  std::deque<std::function<void()>> queue_;
  std::uint64_t submitted_ = 0, ended_ = 0;  ///< in-order tasks submitted; run or dropped
  std::uint64_t wake_at_ = UINT64_MAX;
  bool running_in_order_ = false;  ///< the first worker is inside an in-order task
  std::exception_ptr queue_error_;
};

/// Tasks run one at a time in the order they were submitted, on a thread of their own or on a
/// pool's first worker, while the submitter goes on: each task sees what the ones before it
/// wrote, so what they compute does not depend on the threads' timing as long as the submitter
/// touches none of it before `wait()`.
class SerialWorker {
 public:
  /// On a thread of its own.
  SerialWorker();
  /// On `host`'s first worker (host.threads() >= 2), between the host's loops; `host` must
  /// outlive it, and the tasks must not call host.parallelFor.
  explicit SerialWorker(ThreadPool& host);
  /// Drops the tasks not yet started and waits for the one that runs.
  ~SerialWorker();
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;
  /// Queues `task` to run after every task submitted before it; returns its ticket, the number of
  /// tasks submitted so far with it (1, 2, ...).
  std::uint64_t submit(std::function<void()> task) { return pool_->submitInOrder(std::move(task)); }
  /// Returns once every submitted task has run. The first exception a task threw is rethrown here
  /// (once; the tasks queued after it are dropped).
  void wait() { pool_->waitInOrder(); }
  /// Returns once the task with `ticket` and those before it have run (the later ones may still
  /// run meanwhile); rethrows as wait() does.
  void waitFor(std::uint64_t ticket) { pool_->waitInOrderFor(ticket); }

 private:
  std::unique_ptr<ThreadPool> own_;  ///< one worker, when on a thread of its own
  ThreadPool* pool_ = nullptr;
};

/// The number of cores this process may run on (its affinity mask), at least 1.
int availableCores();

}  // namespace ugvmav::world
