// Unit test of the stop request: SIGINT / SIGTERM set the flag while a StopSignal lives, and
// the handlers before it come back when it goes.
#include "tools/cli/stop_signal.hpp"

#include <signal.h>

#include <catch2/catch.hpp>

namespace {

using ugvmav::tools::StopSignal;

volatile sig_atomic_t g_previous_calls = 0;

void previousHandler(int) { ++g_previous_calls; }

TEST_CASE("SIGINT and SIGTERM set the stop flag, then the previous handlers return") {
  struct sigaction previous {};
  previous.sa_handler = previousHandler;
  sigemptyset(&previous.sa_mask);
  struct sigaction saved_interrupt {
  }, saved_terminate{};
  sigaction(SIGINT, &previous, &saved_interrupt);
  sigaction(SIGTERM, &previous, &saved_terminate);
  g_previous_calls = 0;
  {
    const StopSignal stop;
    CHECK_FALSE(StopSignal::requested());
    raise(SIGINT);
    CHECK(StopSignal::requested());
    CHECK(g_previous_calls == 0);
  }
  {
    const StopSignal stop;  // a new one starts without a request
    CHECK_FALSE(StopSignal::requested());
    raise(SIGTERM);
    CHECK(StopSignal::requested());
  }
  CHECK(g_previous_calls == 0);
  raise(SIGINT);
  raise(SIGTERM);
  CHECK(g_previous_calls == 2);
  sigaction(SIGINT, &saved_interrupt, nullptr);
  sigaction(SIGTERM, &saved_terminate, nullptr);
}

}  // namespace
