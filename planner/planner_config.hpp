// The scene file's `planner:` section: mapping, frontier, allocation and IP settings, read and
// validated with FILE:LINE messages (docs/scenes.md lists the keys).
#pragma once

#include "planner/allocation.hpp"
#include "planner/exploration_params.hpp"
#include "planner/mapping.hpp"
#include "planner/planning.hpp"
#include "planner/teams.hpp"
#include "sensors/sensor_config.hpp"
#include "world/scene.hpp"

namespace ugvmav::planner {

/// Every planner setting a scene can make.
struct PlannerConfig {
  MappingParams mapping;
  PlanningParams planning;
  IpParams ip;
  RoutesParams routes;
  ExplorationParams exploration;
  TeamParams teams;
};

/// Clearance the planner keeps beyond a UGV's and a MAV's body radius, m.
inline constexpr double kUgvClearance = 0.05;
inline constexpr double kMavClearance = 0.12;

/// The mapping settings that follow the sensors and robots: frontier gains over the LRF's range
/// and field of view, the flight altitude, the UGV and MAV footprint radii plus clearances.
MappingParams mappingForSensors(MappingParams params, const sensors::SensorConfig& sensors);

/// The keys of the `planner:` section: mapping, planning, IP (`ip.`), routes (`routes.`),
/// exploration and teams.
const world::KeyTable<PlannerConfig>& plannerKeys();

/// `defaults` with the scene's `planner:` section applied. Throws world::SceneError with one
/// FILE:LINE diagnostic per problem (unknown keys first).
PlannerConfig readPlannerConfig(const world::Scene& scene, const PlannerConfig& defaults = {});

}  // namespace ugvmav::planner
