#include "planner/planner_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>

namespace ugvmav::planner {

const world::KeyTable<PlannerConfig>& plannerKeys() {
  static const world::KeyTable<PlannerConfig> keys = [] {
    world::KeyTable<PlannerConfig> table;
    world::appendKeys(table, "", mappingKeys(), [](auto& c) -> auto& { return c.mapping; });
    world::appendKeys(table, "", planningKeys(), [](auto& c) -> auto& { return c.planning; });
    world::appendKeys(table, "ip", ipKeys(), [](auto& c) -> auto& { return c.ip; });
    world::appendKeys(
        table, "routes", routesKeys(), [](auto& c) -> auto& { return c.routes; });
    world::appendKeys(table, "", explorationKeys(),
                      [](auto& c) -> auto& { return c.exploration; });
    world::appendKeys(table, "", teamKeys(), [](auto& c) -> auto& { return c.teams; });
    return table;
  }();
  return keys;
}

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
  PlannerConfig config = defaults;
  world::SettingsDiagnostics diagnostics(scene);
  const world::Settings& root = scene.planner;
  world::readKeyTable(root, "planner", plannerKeys(), config, diagnostics);
  if (const world::Settings* resolution = root.find("resolution")) {
    const double cells = config.planning.resolution / config.mapping.occupancy.resolution;
    if (!diagnostics.hasErrors() && std::abs(cells - std::round(cells)) > 1e-6)
      diagnostics.error(
          resolution->line,
          fmt::format("planner.resolution: must be a whole multiple of the {} m map cell ({})",
                      config.mapping.occupancy.resolution, resolution->value));
  }
  if (diagnostics.empty()) {
    // Each key was checked against its range; the structs' own checks catch combinations.
    try {
      config.mapping.validate();
      config.planning.validate();
      config.ip.validate();
      config.routes.validate();
      config.exploration.validate();
      config.teams.validate();
    } catch (const std::invalid_argument& invalid) {
      diagnostics.error(root.line, invalid.what());
    }
  }
  diagnostics.throwIfAny();
  return config;
}

}  // namespace ugvmav::planner
