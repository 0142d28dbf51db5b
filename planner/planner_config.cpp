#include "planner/planner_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>

namespace ugvmav::planner {
namespace {

// One key of the section: its type, allowed range, and where it goes.
struct Key {
  const char* name;
  enum class Type { Number, Count, Flag, Angle, Choice } type;
  double low, high;                                 // for numbers, counts and angles (deg)
  std::vector<std::string> choices;                 // for Choice
  std::function<void(PlannerConfig&, double)> set;  // numbers (angles already in rad)
  std::function<void(PlannerConfig&, const std::string&)> choose;  // Choice
};

std::vector<Key> topKeys() {
  using T = Key::Type;
  return {
      {"passive_depth_detection",
       T::Flag,
       0,
       1,
       {},
       [](PlannerConfig& c, double v) { c.mapping.passive_depth_detection = v != 0.0; },
       {}},
      {"replan",
       T::Choice,
       0,
       0,
       {"all_arrived", "on_arrival"},
       {},
       [](PlannerConfig& c, const std::string& v) {
         c.exploration.replan =
             v == "on_arrival" ? ReplanPolicy::OnArrival : ReplanPolicy::AllArrived;
       }},
      {"iteration_timeout",
       T::Number,
       1.0,
       3600.0,
       {},
       [](PlannerConfig& c, double v) { c.exploration.iteration_timeout = v; },
       {}},
      {"stuck_cooldown",
       T::Number,
       0.0,
       3600.0,
       {},
       [](PlannerConfig& c, double v) { c.exploration.stuck_cooldown = v; },
       {}},
      {"idle_wait",
       T::Number,
       0.1,
       600.0,
       {},
       [](PlannerConfig& c, double v) { c.exploration.idle_wait = v; },
       {}},
      {"check_allocations",
       T::Flag,
       0,
       1,
       {},
       [](PlannerConfig& c, double v) { c.exploration.check_allocations = v != 0.0; },
       {}},
      {"fresh_fix_distance",
       T::Number,
       0.0,
       1e6,
       {},
       [](PlannerConfig& c, double v) { c.exploration.fresh_fix_distance = v; },
       {}},
      {"distributed",
       T::Flag,
       0,
       1,
       {},
       [](PlannerConfig& c, double v) { c.teams.distributed = v != 0.0; },
       {}},
      {"comm_range",
       T::Number,
       0.1,
       1e4,
       {},
       [](PlannerConfig& c, double v) { c.teams.comm_range = v; },
       {}},
      {"partition_threshold",
       T::Number,
       0.0,
       1e6,
       {},
       [](PlannerConfig& c, double v) { c.teams.partition_threshold = v; },
       {}},
      {"max_ugv_distance",
       T::Number,
       0.1,
       1e6,
       {},
       [](PlannerConfig& c, double v) { c.teams.max_ugv_distance = v; },
       {}},
      {"merge_on_meet",
       T::Flag,
       0,
       1,
       {},
       [](PlannerConfig& c, double v) { c.teams.merge_on_meet = v != 0.0; },
       {}},
      {"constraints",
       T::Choice,
       0,
       0,
       {"full", "relaxed"},
       {},
       [](PlannerConfig& c, const std::string& v) { c.planning.relaxed = v == "relaxed"; }},
      {"min_gain",
       T::Number,
       0.0,
       1000.0,
       {},
       [](PlannerConfig& c, double v) { c.mapping.min_gain = v; },
       {}},
      {"cluster_length",
       T::Number,
       0.05,
       100.0,
       {},
       [](PlannerConfig& c, double v) { c.mapping.frontiers.cluster_length = v; },
       {}},
      {"min_frontier_cells",
       T::Count,
       1,
       100000,
       {},
       [](PlannerConfig& c, double v) { c.mapping.frontiers.min_size = static_cast<int>(v); },
       {}},
      {"max_failures",
       T::Count,
       1,
       1000,
       {},
       [](PlannerConfig& c, double v) { c.mapping.max_failures = static_cast<int>(v); },
       {}},
      {"failure_radius",
       T::Number,
       0.0,
       100.0,
       {},
       [](PlannerConfig& c, double v) { c.mapping.failure_radius = v; },
       {}},
      {"resolution",
       T::Number,
       0.05,
       2.0,
       {},
       [](PlannerConfig& c, double v) { c.planning.resolution = v; },
       {}},
      {"min_distance_ugv",
       T::Number,
       0.0,
       100.0,
       {},
       [](PlannerConfig& c, double v) { c.planning.min_distance_ugv = v; },
       {}},
      {"min_distance_mav",
       T::Number,
       0.0,
       100.0,
       {},
       [](PlannerConfig& c, double v) { c.planning.min_distance_mav = v; },
       {}},
      {"distance_floor",
       T::Number,
       0.01,
       100.0,
       {},
       [](PlannerConfig& c, double v) { c.planning.distance_floor = v; },
       {}},
  };
}

std::vector<Key> poseNoiseKeys() {
  using T = Key::Type;
  return {
      {"enabled",
       T::Flag,
       0,
       1,
       {},
       [](PlannerConfig& c, double v) { c.mapping.pose_noise.enabled = v != 0.0; },
       {}},
      {"position_stddev",
       T::Number,
       0.0,
       1.0,
       {},
       [](PlannerConfig& c, double v) { c.mapping.pose_noise.position_stddev = v; },
       {}},
      {"yaw_stddev_deg",
       T::Angle,
       0.0,
       45.0,
       {},
       [](PlannerConfig& c, double v) { c.mapping.pose_noise.yaw_stddev = v; },
       {}},
  };
}

std::vector<Key> ipKeys() {
  using T = Key::Type;
  return {
      {"node_limit",
       T::Count,
       1,
       1e8,
       {},
       [](PlannerConfig& c, double v) { c.ip.node_limit = static_cast<int>(v); },
       {}},
      {"time_limit",
       T::Number,
       0.001,
       3600.0,
       {},
       [](PlannerConfig& c, double v) { c.ip.time_limit = v; },
       {}},
  };
}

class Reader {
 public:
  explicit Reader(const world::Scene& scene) : diagnostics_(scene) {}

