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
  int node_limit = 20000;        ///< IP branch-and-bound nodes
};

/// Prints {"objective", "assignment", "solve_ms", "status", "nodes"}; returns the exit code.
int runAllocate(const AllocateOptions& options);

/// Adds `ugvmav allocate` with its options to `app` and to `commands`.
void registerAllocate(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
