// Study plans: parsing, checks and expansion into runs (see plan.hpp).
#include "tools/study/plan.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "world/scene.hpp"

namespace ugvmav::tools::study {
namespace {

int lineOf(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 1; }

// Collects the problems of one plan, then throws them together.
class Problems {
 public:
  explicit Problems(std::string file) : file_(std::move(file)) {}
  void add(int line, const std::string& message) { found_.push_back({file_, line, message}); }
  void throwIfAny() const {
    if (!found_.empty()) throw world::SceneError(found_);
  }

 private:
  std::string file_;
  std::vector<world::SceneDiagnostic> found_;
};

// A node as YAML text: the scalar itself, or flow-style YAML for a list or mapping.
std::string yamlText(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsNull()) return "";
  YAML::Emitter emitter;
  emitter << YAML::Flow << node;
  return emitter.c_str();
}

const std::vector<std::string> kPlanKeys = {
    "name",        "scenes", "max_sim_time",         "grid",  "sweeps", "arms",
    "fleet_sizes", "starts", "start_configurations", "seeds", "compare"};

// Checks the values one override key takes (in `section`: grid, sweeps or arms); false when
// the key is refused altogether.
bool checkOverride(const std::string& section, const std::string& key,
                   const std::vector<std::string>& values, int line, Problems& problems) {
  // The robot list (robots, robots.fleet...) comes from the plan's fleets; the robot settings
  // (robots.ugv..., robots.mav...) are ordinary scene keys.
  const std::string list = std::string("robots.") + world::kRobotListKey;
  if (key == "robots" || key == list || key.rfind(list + ".", 0) == 0) {
    problems.add(line, section + ": " + key +
                           ": robots are set by fleet_sizes and starts, not the plan's overrides");
    return false;
  }
  if (key == kAllocatorKey)
    for (const std::string& allocator : values)
      if (allocator != "ip" && allocator != "greedy" && allocator != "routes")
        problems.add(
            line, section + ": planner.allocator must be ip, greedy or routes (" + allocator + ")");
  return true;
}

// A mapping of keys to non-empty lists of values (the grid, or one sweep).
std::vector<GridAxis> parseAxes(const YAML::Node& value, int line, const std::string& section,
                                Problems& problems) {
  std::vector<GridAxis> axes;
  if (!value.IsMap() || value.size() == 0) {
    problems.add(line, section + ": must map scene keys to lists of values");
    return axes;
  }
  for (const auto& axis_node : value) {
    GridAxis axis;
    axis.key = axis_node.first.Scalar();
    axis.line = lineOf(axis_node.first);
    if (!axis_node.second.IsSequence() || axis_node.second.size() == 0) {
      problems.add(axis.line, section + ": " + axis.key + " must be a non-empty list of values");
      continue;
    }
    for (const auto& item : axis_node.second) axis.values.push_back(yamlText(item));
    std::set<std::string> distinct(axis.values.begin(), axis.values.end());
    if (distinct.size() != axis.values.size())
      problems.add(axis.line, section + ": " + axis.key + " lists a value twice");
    for (const GridAxis& earlier : axes)
      if (earlier.key == axis.key)
        problems.add(axis.line, section + ": " + axis.key + " given twice");
    if (checkOverride(section, axis.key, axis.values, axis.line, problems))
      axes.push_back(std::move(axis));
  }
  return axes;
}

// The cells of a grid: every combination of its values, first key slowest.
std::vector<std::vector<std::pair<std::string, std::string>>> cellsOf(
    const std::vector<GridAxis>& axes) {
  std::vector<std::vector<std::pair<std::string, std::string>>> cells = {{}};
  for (const GridAxis& axis : axes) {
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& cell : cells)
      for (const std::string& value : axis.values) {
        auto extended = cell;
        extended.emplace_back(axis.key, value);
        next.push_back(std::move(extended));
      }
    cells = std::move(next);
  }
  return cells;
}

}  // namespace

void Plan::validate() const {
  Problems problems(file.string());
  if (scenes.empty()) problems.add(1, "scenes: at least one scene file is needed");
  if (!std::isfinite(max_sim_time) || max_sim_time <= 0.0 || max_sim_time > 1e6)
    problems.add(1, "max_sim_time: must lie in (0, 1e6] s");
  if (starts != "scene" && starts != "close" && starts != "far")
    problems.add(line_of_starts, "starts: must be scene, close or far (" + starts + ")");
  if (starts == "scene" && !fleet_sizes.empty())
    problems.add(
        line_of_fleet_sizes,
        "fleet_sizes: needs starts: close or far (starts: scene keeps the scene's robots)");
  if (starts != "scene" && fleet_sizes.empty())
    problems.add(line_of_starts, "starts: " + starts + " needs fleet_sizes");
  for (int size : fleet_sizes)
    if (size < 1 || size > 32)
      problems.add(line_of_fleet_sizes, "fleet_sizes: each must lie in [1, 32]");
  if (start_configurations < 1 || start_configurations > 100000)
    problems.add(1, "start_configurations: must lie in [1, 100000]");
  if (seeds.empty()) problems.add(1, "seeds: at least one seed is needed");
  if (!compare.empty() && !arms.empty()) problems.add(1, "compare: not with arms");
  if (!compare.empty() && std::none_of(grid.begin(), grid.end(),
                                       [&](const GridAxis& axis) { return axis.key == compare; }))
    problems.add(1, "compare: " + compare + " is not a grid key");
  if (arms.size() == 1) problems.add(1, "arms: at least two are needed");
  problems.throwIfAny();
}

