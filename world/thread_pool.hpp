// A fixed set of worker threads for loops whose iterations are independent: each iteration
// writes only its own results, so what a loop computes does not depend on the threads' timing.
#pragma once

#include <condition_variable>
#include <cstddef>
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

/// The number of cores this process may run on (its affinity mask), at least 1.
int availableCores();

}  // namespace ugvmav::world
