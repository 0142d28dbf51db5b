// Study plans: a YAML file naming scenes, a grid of `--set` overrides, fleet sizes, start
// configurations and seeds; parsed, checked and expanded into independent runs with stable ids.
// Bad plans throw world::SceneError naming PLAN:LINE (exit code 2 in the command line).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace ugvmav::tools::study {

/// One swept key of the grid: a scene key (or planner.allocator) and its values as YAML text.
struct GridAxis {
  std::string key;
  std::vector<std::string> values;  ///< each value as YAML text, in plan order
  int line = 0;                     ///< plan line of the key
};

/// One named arm of a comparison: the overrides that make it (empty: the scene as it is).
struct Arm {
  std::string name;
  std::vector<std::pair<std::string, std::string>> values;  ///< key -> value as YAML text
  int line = 0;                                             ///< plan line of the arm
};

/// A parsed study plan. Paths are absolute (relative ones resolve against the plan's folder).
struct Plan {
  std::string name;
  std::filesystem::path file;                 ///< the plan file, absolute
  std::vector<std::filesystem::path> scenes;  ///< scene files, absolute
  std::vector<int> scene_lines;               ///< plan line of each scene
  double max_sim_time = 1800.0;               ///< simulated seconds per run at most
  std::vector<GridAxis> grid;                 ///< swept keys, in plan order
  /// One-at-a-time sweeps: each is a grid of its own; the runs are the grid crossed with the
  /// union of the sweeps' cells (a cell two sweeps share is run once).
  std::vector<std::vector<GridAxis>> sweeps;
  std::vector<Arm> arms;         ///< named arms (the first is the reference A); excludes `compare`
  std::vector<int> fleet_sizes;  ///< UGV+MAV pairs (empty: the scene's robots)
  std::string starts = "scene";  ///< scene, close or far
  int start_configurations = 1;  ///< start configurations per cell
  std::vector<std::uint64_t> seeds = {1};  ///< master seeds
  std::string compare;                     ///< grid key whose values are the arms ("" none)
  int line_of_fleet_sizes = 0, line_of_starts = 0;
  /// Throws world::SceneError (PLAN:LINE) for a plan that cannot be run.
  void validate() const;
};

/// One run of a study: everything that tells it apart from the others.
struct RunSpec {
  std::string id;               ///< 16 hex digits (runId)
  std::size_t scene_index = 0;  ///< into Plan::scenes
  /// The cell's grid and sweep values (key -> value), plan order.
  std::vector<std::pair<std::string, std::string>> values;
  std::string arm;  ///< the run's arm of Plan::arms ("" without arms)
  std::vector<std::pair<std::string, std::string>> arm_values;  ///< that arm's overrides
  int fleet_size = 0;                                           ///< 0: the scene's own robots
  int start = 0;                                                ///< start configuration index
  std::uint64_t seed = 1;
};

/// The key the grid uses for the allocator (passed as `--allocator`, not `--set`).
inline constexpr const char* kAllocatorKey = "planner.allocator";

/// Reads a plan file; throws world::SceneError with PLAN:LINE messages.
Plan loadPlan(const std::filesystem::path& file);

/// Parses plan text; `display_name` names it in errors, relative paths resolve against
/// `base_directory`.
Plan parsePlan(const std::string& text, const std::string& display_name,
               const std::filesystem::path& base_directory);

/// Every run of the plan, in plan order: scenes, then the cells (the grid, first key slowest,
/// crossed with the sweeps in order), arms, fleet sizes, start configurations, seeds.
std::vector<RunSpec> expandPlan(const Plan& plan);

/// FNV-1a 64 of the text, as 16 lowercase hex digits.
std::string fnv1aHex(const std::string& text);

/// The stable id of a run: a hash of the scene file name, the sorted overrides, fleet size,
/// start configuration index and seed (the same run always gets the same id).
std::string runId(const std::string& scene_file_name,
                  std::vector<std::pair<std::string, std::string>> values, int fleet_size,
                  int start, std::uint64_t seed);

/// Every override of a run: its cell's values, then its arm's.
std::vector<std::pair<std::string, std::string>> overridesOf(const RunSpec& run);

/// The run's value of an override key ("" when the run leaves it at the scene's value).
std::string valueOf(const RunSpec& run, const std::string& key);

/// Every override key the plan uses (grid, sweeps, arms), in order of first appearance.
std::vector<std::string> overrideKeys(const Plan& plan);

/// The names of the compared arms: Plan::arms' names, the `compare` key's values, or {""}.
std::vector<std::string> armNames(const Plan& plan);

/// The arm a run belongs to: its Plan::arms name or its `compare` value ("" none).
std::string armOf(const Plan& plan, const RunSpec& run);

/// The `--set KEY=VALUE` texts of a run's overrides (the allocator key left out).
std::vector<std::string> setOptions(const RunSpec& run);

/// The run's allocator: its planner.allocator grid value, else "ip".
std::string allocatorOf(const RunSpec& run);

/// The plan line of an override key in the grid, a sweep or an arm (0 when absent).
int lineOfKey(const Plan& plan, const std::string& key);

}  // namespace ugvmav::tools::study
