#include "world/thread_pool.hpp"

#include <atomic>
#include <catch2/catch.hpp>
#include <future>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace world = ugvmav::world;

TEST_CASE("a pool runs every iteration once, on one thread or several, loop after loop") {
  for (const int threads : {1, 2, 4}) {
    world::ThreadPool pool(threads);
    CHECK(pool.threads() == threads);
    for (int loop = 0; loop < 200; ++loop) {
      const std::size_t count = static_cast<std::size_t>(loop % 7);
      std::vector<int> runs(count, 0);
      pool.parallelFor(count, [&](std::size_t i) { runs[i] += static_cast<int>(i) + 1; });
      for (std::size_t i = 0; i < count; ++i) REQUIRE(runs[i] == static_cast<int>(i) + 1);
    }
  }
}

TEST_CASE("a pool rethrows the lowest iteration's exception after every iteration has ended") {
  world::ThreadPool pool(3);
  std::vector<int> ran(8, 0);
  try {
    pool.parallelFor(8, [&](std::size_t i) {
      ran[i] = 1;
      if (i == 5 || i == 2) throw std::runtime_error("iteration " + std::to_string(i));
    });
    FAIL("no exception");
  } catch (const std::runtime_error& error) {
    CHECK(std::string(error.what()) == "iteration 2");
  }
  for (const int r : ran) CHECK(r == 1);
  // The pool still works afterwards.
  std::vector<int> again(4, 0);
  pool.parallelFor(4, [&](std::size_t i) { again[i] = 1; });
  for (const int r : again) CHECK(r == 1);
}

TEST_CASE("a pool needs at least one thread, and this process has at least one core") {
  CHECK_THROWS_AS(world::ThreadPool(0), std::invalid_argument);
  CHECK(world::availableCores() >= 1);
}

TEST_CASE("a serial worker runs its tasks in the order they were submitted, each once") {
  world::SerialWorker worker;
  std::vector<int> order;
  for (int round = 0; round < 50; ++round) {
    for (int k = 0; k < round % 5; ++k) {
      const int value = round * 10 + k;
      worker.submit([&order, value] { order.push_back(value); });
    }
    worker.wait();
    std::vector<int> expected;
    for (int r = 0; r <= round; ++r)
      for (int k = 0; k < r % 5; ++k) expected.push_back(r * 10 + k);
    REQUIRE(order == expected);
  }
  worker.wait();  // nothing queued: returns at once
}

TEST_CASE("a serial worker rethrows a task's exception once and drops the tasks after it") {
  world::SerialWorker worker;
  std::vector<int> ran;
  // The first task holds the worker until all three are queued (else the worker may have run
  // the second before the third was submitted, and the third, not queued then, would run).
  std::promise<void> all_queued;
  std::shared_future<void> queued = all_queued.get_future().share();
  worker.submit([&ran, queued] {
    queued.wait();
    ran.push_back(1);
  });
  worker.submit([] { throw std::runtime_error("task 2"); });
  worker.submit([&] { ran.push_back(3); });
  all_queued.set_value();
  try {
    worker.wait();
    FAIL("no exception");
  } catch (const std::runtime_error& error) {
    CHECK(std::string(error.what()) == "task 2");
  }
  CHECK(ran == std::vector<int>{1});
  worker.submit([&] { ran.push_back(4); });
  worker.wait();
  CHECK(ran == std::vector<int>{1, 4});
}

TEST_CASE("a serial worker destroyed with tasks queued ends without running all of them") {
  std::vector<int> ran;
  {
    world::SerialWorker worker;
    worker.submit([&] { ran.push_back(1); });
    worker.wait();
    for (int k = 0; k < 100; ++k) worker.submit([&ran, k] { ran.push_back(k); });
  }
  // The ones that ran before it ended are the first ones, in order.
  REQUIRE(!ran.empty());
  CHECK(ran.front() == 1);
  for (std::size_t i = 1; i < ran.size(); ++i) CHECK(ran[i] == static_cast<int>(i) - 1);
}

TEST_CASE(
    "a serial worker's waitFor returns once a ticket's task has run, the later ones running") {
  world::SerialWorker worker;
  std::atomic<bool> release{false}, second_started{false};
  int first = 0;
  const std::uint64_t one = worker.submit([&] { first = 1; });
  const std::uint64_t two = worker.submit([&] {
    second_started = true;
    while (!release) std::this_thread::yield();
  });
  CHECK(one == 1);
  CHECK(two == 2);
  worker.waitFor(one);
  CHECK(first == 1);
  while (!second_started) std::this_thread::yield();  // task 2 runs, and holds the worker
  release = true;
  worker.wait();
  CHECK(worker.submit([] {}) == 3);
  worker.wait();
}
