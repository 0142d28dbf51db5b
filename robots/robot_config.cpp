#include "robots/robot_config.hpp"

#include <stdexcept>

namespace ugvmav::robots {

const world::KeyTable<FleetParams>& fleetKeys() {
  using K = world::KeyMaker<FleetParams>;
  using world::Range;
  static const world::KeyTable<FleetParams> keys = [] {
    world::KeyTable<FleetParams> table;
    world::appendKeys(table, "ugv", ugvKeys(), [](auto& s) -> auto& { return s.ugv; });
    table.push_back(K::number(
        "ugv.yield_distance", Range::closed(0, 100), "m",
        "a UGV waits while a moving UGV of higher priority (earlier in the list) is closer and "
        "in front of it",
        [](auto& s) -> auto& { return s.yield_distance; }));
    world::appendKeys(table, "mav", mavKeys(), [](auto& s) -> auto& { return s.mav; });
    table.push_back(K::flag("mav.pose_drift",
                            "a MAV's pose estimate drifts between marker fixes; false: perfect "
                            "poses",
                            [](auto& s) -> auto& { return s.drift.enabled; }));
    world::appendKeys(table, "mav.drift", driftKeys(), [](auto& s) -> auto& { return s.drift; });
    table.push_back(K::number("mav.waypoint_radius", Range::open(0, 2), "m",
                              "a flying MAV turns to its next waypoint within this of the current",
                              [](auto& s) -> auto& { return s.waypoint_radius; }));
    table.push_back(K::number("mav.trail_distance", Range::open(0, 10), "m",
                              "a passive MAV stays this far behind its UGV, along the UGV's path",
                              [](auto& s) -> auto& { return s.trail_distance; }));
    table.push_back(K::number(
        "mav.separation", Range::closed(0, 100), "m",
        "an active MAV holds its position while a MAV of higher priority is closer",
        [](auto& s) -> auto& { return s.mav_separation; }));
    world::appendKeys(table, "follower", followerKeys(),
                      [](auto& s) -> auto& { return s.follower; });
    world::appendKeys(table, "safety", safetyKeys(),
                      [](auto& s) -> auto& { return s.safety; });
    table.push_back(K::number("wait_limit", Range::openClosed(0, 3600), "s",
                              "a robot that has yielded this long gives up and reports stuck",
                              [](auto& s) -> auto& { return s.wait_limit; }));
    return table;
  }();
  return keys;
}

FleetParams readFleetParams(const world::Scene& scene, const FleetParams& defaults) {
  FleetParams params = defaults;
  world::SettingsDiagnostics diagnostics(scene);
  const world::Settings& root = scene.robot_settings;
  world::readKeyTable(root, "robots", fleetKeys(), params, diagnostics, {world::kRobotListKey});
  if (diagnostics.empty()) {
    // Each key was checked against its range; the structs' own checks catch the rest.
    try {
      params.ugv.validate();
      params.mav.validate();
      params.drift.validate();
      params.follower.validate();
      params.safety.validate();
      world::checkKeyRanges(fleetKeys(), params, "robots");
    } catch (const std::invalid_argument& invalid) {
      diagnostics.error(root.line, invalid.what());
    }
  }
  diagnostics.throwIfAny();
  return params;
}

}  // namespace ugvmav::robots