Plan parsePlan(const std::string& text, const std::string& display_name,
               const std::filesystem::path& base_directory) {
  Problems problems(display_name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& error) {
    problems.add(error.mark.line >= 0 ? error.mark.line + 1 : 1, error.msg);
    problems.throwIfAny();
  }
  if (!root.IsMap()) {
    problems.add(1, "a plan is a mapping of keys (name, scenes, grid, ...)");
    problems.throwIfAny();
  }
  Plan plan;
  plan.file = display_name;
  std::set<std::string> seen;
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    const YAML::Node& value = entry.second;
    const int line = lineOf(entry.first);
    if (!seen.insert(key).second) {
      problems.add(line, key + ": given twice");
      continue;
    }
    try {
      if (key == "name") {
        plan.name = value.as<std::string>();
      } else if (key == "scenes") {
        if (!value.IsSequence() || value.size() == 0) {
          problems.add(line, "scenes: must be a list of scene files");
          continue;
        }
        for (const auto& scene : value) {
          std::filesystem::path path = scene.as<std::string>();
          if (path.is_relative()) path = base_directory / path;
          std::error_code error;
          if (!std::filesystem::is_regular_file(path, error))
            problems.add(lineOf(scene), "scenes: no such scene file " + path.string());
          for (const std::filesystem::path& earlier : plan.scenes)
            if (earlier.filename() == path.filename())
              problems.add(lineOf(scene), "scenes: two scene files named " +
                                              path.filename().string() +
                                              " (run ids hash the file name; rename one)");
          plan.scenes.push_back(std::filesystem::absolute(path).lexically_normal());
          plan.scene_lines.push_back(lineOf(scene));
        }
      } else if (key == "max_sim_time") {
        plan.max_sim_time = value.as<double>();
        if (!std::isfinite(plan.max_sim_time) || plan.max_sim_time <= 0.0 ||
            plan.max_sim_time > 1e6)
          problems.add(line, "max_sim_time: must lie in (0, 1e6] s");
      } else if (key == "grid") {
        plan.grid = parseAxes(value, line, "grid", problems);
      } else if (key == "sweeps") {
        if (!value.IsSequence() || value.size() == 0) {
          problems.add(line, "sweeps: must be a list of grids (each a mapping of keys to values)");
          continue;
        }
        for (const auto& sweep : value)
          plan.sweeps.push_back(parseAxes(sweep, lineOf(sweep), "sweeps", problems));
      } else if (key == "arms") {
        if (!value.IsMap() || value.size() < 2) {
          problems.add(line, "arms: must map at least two arm names to their overrides");
          continue;
        }
        for (const auto& arm_node : value) {
          Arm arm;
          arm.name = arm_node.first.Scalar();
          arm.line = lineOf(arm_node.first);
          const bool good_name = !arm.name.empty() &&
                                 std::all_of(arm.name.begin(), arm.name.end(), [](unsigned char c) {
                                   return std::isalnum(c) || c == '_' || c == '-';
                                 });
          if (!good_name)
            problems.add(arm.line,
                         "arms: arm names are letters, digits, _ and - (" + arm.name + ")");
          for (const Arm& earlier : plan.arms)
            if (earlier.name == arm.name)
              problems.add(arm.line, "arms: " + arm.name + " given twice");
          const YAML::Node& overrides = arm_node.second;
          if (!overrides.IsNull() && !overrides.IsMap()) {
            problems.add(arm.line, "arms: " + arm.name +
                                       " must map scene keys to single values ({} for the scene "
                                       "as it is)");
            continue;
          }
          if (overrides.IsMap())
            for (const auto& entry_node : overrides) {
              const std::string override_key = entry_node.first.Scalar();
              const std::string text = yamlText(entry_node.second);
              if (std::any_of(arm.values.begin(), arm.values.end(),
                              [&](const auto& entry) { return entry.first == override_key; }))
                problems.add(lineOf(entry_node.first),
                             "arms: " + arm.name + ": " + override_key + " given twice");
              else if (checkOverride("arms", override_key, {text}, lineOf(entry_node.first),
                                     problems))
                arm.values.emplace_back(override_key, text);
            }
          std::sort(arm.values.begin(), arm.values.end());
          for (const Arm& earlier : plan.arms)
            if (earlier.values == arm.values)
              problems.add(arm.line,
                           "arms: " + arm.name + " makes the same runs as " + earlier.name);
          plan.arms.push_back(std::move(arm));
        }
      } else if (key == "fleet_sizes") {
        plan.line_of_fleet_sizes = line;
        plan.fleet_sizes = value.as<std::vector<int>>();
        if (plan.fleet_sizes.empty()) problems.add(line, "fleet_sizes: must be a non-empty list");
        for (int size : plan.fleet_sizes)
          if (size < 1 || size > 32) problems.add(line, "fleet_sizes: each must lie in [1, 32]");
      } else if (key == "starts") {
        plan.line_of_starts = line;
        plan.starts = value.as<std::string>();
        if (plan.starts != "scene" && plan.starts != "close" && plan.starts != "far")
          problems.add(line, "starts: must be scene, close or far (" + plan.starts + ")");
      } else if (key == "start_configurations") {
        plan.start_configurations = value.as<int>();
        if (plan.start_configurations < 1 || plan.start_configurations > 100000)
          problems.add(line, "start_configurations: must lie in [1, 100000]");
      } else if (key == "seeds") {
        if (!value.IsSequence() || value.size() == 0) {
          problems.add(line, "seeds: must be a non-empty list of integers");
          continue;
        }
        plan.seeds = value.as<std::vector<std::uint64_t>>();
      } else if (key == "compare") {
        plan.compare = value.as<std::string>();
      } else {
        problems.add(line, world::unknownKeyMessage("", key, kPlanKeys));
      }
    } catch (const YAML::Exception& error) {
      problems.add(lineOf(value), key + ": " + error.msg);
    }
  }
  if (!seen.count("scenes")) problems.add(1, "scenes: missing (a list of scene files)");
  if (plan.name.empty()) plan.name = std::filesystem::path(display_name).stem().string();
  const auto in_grid = [&](const std::string& name) {
    return std::any_of(plan.grid.begin(), plan.grid.end(),
                       [&](const GridAxis& axis) { return axis.key == name; });
  };
  if (!plan.compare.empty() && !plan.arms.empty())
    problems.add(lineOf(root["compare"]), "compare: not with arms (the arms are what is compared)");
  else if (!plan.compare.empty() && !in_grid(plan.compare))
    problems.add(lineOf(root["compare"]),
                 "compare: " + plan.compare + " is not a grid key (the arms are its values)");
  if (!plan.compare.empty() && in_grid(plan.compare))
    for (const GridAxis& axis : plan.grid)
      if (axis.key == plan.compare && axis.values.size() < 2)
        problems.add(axis.line, "compare: " + plan.compare + " needs at least two values");
  // A key set in two places would make a run's value ambiguous.
  for (const auto& sweep : plan.sweeps)
    for (const GridAxis& axis : sweep)
      if (in_grid(axis.key)) problems.add(axis.line, "sweeps: " + axis.key + " is in the grid too");
  for (const Arm& arm : plan.arms)
    for (const auto& entry : arm.values) {
      bool swept = in_grid(entry.first);
      for (const auto& sweep : plan.sweeps)
        for (const GridAxis& axis : sweep) swept = swept || axis.key == entry.first;
      if (swept)
        problems.add(arm.line, "arms: " + arm.name + " sets " + entry.first +
                                   ", which the grid or a sweep varies");
    }
  if (plan.starts == "scene" && !plan.fleet_sizes.empty())
    problems.add(
        plan.line_of_fleet_sizes,
        "fleet_sizes: needs starts: close or far (starts: scene keeps the scene's robots)");
  if (plan.starts != "scene" && plan.fleet_sizes.empty())
    problems.add(plan.line_of_starts, "starts: " + plan.starts + " needs fleet_sizes");
  problems.throwIfAny();
  return plan;
}

