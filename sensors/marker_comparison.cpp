#include "sensors/marker_comparison.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "sensors/vision_marker_tracker.hpp"
#include "world/geometry.hpp"
#include "world/ray_caster.hpp"
#include "world/renderer.hpp"

namespace ugvmav::sensors {

void MarkerPlacementParams::validate() const {
  if (placements < 1 || placements > 1000000)
    throw std::invalid_argument(fmt::format("placements: 1 to 1000000 ({})", placements));
  if (!(distance_min >= 0.0 && distance_min < distance_max))
    throw std::invalid_argument(
        fmt::format("distance: need 0 <= min < max ({:g}, {:g})", distance_min, distance_max));
  if (!(height_min > 0.0 && height_min <= height_max))
    throw std::invalid_argument(
        fmt::format("height: need 0 < min <= max ({:g}, {:g})", height_min, height_max));
}

std::vector<MarkerComparison> compareMarkerTrackers(const world::Scene& scene,
                                                    const MarkerParams& marker,
                                                    const CameraParams& kinect,
                                                    const MarkerPlacementParams& placement) {
  placement.validate();
  world::Renderer renderer(scene);
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  const VisionMarkerTracker vision(marker, kinect);
  const MarkerTracker& geometric = vision.geometric();
  const std::vector<world::Solid> solids = world::sceneSolids(scene);
  const int markers = world::markerCount(scene);
  world::Rng draw(placement.seed), pixels(placement.seed ^ 0x9e3779b97f4a7c15ull);
  const double ugv_radius = world::defaultFootprintRadius(world::RobotType::Ugv);
  const double mav_radius = world::defaultFootprintRadius(world::RobotType::Mav);
  const double mav_height = world::defaultBodyHeight(world::RobotType::Mav);
  auto inside = [&](const Eigen::Vector2d& p, double margin) {
    return (p.array() > scene.bounds_min.array() + margin).all() &&
           (p.array() < scene.bounds_max.array() - margin).all();
  };
  std::vector<MarkerComparison> out;
  const long attempts_limit = 10000L * placement.placements;
  for (long attempt = 0;
       static_cast<int>(out.size()) < placement.placements && attempt < attempts_limit; ++attempt) {
    MarkerComparison c;
    c.ugv = Eigen::Vector2d(scene.bounds_min.x() + draw.uniform() * scene.size().x(),
                            scene.bounds_min.y() + draw.uniform() * scene.size().y());
    const double bearing = 2 * M_PI * draw.uniform();
    const double horizontal =
        placement.distance_min + (placement.distance_max - placement.distance_min) * draw.uniform();
    const double height =
        placement.height_min + (placement.height_max - placement.height_min) * draw.uniform();
    c.mav_yaw = 2 * M_PI * draw.uniform() - M_PI;
    const Eigen::Vector2d mav_xy =
        c.ugv + horizontal * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    c.mav = Eigen::Vector3d(mav_xy.x(), mav_xy.y(), height);
    if (!inside(c.ugv, ugv_radius) || !inside(mav_xy, mav_radius)) continue;
    bool clear = true;
    for (const world::Solid& solid : solids) {
      if (solid.footprintOverlapsDisc(c.ugv, ugv_radius) ||
          (solid.z_max > height - 0.5 * mav_height - 0.05 &&
           solid.footprintOverlapsDisc(mav_xy, mav_radius)))
        clear = false;
    }
    if (!clear) continue;
    c.marker_id = static_cast<int>(out.size()) % markers;

    // The two robots, for the ray caster and the renderer alike.
    const std::vector<world::RenderRobot> robots =
        ugvAndMav(c.ugv, c.mav, c.mav_yaw, marker.marker_size, c.marker_id);
    caster->setRobotBodies({robots[0].body, robots[1].body});
    renderer.setRobots(robots);

    const Eigen::Vector3d center =
        markerCenter(planarPose(mav_xy.x(), mav_xy.y(), height, c.mav_yaw));
    const MarkerDetection truth = geometric.geometry(c.ugv, center, c.mav_yaw);
    c.distance = truth.distance;
    c.normal_angle = truth.normal_angle;
    c.geometric_in_view = truth.visible;
    c.geometric_visible =
        geometric.observe(*caster, c.ugv, 0, center, c.mav_yaw, c.marker_id).visible;
    const MarkerDetection seen = vision.measure(renderer, c.ugv, 0, center, c.marker_id, pixels);
    c.vision_detected = seen.detected;
    if (seen.detected) {
      c.position_error_vector = seen.position - truth.position;
      c.position_error = c.position_error_vector.norm();
      c.angle_error = seen.orientation.angularDistance(truth.orientation);
    }
    out.push_back(c);
  }
  if (static_cast<int>(out.size()) < placement.placements)
    throw std::invalid_argument(fmt::format(
        "{}: found room for {} of {} placements (the scene is too cramped for these distances)",
        scene.name, out.size(), placement.placements));
  return out;
}

}  // namespace ugvmav::sensors