  PlannerConfig read(const world::Settings& root, PlannerConfig config) {
    std::vector<std::string> known;
    for (const Key& key : topKeys()) known.push_back(key.name);
    known.push_back("pose_noise");
    known.push_back("ip");
    checkKeys(root, "planner", known);
    apply(root, "planner", topKeys(), config);
    for (const auto& [name, keys] :
         {std::pair<const char*, std::vector<Key>>{"pose_noise", poseNoiseKeys()},
          {"ip", ipKeys()}}) {
      const world::Settings* node = root.find(name);
      if (node == nullptr) continue;
      std::vector<std::string> names;
      for (const Key& key : keys) names.push_back(key.name);
      const std::string path = std::string("planner.") + name;
      checkKeys(*node, path, names);
      apply(*node, path, keys, config);
    }
    if (const world::Settings* resolution = root.find("resolution")) {
      const double cells = config.planning.resolution / config.mapping.occupancy.resolution;
      if (!diagnostics_.hasErrors() && std::abs(cells - std::round(cells)) > 1e-6)
        error(resolution->line,
              fmt::format("planner.resolution: must be a whole multiple of the {} m map cell ({})",
                          config.mapping.occupancy.resolution, resolution->value));
    }
    if (diagnostics_.empty()) {
      // Each key was checked against its range; the structs' own checks catch combinations.
      try {
        config.mapping.validate();
        config.planning.validate();
        config.ip.validate();
        config.exploration.validate();
        config.teams.validate();
      } catch (const std::invalid_argument& invalid) {
        error(root.line, invalid.what());
      }
    }
    diagnostics_.throwIfAny();
    return config;
  }

 private:
  void error(int line, const std::string& message) { diagnostics_.error(line, message); }

  void checkKeys(const world::Settings& node, const std::string& path,
                 const std::vector<std::string>& known) {
    diagnostics_.checkKeys(node, path, known);
  }

  void apply(const world::Settings& node, const std::string& path, const std::vector<Key>& keys,
             PlannerConfig& config) {
    if (node.kind != world::Settings::Kind::Map) return;
    for (const Key& key : keys) {
      const world::Settings* child = node.find(key.name);
      if (child == nullptr) continue;
      const std::string where = path + "." + key.name;
      if (child->kind != world::Settings::Kind::Scalar) {
        error(child->line, where + ": must be a single value (" + child->value + ")");
        continue;
      }
      if (key.type == Key::Type::Choice) {
        if (std::find(key.choices.begin(), key.choices.end(), child->value) == key.choices.end()) {
          std::string list;
          for (const auto& choice : key.choices) list += (list.empty() ? "" : " or ") + choice;
          error(child->line, fmt::format("{}: must be {} ({})", where, list, child->value));
          continue;
        }
        key.choose(config, child->value);
        continue;
      }
      if (key.type == Key::Type::Flag) {
        try {
          key.set(config, YAML::Node(child->value).as<bool>() ? 1.0 : 0.0);
        } catch (const YAML::Exception&) {
          error(child->line, where + ": must be true or false (" + child->value + ")");
        }
        continue;
      }
      double value = 0.0;
      try {
        value = YAML::Node(child->value).as<double>();
      } catch (const YAML::Exception&) {
        error(child->line, where + ": must be a number (" + child->value + ")");
        continue;
      }
      if (!std::isfinite(value) || value < key.low || value > key.high) {
        error(child->line,
              fmt::format("{}: must lie in [{}, {}] ({})", where, key.low, key.high, child->value));
        continue;
      }
      if (key.type == Key::Type::Count && value != std::floor(value)) {
        error(child->line, where + ": must be a whole number (" + child->value + ")");
        continue;
      }
      key.set(config, key.type == Key::Type::Angle ? value * M_PI / 180.0 : value);
    }
  }

  world::SettingsDiagnostics diagnostics_;
};

}  // namespace

MappingParams mappingForSensors(MappingParams params, const sensors::SensorConfig& sensors) {
  const sensors::SensorSet& set = sensors.defaults;
  params.frontiers.sensor_range = set.lrf.range_max;
  params.frontiers.sensor_fov = set.lrf.fov;
  params.flight_altitude = world::kDefaultFlightAltitude;
  // Planning keeps a clearance beyond the bodies: map cells are 5 cm, walls lie up to half a
  // cell nearer than their cells' centres, and a flying MAV overshoots its waypoints a little.
  params.mav_radius = world::defaultFootprintRadius(world::RobotType::Mav) + kMavClearance;
  params.frontiers.robot_radius =
      world::defaultFootprintRadius(world::RobotType::Ugv) + kUgvClearance;
  return params;
}

PlannerConfig readPlannerConfig(const world::Scene& scene, const PlannerConfig& defaults) {
  return Reader(scene).read(scene.planner, defaults);
}

}  // namespace ugvmav::planner