Plan loadPlan(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw world::SceneError({{file.string(), 1, "cannot read the plan file"}});
  std::stringstream buffer;
  buffer << stream.rdbuf();
  Plan plan = parsePlan(buffer.str(), file.string(), std::filesystem::absolute(file).parent_path());
  plan.file = std::filesystem::absolute(file).lexically_normal();
  return plan;
}

std::string fnv1aHex(const std::string& text) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char digits[17];
  std::snprintf(digits, sizeof digits, "%016llx", static_cast<unsigned long long>(hash));
  return digits;
}

std::string runId(const std::string& scene_file_name,
                  std::vector<std::pair<std::string, std::string>> values, int fleet_size,
                  int start, std::uint64_t seed) {
  std::sort(values.begin(), values.end());
  std::string text = "scene=" + scene_file_name + "\n";
  for (const auto& [key, value] : values) text += key + "=" + value + "\n";
  text += "fleet_size=" + std::to_string(fleet_size) + "\nstart=" + std::to_string(start) +
          "\nseed=" + std::to_string(seed) + "\n";
  return fnv1aHex(text);
}

std::vector<RunSpec> expandPlan(const Plan& plan) {
  std::vector<std::vector<std::pair<std::string, std::string>>> cells;
  {
    const auto grid_cells = cellsOf(plan.grid);
    std::vector<std::vector<std::pair<std::string, std::string>>> sweep_cells;
    std::set<std::vector<std::pair<std::string, std::string>>> seen;
    for (const auto& sweep : plan.sweeps)
      for (auto& cell : cellsOf(sweep)) {
        auto sorted = cell;
        std::sort(sorted.begin(), sorted.end());
        if (seen.insert(sorted).second) sweep_cells.push_back(std::move(cell));
      }
    if (sweep_cells.empty()) sweep_cells.push_back({});
    for (const auto& grid_cell : grid_cells)
      for (const auto& sweep_cell : sweep_cells) {
        auto cell = grid_cell;
        cell.insert(cell.end(), sweep_cell.begin(), sweep_cell.end());
        cells.push_back(std::move(cell));
      }
  }
  std::vector<Arm> arms = plan.arms;
  if (arms.empty()) arms.push_back(Arm{});
  const std::vector<int> fleet_sizes =
      plan.fleet_sizes.empty() ? std::vector<int>{0} : plan.fleet_sizes;
  const int starts = plan.starts == "scene" ? 1 : plan.start_configurations;
  std::vector<RunSpec> runs;
  for (std::size_t scene = 0; scene < plan.scenes.size(); ++scene)
    for (const auto& cell : cells)
      for (const Arm& arm : arms)
        for (int fleet_size : fleet_sizes)
          for (int start = 0; start < starts; ++start)
            for (std::uint64_t seed : plan.seeds) {
              RunSpec run;
              run.scene_index = scene;
              run.values = cell;
              run.arm = arm.name;
              run.arm_values = arm.values;
              run.fleet_size = fleet_size;
              run.start = start;
              run.seed = seed;
              run.id = runId(plan.scenes[scene].filename().string(), overridesOf(run), fleet_size,
                             start, seed);
              runs.push_back(std::move(run));
            }
  return runs;
}

