#include "planner/desk_fusion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensors/camera.hpp"
#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "world/geometry.hpp"
#include "world/random.hpp"
#include "world/ray_caster.hpp"
#include "world/renderer.hpp"

namespace ugvmav::planner {
namespace {

// The lawnmower over a desk (world frame, m): lines along the desk's longer side, `margin` beyond
// its edges, `lead_in` before the first line's start; `reversed` flies it from the other end.
std::vector<Eigen::Vector2d> lawnmower(const world::SceneObject& desk,
                                       const DeskFlightParams& flight, double margin,
                                       double lead_in, bool reversed) {
  const bool along_x = desk.size.x() >= desk.size.y();
  const double half_long = 0.5 * (along_x ? desk.size.x() : desk.size.y()) + margin;
  const double half_short = 0.5 * (along_x ? desk.size.y() : desk.size.x()) + margin;
  const int lines =
      std::max(2, static_cast<int>(std::ceil(2.0 * half_short / flight.line_spacing)) + 1);
  std::vector<Eigen::Vector2d> local;  // (long, short) in the desk's frame
  for (int k = 0; k < lines; ++k) {
    const double across = -half_short + 2.0 * half_short * k / (lines - 1);
    const double from = k % 2 == 0 ? -half_long : half_long;
    if (k == 0) local.emplace_back(from - lead_in, across);
    local.emplace_back(from, across);
    local.emplace_back(-from, across);
  }
  if (reversed)
    for (Eigen::Vector2d& p : local) p.x() = -p.x();
  const Eigen::Rotation2Dd turn(desk.yaw);
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector2d& p : local) {
    const Eigen::Vector2d in_desk = along_x ? p : Eigen::Vector2d(p.y(), p.x());
    out.push_back(desk.center + turn * in_desk);
  }
  return out;
}

// Points every `step` m along the polyline from its start (its end added when it falls between).
std::vector<Eigen::Vector2d> sample(const std::vector<Eigen::Vector2d>& path, double step) {
  std::vector<Eigen::Vector2d> out;
  double next = 0.0, travelled = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d leg = path[i] - path[i - 1];
    const double length = leg.norm();
    if (length < 1e-12) continue;
    for (; next <= travelled + length; next += step)
      out.push_back(path[i - 1] + leg * ((next - travelled) / length));
    travelled += length;
  }
  if (out.empty() || (out.back() - path.back()).norm() > 1e-9) out.push_back(path.back());
  return out;
}

}  // namespace

void DeskFlightParams::validate() const {
  auto positive = [](double value, const char* name) {
    if (!(value > 0.0 && std::isfinite(value)))
      throw std::invalid_argument(fmt::format("{}: must be > 0 ({:g})", name, value));
  };
  positive(height, "height");
  positive(line_spacing, "line_spacing");
  positive(speed, "speed");
  positive(grid_resolution, "grid_resolution");
  positive(scan_height, "scan_height");
  if (!(margin >= 0.0 && std::isfinite(margin)))
    throw std::invalid_argument(fmt::format("margin: must be >= 0 ({:g})", margin));
  if (!(lead_in >= 0.0 && std::isfinite(lead_in)))
    throw std::invalid_argument(fmt::format("lead_in: must be >= 0 ({:g})", lead_in));
  if (ugv_standoffs.empty()) throw std::invalid_argument("ugv_standoffs: none given");
  for (double standoff : ugv_standoffs) positive(standoff, "ugv_standoffs");
}

