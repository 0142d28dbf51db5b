// `ugvmav allocate`: solves one allocation instance file and prints the allocation as JSON.
#pragma once

#include <string>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav allocate`.
struct AllocateOptions {
  std::string instance_file;
  std::string allocator = "ip";  ///< ip, greedy or brute
  std::string lp_file;           ///< write the IP model here (CPLEX LP format)
  /// Branch-and-bound nodes of the IP or the routes' program; 0: each one's default (20000 for
  /// ip, planner.routes.node_limit's 50 for routes).
  int node_limit = 0;
};

/// Prints {"objective", "assignment", "solve_ms", "status", "nodes"}; returns the exit code.
int runAllocate(const AllocateOptions& options);

/// Adds `ugvmav allocate` with its options to `app` and to `commands`.
void registerAllocate(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