std::vector<std::pair<std::string, std::string>> overridesOf(const RunSpec& run) {
  auto overrides = run.values;
  overrides.insert(overrides.end(), run.arm_values.begin(), run.arm_values.end());
  return overrides;
}

std::string valueOf(const RunSpec& run, const std::string& key) {
  for (const auto& [name, value] : overridesOf(run))
    if (name == key) return value;
  return "";
}

std::vector<std::string> overrideKeys(const Plan& plan) {
  std::vector<std::string> keys;
  const auto add = [&](const std::string& key) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  };
  for (const GridAxis& axis : plan.grid) add(axis.key);
  for (const auto& sweep : plan.sweeps)
    for (const GridAxis& axis : sweep) add(axis.key);
  for (const Arm& arm : plan.arms)
    for (const auto& entry : arm.values) add(entry.first);
  return keys;
}

std::vector<std::string> armNames(const Plan& plan) {
  std::vector<std::string> names;
  for (const Arm& arm : plan.arms) names.push_back(arm.name);
  if (names.empty() && !plan.compare.empty())
    for (const GridAxis& axis : plan.grid)
      if (axis.key == plan.compare) names = axis.values;
  if (names.empty()) names.push_back("");
  return names;
}

std::string armOf(const Plan& plan, const RunSpec& run) {
  if (!plan.arms.empty()) return run.arm;
  if (plan.compare.empty()) return "";
  return valueOf(run, plan.compare);
}

std::vector<std::string> setOptions(const RunSpec& run) {
  std::vector<std::string> sets;
  for (const auto& [key, value] : overridesOf(run))
    if (key != kAllocatorKey) sets.push_back(key + "=" + value);
  return sets;
}

std::string allocatorOf(const RunSpec& run) {
  const std::string allocator = valueOf(run, kAllocatorKey);
  return allocator.empty() ? "ip" : allocator;
}

int lineOfKey(const Plan& plan, const std::string& key) {
  for (const GridAxis& axis : plan.grid)
    if (axis.key == key) return axis.line;
  for (const auto& sweep : plan.sweeps)
    for (const GridAxis& axis : sweep)
      if (axis.key == key) return axis.line;
  for (const Arm& arm : plan.arms)
    for (const auto& entry : arm.values)
      if (entry.first == key) return arm.line;
  return 0;
}

}  // namespace ugvmav::tools::study
