#include "tools/cli/stop_signal.hpp"

#include <signal.h>

namespace ugvmav::tools {
namespace {

volatile sig_atomic_t g_stop_requested = 0;

void requestStop(int) { g_stop_requested = 1; }

}  // namespace

struct StopSignal::Previous {
  struct sigaction interrupt {};
  struct sigaction terminate {};
};

StopSignal::StopSignal() : previous_(std::make_unique<Previous>()) {
  g_stop_requested = 0;
  struct sigaction action {};
  action.sa_handler = requestStop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &previous_->interrupt);
  sigaction(SIGTERM, &action, &previous_->terminate);
}

StopSignal::~StopSignal() {
  sigaction(SIGINT, &previous_->interrupt, nullptr);
  sigaction(SIGTERM, &previous_->terminate, nullptr);
}

bool StopSignal::requested() { return g_stop_requested != 0; }

void StopSignal::request() { g_stop_requested = 1; }

}  // namespace ugvmav::tools
