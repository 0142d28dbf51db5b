// The stop request of the long commands (`ugvmav run`, `ugvmav study`): while a StopSignal
// lives, SIGINT and SIGTERM set a flag instead of ending the process, so the command can stop at
// a point of its choosing and write what it has.
#pragma once

#include <memory>

namespace ugvmav::tools {

/// Scoped SIGINT / SIGTERM handlers that set the stop flag (SA_RESTART: interrupted system calls
/// resume). Construction clears the flag; destruction puts the previous handlers back.
class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  /// True once SIGINT or SIGTERM arrived since the last StopSignal was made.
  static bool requested();
  /// Asks the run to stop as SIGINT would (e.g. its ROS node was shut down).
  static void request();

 private:
  struct Previous;
  std::unique_ptr<Previous> previous_;  ///< the handlers in place before this one
};

}  // namespace ugvmav::tools