GridCells lrfGrid(const world::Scene& scene, double resolution, double scan_height) {
  if (!(resolution > 0.0)) throw std::invalid_argument("lrfGrid: resolution must be > 0");
  GridCells grid;
  grid.resolution = resolution;
  grid.origin = scene.bounds_min;
  grid.width = static_cast<int>(std::ceil(scene.size().x() / resolution - 1e-9));
  grid.height = static_cast<int>(std::ceil(scene.size().y() / resolution - 1e-9));
  std::vector<world::Solid> crossing;
  for (const world::Solid& solid : world::sceneSolids(scene))
    if (solid.z_min <= scan_height && solid.z_max >= scan_height) crossing.push_back(solid);
  // Which cell centres lie in a solid (a border of cells round the grid counts as outside).
  const int w = grid.width + 2, h = grid.height + 2;
  std::vector<char> inside(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  for (const world::Solid& solid : crossing) {
    Eigen::Vector2d lower, upper;
    solid.footprintBounds(lower, upper);
    int c0 = 0, r0 = 0, c1 = 0, r1 = 0;
    grid.cellOf(lower, c0, r0);  // (off the grid too: clamped below)
    grid.cellOf(upper, c1, r1);
    for (int row = std::max(0, r0); row <= std::min(grid.height - 1, r1); ++row)
      for (int column = std::max(0, c0); column <= std::min(grid.width - 1, c1); ++column)
        if (solid.footprintContains(grid.centre(column, row)))
          inside[static_cast<std::size_t>(row + 1) * w + static_cast<std::size_t>(column + 1)] = 1;
  }
  grid.state.assign(static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height),
                    0);
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      auto in = [&](int c, int r) {
        return inside[static_cast<std::size_t>(r + 1) * w + static_cast<std::size_t>(c + 1)] != 0;
      };
      if (!in(column, row)) continue;
      const bool enclosed =
          in(column - 1, row) && in(column + 1, row) && in(column, row - 1) && in(column, row + 1);
      grid.state[grid.index(column, row)] = enclosed ? -1 : 1;
    }
  }
  return grid;
}

