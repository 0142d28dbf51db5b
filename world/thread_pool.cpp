#include "world/thread_pool.hpp"

#include <sched.h>

#include <algorithm>
#include <stdexcept>

namespace ugvmav::world {

ThreadPool::ThreadPool(int threads) {
  if (threads < 1) throw std::invalid_argument("ThreadPool: threads must be at least 1");
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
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

void ThreadPool::work() {
  std::size_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
    }
    drain();
  }
}

SerialWorker::SerialWorker() {
  thread_ = std::thread([this] { work(); });
}

SerialWorker::~SerialWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  work_.notify_all();
  thread_.join();
}

std::uint64_t SerialWorker::submit(std::function<void()> task) {
  std::uint64_t ticket = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(std::move(task));
    ticket = ++submitted_;
  }
  work_.notify_one();
  return ticket;
}

void SerialWorker::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t ticket = submitted_;
  lock.unlock();
  waitFor(ticket);
}

void SerialWorker::waitFor(std::uint64_t ticket) {
  std::unique_lock<std::mutex> lock(mutex_);
  while (ended_ < ticket && !error_) {
    wake_at_ = std::min(wake_at_, ticket);
    done_.wait(lock);
  }
  if (error_) {
    std::exception_ptr error = error_;
    error_ = nullptr;
    std::rethrow_exception(error);
  }
}

void SerialWorker::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    work_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    std::function<void()> task = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    std::exception_ptr error;
    try {
      task();
    } catch (...) {
      error = std::current_exception();
    }
    task = nullptr;  // what it holds goes before the task counts as run
    lock.lock();
    ++ended_;
    if (error) {
      if (!error_) error_ = error;
      ended_ += queue_.size();
      queue_.clear();
    }
    if (ended_ >= wake_at_ || error_) {
      // Every waiter looks again; those whose ticket has not run yet set wake_at_ anew.
      wake_at_ = UINT64_MAX;
      done_.notify_all();
    }
  }
}

int availableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

}  // namespace ugvmav::world
