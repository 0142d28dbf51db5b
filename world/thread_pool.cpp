#include "world/thread_pool.hpp"

#include <sched.h>

#include <algorithm>
#include <stdexcept>

namespace ugvmav::world {

ThreadPool::ThreadPool(int threads) {
  if (threads < 1) throw std::invalid_argument("ThreadPool: threads must be at least 1");
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { work(k == 1); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    ended_ += queue_.size();
    queue_.clear();
  }
  start_.notify_all();
  queue_work_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

void ThreadPool::parallelFor(std::size_t count, const std::function<void(std::size_t)>& body) {
  if (count == 0) return;
  if (workers_.empty() || count == 1) {
    for (std::size_t i = 0; i < count; ++i) body(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    count_ = count;
    next_ = 0;
    finished_ = 0;
    errors_.assign(count, nullptr);
    ++generation_;
  }
  start_.notify_all();
  queue_work_.notify_one();
  drain();
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return finished_ == count_; });
  body_ = nullptr;
  for (const std::exception_ptr& error : errors_) {
    if (error) std::rethrow_exception(error);
  }
}

void ThreadPool::drain() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (body_ != nullptr && next_ < count_) {
    const std::size_t i = next_++;
    const std::function<void(std::size_t)>& body = *body_;
    lock.unlock();
    std::exception_ptr error;
    try {
      body(i);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    errors_[i] = error;
    if (++finished_ == count_) done_.notify_all();
  }
}

void ThreadPool::work(bool in_order) {
  std::size_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  std::condition_variable& wake = in_order ? queue_work_ : start_;
  for (;;) {
    wake.wait(lock,
              [&] { return stopping_ || generation_ != seen || (in_order && !queue_.empty()); });
    if (stopping_) return;
    if (generation_ != seen) {  // a loop's iterations first
      seen = generation_;
      lock.unlock();
      drain();
      lock.lock();
      continue;
    }
    runInOrder(lock);
  }
}

void ThreadPool::runInOrder(std::unique_lock<std::mutex>& lock) {
  std::function<void()> task = std::move(queue_.front());
  queue_.pop_front();
  running_in_order_ = true;
  lock.unlock();
  std::exception_ptr error;
  try {
    task();
  } catch (...) {
    error = std::current_exception();
  }
  task = nullptr;  // what it holds goes before the task counts as run
  lock.lock();
  running_in_order_ = false;
  ++ended_;
  if (error) {
    if (!queue_error_) queue_error_ = error;
    ended_ += queue_.size();
    queue_.clear();
  }
  if (ended_ >= wake_at_ || queue_error_) {
    // Every waiter looks again; those whose ticket has not run yet set wake_at_ anew.
    wake_at_ = UINT64_MAX;
    queue_done_.notify_all();
  }
}

std::uint64_t ThreadPool::submitInOrder(std::function<void()> task) {
  if (workers_.empty())
    throw std::logic_error("ThreadPool::submitInOrder: a pool of one thread has no worker");
  std::uint64_t ticket = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(std::move(task));
    ticket = ++submitted_;
  }
  queue_work_.notify_one();
  return ticket;
}

void ThreadPool::waitInOrder() {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t ticket = submitted_;
  lock.unlock();
  waitInOrderFor(ticket);
}

void ThreadPool::waitInOrderFor(std::uint64_t ticket) {
  std::unique_lock<std::mutex> lock(mutex_);
  while (ended_ < ticket && !queue_error_) {
    wake_at_ = std::min(wake_at_, ticket);
    queue_done_.wait(lock);
  }
  if (queue_error_) {
    std::exception_ptr error = queue_error_;
    queue_error_ = nullptr;
    std::rethrow_exception(error);
  }
}

void ThreadPool::dropInOrder() {
  std::unique_lock<std::mutex> lock(mutex_);
  ended_ += queue_.size();
  queue_.clear();
  while (running_in_order_) {
    wake_at_ = std::min(wake_at_, ended_ + 1);
    queue_done_.wait(lock);
  }
  queue_error_ = nullptr;
}

SerialWorker::SerialWorker() : own_(std::make_unique<ThreadPool>(2)), pool_(own_.get()) {}

SerialWorker::SerialWorker(ThreadPool& host) : pool_(&host) {
  if (host.threads() < 2)
    throw std::invalid_argument("SerialWorker: its host pool needs a worker (2 threads or more)");
}

SerialWorker::~SerialWorker() {
  if (!own_) pool_->dropInOrder();  // its own pool drops them as it ends
}

int availableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

}  // namespace ugvmav::world