std::vector<DeskFlight> flyOverDesks(const world::Scene& scene, const sensors::MarkerParams& marker,
                                     const sensors::CameraParams& down,
                                     const robots::DriftParams& drift,
                                     const DeskFlightParams& flight,
                                     const CameraMappingParams& mapping,
                                     const std::vector<int>& desks) {
  flight.validate();
  std::vector<int> chosen = desks;
  if (chosen.empty())
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
      if (scene.objects[i].type == world::ObjectType::Desk) chosen.push_back(static_cast<int>(i));
  for (int index : chosen)
    if (index < 0 || index >= static_cast<int>(scene.objects.size()) ||
        scene.objects[static_cast<std::size_t>(index)].type != world::ObjectType::Desk)
      throw std::invalid_argument(fmt::format("object {} of the scene is not a desk", index));

  const std::vector<world::Solid> solids = world::sceneSolids(scene);
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  const GridCells grid = lrfGrid(scene, flight.grid_resolution, flight.scan_height);
  const auto surface = trueSurfaceHeight(*caster);
  world::Renderer renderer(scene);
  const sensors::Camera camera(sensors::CameraKind::Down, down);
  const sensors::MarkerTracker tracker(marker);
  sensors::MarkerParams exact = marker;
  exact.noise_enabled = false;
  const sensors::MarkerTracker seeing(exact);
  const double mav_radius = world::defaultFootprintRadius(world::RobotType::Mav);
  const double mav_height = world::defaultBodyHeight(world::RobotType::Mav);
  const double step = flight.speed / down.rate;

  std::vector<DeskFlight> results;
  for (int index : chosen) {
    DeskFlight result;
    result.object_index = index;
    result.desk = scene.objects[static_cast<std::size_t>(index)];
    const world::SceneObject& desk = result.desk;
    const double yaw = desk.yaw;
    // The path: the first of these variants that keeps the MAV clear of everything that reaches
    // its height and inside the scene.
    std::vector<Eigen::Vector2d> path;
    for (double margin : {flight.margin, 0.5 * flight.margin, 0.0}) {
      for (double lead_in : {flight.lead_in, 0.0}) {
        for (bool reversed : {false, true}) {
          if (!path.empty()) break;
          std::vector<Eigen::Vector2d> points =
              sample(lawnmower(desk, flight, margin, lead_in, reversed), step);
          const bool clear = std::all_of(points.begin(), points.end(), [&](const auto& p) {
            if ((p.array() < scene.bounds_min.array() + mav_radius).any() ||
                (p.array() > scene.bounds_max.array() - mav_radius).any())
              return false;
            return std::none_of(solids.begin(), solids.end(), [&](const world::Solid& solid) {
              return solid.z_max > flight.height - 0.5 * mav_height - 0.1 &&
                     solid.z_min < flight.height + 0.5 * mav_height &&
                     solid.footprintOverlapsDisc(p, mav_radius + 0.05);
            });
          });
          if (clear) path = std::move(points);
        }
      }
    }
    if (path.empty()) {
      result.skipped = "no lawnmower over it keeps clear of the walls";
      results.push_back(std::move(result));
      continue;
    }
    auto bodyAt = [&](std::size_t k) {
      return sensors::planarPose(path[k].x(), path[k].y(), flight.height, yaw);
    };
    // The UGV's spot: the clear one from which the tracker (without noise) sees the MAV most.
    int best_seen = -1;
    const Eigen::Rotation2Dd turn(yaw);
    for (double standoff : flight.ugv_standoffs) {
      const Eigen::Vector2d sides[4] = {{0.5 * desk.size.x() + standoff, 0.0},
                                        {-0.5 * desk.size.x() - standoff, 0.0},
                                        {0.0, 0.5 * desk.size.y() + standoff},
                                        {0.0, -0.5 * desk.size.y() - standoff}};
      for (const Eigen::Vector2d& side : sides) {
        const Eigen::Vector2d spot = desk.center + turn * side;
        const double ugv_radius = world::defaultFootprintRadius(world::RobotType::Ugv);
        if ((spot.array() < scene.bounds_min.array() + ugv_radius).any() ||
            (spot.array() > scene.bounds_max.array() - ugv_radius).any() ||
            world::solidAtStart(solids, spot, world::RobotType::Ugv, 0.05) != nullptr)
          continue;
        world::Rng unused(0);
        int seen = 0;
        for (std::size_t k = 0; k < path.size(); k += 5) {
          const Eigen::Isometry3d body = bodyAt(k);
          seen += seeing.measure(*caster, spot, -1, sensors::markerCenter(body), yaw, 0, unused)
                      .visible;
        }
        if (seen > best_seen) best_seen = seen, result.ugv = spot;
      }
    }
    if (best_seen <= 0) {
      result.skipped = "no spot beside it from which a UGV's tracker sees the MAV";
      results.push_back(std::move(result));
      continue;
    }
    // The flight: the estimate drifts with the true motion and takes the tracker's fixes at its
    // rate; each frame records the estimate's camera position and the truth.
    const std::string stream = fmt::format("desk{}", index);
    world::Rng marker_rng = world::Rng::stream(flight.seed, stream, "marker");
    world::Rng camera_rng = world::Rng::stream(flight.seed, stream, "camera_down");
    robots::MavPoseEstimate estimate(drift, bodyAt(0),
                                     world::Rng::stream(flight.seed, stream, "drift"));
    std::vector<CameraFrame> frames;
    std::vector<Eigen::Isometry3d> bodies;
    double next_fix = 0.0, error_sum = 0.0;
    for (std::size_t k = 0; k < path.size(); ++k) {
      const double stamp = static_cast<double>(k) / down.rate;
      const Eigen::Isometry3d body = bodyAt(k);
      estimate.update(body);
      if (stamp + 1e-9 >= next_fix) {
        next_fix += 1.0 / marker.rate;
        const sensors::MarkerDetection detection = tracker.measure(
            *caster, result.ugv, -1, sensors::markerCenter(body), yaw, 0, marker_rng);
        if (detection.detected) {
          estimate.correct(robots::bodyPoseFromMarker(detection, mav_height));
          ++result.fixes;
        }
      }
      CameraFrame frame;
      frame.index = static_cast<int>(k);
      frame.stamp = stamp;
      const Eigen::Isometry3d X_WC =
          sensors::cameraOpticalPose(sensors::CameraKind::Down, body, marker);
      frame.truth = X_WC;
      frame.gravity = X_WC.rotation().transpose() * -Eigen::Vector3d::UnitZ();
      frame.estimated_position =
          sensors::cameraOpticalPose(sensors::CameraKind::Down, estimate.pose(), marker)
              .translation();
      error_sum += (frame.estimated_position - X_WC.translation()).norm();
      frames.push_back(frame);
      bodies.push_back(body);
    }
    result.frames = static_cast<int>(frames.size());
    result.estimate_error = error_sum / static_cast<double>(frames.size());
    // The frames, rendered as the mapper asks for them (in order, once each: the camera's
    // noise stream stays the same), with the UGV in view and the MAV left out.
    auto image_of = [&](std::size_t i) {
      const Eigen::Isometry3d& body = bodies[i];
      renderer.setRobots(
          sensors::ugvAndMav(result.ugv, body.translation(), yaw, marker.marker_size, 0));
      world::RenderedFrame image;
      camera.capture(renderer, *frames[i].truth, 1, camera_rng, image);
      return image;
    };
    result.segments = mapFromCamera(frames, image_of, camera.intrinsics(), &grid, surface, mapping);
    result.visit = fuseVisit(result.segments, &grid, surface, mapping);
    results.push_back(std::move(result));
  }
  return results;
}

}  // namespace ugvmav::planner
