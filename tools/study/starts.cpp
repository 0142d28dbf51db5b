#include "tools/study/starts.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "tools/study/plan.hpp"
#include "world/geometry.hpp"
#include "world/robot_dimensions.hpp"

namespace ugvmav::tools::study {

Eigen::Vector2d startCentre(const world::Scene& scene) {
  for (const world::RobotSpec& robot : scene.robots)
    if (robot.type == world::RobotType::Ugv) return robot.position;
  return 0.5 * (scene.bounds_min + scene.bounds_max);
}

std::string drawPair(const world::Scene& scene, const std::string& starts,
                     const Eigen::Vector2d& centre, int pair, world::Rng& rng,
                     Eigen::Vector2d* ugv_position, Eigen::Vector2d* mav_position) {
  Eigen::Vector2d position;
  if (starts == "close") {
    const double radius = 3.0 * std::sqrt(rng.uniform()), angle = 2.0 * M_PI * rng.uniform();
    position = centre + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  } else {
    position = scene.bounds_min + Eigen::Vector2d(rng.uniform(), rng.uniform())
                                      .cwiseProduct(scene.bounds_max - scene.bounds_min);
  }
  const double yaw = 2.0 * M_PI * rng.uniform() - M_PI;
  const Eigen::Vector2d mav = position + 0.6 * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  const double yaw_deg = std::round(yaw * 180.0 / M_PI);
  if (ugv_position) *ugv_position = position;
  if (mav_position) *mav_position = mav;
  return fmt::format(
      "{{name: ugv{}, type: ugv, pose: [{:.2f}, {:.2f}, {}]}}, "
      "{{name: mav{}, type: mav, pose: [{:.2f}, {:.2f}, {}], partner: ugv{}}}",
      pair, position.x(), position.y(), yaw_deg, pair, mav.x(), mav.y(), yaw_deg, pair);
}

world::Rng startsStream(const std::string& scene_file_name, const std::string& starts,
                        int fleet_size, int start) {
  return world::Rng::stream(std::stoull(fnv1aHex(scene_file_name), nullptr, 16),
                            "study_starts_" + starts, fmt::format("{}_{}", fleet_size, start));
}

std::optional<std::string> drawStartConfiguration(
    const world::Scene& scene, const std::string& starts, int fleet_size, world::Rng& rng,
    const std::function<bool(const std::string& robots)>& accepts) {
  const Eigen::Vector2d centre = startCentre(scene);
  // A robot starts clear of the geometry, not merely outside it (a body placed touching a wall
  // is a contact at once): kStartClearance beyond its footprint from every solid below its top.
  const std::vector<world::Solid> solids = world::sceneSolids(scene);
  auto clear = [&](const Eigen::Vector2d& position, world::RobotType type) {
    return world::solidAtStart(solids, position, type, kStartClearance) == nullptr;
  };
  for (int restart = 0; restart < 20; ++restart) {
    std::string placed;
    int pair = 1;
    for (; pair <= fleet_size; ++pair) {
      bool accepted = false;
      for (int attempt = 0; attempt < 500 && !accepted; ++attempt) {
        Eigen::Vector2d ugv_at, mav_at;
        const std::string candidate =
            (placed.empty() ? "" : placed + ", ") +
            drawPair(scene, starts, centre, pair, rng, &ugv_at, &mav_at);
        if (clear(ugv_at, world::RobotType::Ugv) && clear(mav_at, world::RobotType::Mav) &&
            accepts("[" + candidate + "]")) {
          placed = candidate;
          accepted = true;
        }
      }
      if (!accepted) break;
    }
    if (pair > fleet_size) return "[" + placed + "]";
  }
  return std::nullopt;
}

}  // namespace ugvmav::tools::study
