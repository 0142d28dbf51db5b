#include "tools/cli/allocate_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>

#include "tools/cli/cli_common.hpp"
#include "tools/cli/instance_json.hpp"

namespace ugvmav::tools {

int runAllocate(const AllocateOptions& options) {
  if (options.allocator != "ip" && options.allocator != "greedy" && options.allocator != "routes" &&
      options.allocator != "brute")
    throw InputError("--allocator: must be ip, greedy, routes or brute (" + options.allocator +
                     ")");
  if (options.node_limit != 0 && (options.node_limit < 1 || options.node_limit > 100000000))
    throw InputError(fmt::format("--node-limit: must lie in [1, 1e8] (0: the default) ({})",
                                 options.node_limit));
  if (!options.lp_file.empty()) {
    const std::filesystem::path lp(options.lp_file);
    const std::filesystem::path directory = lp.has_parent_path() ? lp.parent_path() : ".";
    std::error_code error;
    if (!std::filesystem::is_directory(directory, error))
      throw InputError("--lp: directory " + directory.string() + " does not exist");
    if (::access(directory.c_str(), W_OK) != 0)
      throw InputError("--lp: directory " + directory.string() + " is not writable");
    if (std::filesystem::is_directory(lp, error))
      throw InputError("--lp: " + options.lp_file + " is a directory");
  }
  const planner::AllocationInstance instance = readInstance(options.instance_file);
  planner::IpParams params;
  if (options.node_limit != 0) params.node_limit = options.node_limit;
  planner::Allocation allocation;
  if (options.allocator == "ip") {
    allocation = planner::solveIp(instance, params, options.lp_file);
  } else if (options.allocator == "routes") {
    planner::RoutesParams routes;
    if (options.node_limit != 0) routes.node_limit = options.node_limit;
    allocation = planner::solveRoutes(instance, routes, params, options.lp_file);
  } else {
    if (!options.lp_file.empty()) planner::solveIp(instance, params, options.lp_file);
    if (options.allocator == "greedy") {
      allocation = planner::solveGreedy(instance);
    } else {
      try {
        allocation = planner::solveBrute(instance);
      } catch (const std::invalid_argument& too_big) {
        throw InputError(std::string("--allocator brute: ") + too_big.what());
      }
    }
  }
  const std::vector<std::string> problems = planner::violations(instance, allocation);
  if (!problems.empty()) throw std::runtime_error("the allocation violates " + problems.front());
  std::cout << allocationJson(instance, allocation).dump(2) << "\n";
  return kExitOk;
}

void registerAllocate(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<AllocateOptions>();
  CLI::App* allocate = app.add_subcommand(
      "allocate", "Solve one allocation instance file (JSON) and print the result");
  allocate->add_option("instance", options->instance_file, "Instance file (JSON)")->required();
  allocate->add_option("--allocator", options->allocator, "ip, greedy, routes or brute")
      ->capture_default_str();
  allocate->add_option("--lp", options->lp_file,
                       "Also write the integer program in CPLEX LP format");
  allocate->add_option("--node-limit", options->node_limit,
                       "Branch-and-bound nodes the program may use before falling back to its "
                       "heuristic (default: 20000 for ip, 50 for routes)");
  commands.push_back({allocate, [options] { return runAllocate(*options); }});
}

}  // namespace ugvmav::tools
