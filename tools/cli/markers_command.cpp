#include "tools/cli/markers_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "sensors/marker_comparison.hpp"
#include "tools/cli/cli_common.hpp"
#include "world/atomic_file.hpp"
#include "world/numeric.hpp"

namespace ugvmav::tools {
namespace {

constexpr double kDegree = world::kRadiansPerDegree;

// The q-quantile (0..1) of `values` (nearest rank); 0 when empty.
double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t rank =
      static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())) - 1.0 + 1e-9);
  return values[std::min(rank, values.size() - 1)];
}

// One table row over the placements that `in` selects.
struct Bin {
  std::string label;
  int placements = 0, visible = 0, found_visible = 0, found_other = 0;
  std::vector<double> position, angle;
  double model_position = 0.0,
         model_angle = 0.0;  // the geometric model's sigma at the bin's middle
};

std::string row(const Bin& bin) {
  const double rate = bin.visible > 0 ? 100.0 * bin.found_visible / bin.visible : 0.0;
  const bool any = !bin.position.empty();
  return fmt::format(
      "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |", bin.label, bin.placements,
      bin.visible, bin.visible > 0 ? fmt::format("{:.1f} %", rate) : std::string("—"),
      bin.found_other, any ? fmt::format("{:.1f}", 1000 * quantile(bin.position, 0.5)) : "—",
      any ? fmt::format("{:.1f}", 1000 * quantile(bin.position, 0.95)) : "—",
      any ? fmt::format("{:.2f}", quantile(bin.angle, 0.5) / kDegree) : "—",
      any ? fmt::format("{:.2f}", quantile(bin.angle, 0.95) / kDegree) : "—",
      fmt::format("{:.1f}", 1000 * bin.model_position),
      fmt::format("{:.2f}", bin.model_angle / kDegree));
}

const char* kHeader =
    "| {} | placements | geometric: visible | vision: found of those | vision: found, not "
    "visible | position error median, mm | p95, mm | angle error median, ° | p95, ° | geometric "
    "model σ (position, 3D), mm | model σ (angle), ° "
    "|\n|---|---|---|---|---|---|---|---|---|---|---|";

}  // namespace

int runMarkers(const MarkersOptions& options) {
  const LoadedScene loaded = loadScene(options.scene_file, options.set_options);
  if (options.placements < 1 || options.placements > 100000)
    throw InputError(fmt::format("--placements: must be 1 to 100000 ({})", options.placements));
  if (!(options.distance_max > 0.3 && options.distance_max <= 20.0))
    throw InputError(
        fmt::format("--distance-max: must be in (0.3, 20] m ({:g})", options.distance_max));
  // The first UGV's tracker and Kinect (every UGV has its own set-up; this compares one).
  const world::RobotSpec* ugv = nullptr;
  for (const world::RobotSpec& robot : loaded.scene.robots)
    if (robot.type == world::RobotType::Ugv && ugv == nullptr) ugv = &robot;
  const sensors::SensorSet& set =
      ugv != nullptr ? loaded.sensors.forRobot(ugv->name) : loaded.sensors.defaults;
  sensors::MarkerPlacementParams placement;
  placement.placements = options.placements;
  placement.seed = options.seed;
  placement.distance_max = options.distance_max;
  const std::vector<sensors::MarkerComparison> results =
      sensors::compareMarkerTrackers(loaded.scene, set.marker, set.kinect, placement);

  const sensors::MarkerParams& m = set.marker;
  auto fill = [&](Bin& bin, const sensors::MarkerComparison& r) {
    ++bin.placements;
    bin.visible += r.geometric_visible;
    bin.found_visible += r.geometric_visible && r.vision_detected;
    bin.found_other += !r.geometric_visible && r.vision_detected;
    if (r.vision_detected) {
      bin.position.push_back(r.position_error);
      bin.angle.push_back(r.angle_error);
    }
  };
  // By distance (camera to marker centre), 0.5 m bins.
  std::vector<Bin> by_distance;
  for (double from = 0.0; from < options.distance_max + 2.0; from += 0.5) {
    Bin bin;
    bin.label = fmt::format("{:.1f}–{:.1f} m", from, from + 0.5);
    const double middle = from + 0.25;
    // The model draws each axis with sigma; the 3D error's RMS is sqrt(3) sigma.
    bin.model_position = std::sqrt(3.0) * (m.position_stddev + m.position_stddev_per_m * middle +
                                           m.position_stddev_per_m2 * middle * middle);
    bin.model_angle = m.angle_stddev + m.angle_stddev_per_m * middle;
    for (const auto& r : results)
      if (r.distance >= from && r.distance < from + 0.5) fill(bin, r);
    if (bin.placements > 0) by_distance.push_back(bin);
  }
  // By the angle between the marker's normal and the ray, 15° bins (within 2.5 m).
  std::vector<Bin> by_angle;
  for (int from = 0; from < 90; from += 15) {
    Bin bin;
    bin.label = fmt::format("{}–{}°", from, from + 15);
    bin.model_position = std::sqrt(3.0) * (m.position_stddev + m.position_stddev_per_m * 1.5 +
                                           m.position_stddev_per_m2 * 1.5 * 1.5);
    bin.model_angle = m.angle_stddev + m.angle_stddev_per_m * 1.5;
    for (const auto& r : results)
      if (r.distance < 2.5 && r.normal_angle >= from * kDegree &&
          r.normal_angle < (from + 15) * kDegree)
        fill(bin, r);
    if (bin.placements > 0) by_angle.push_back(bin);
  }
  // The geometric model's noise fitted to the vision tracker's errors where the model sees the
  // marker: the per-axis position sigma as a + c d^2 (PnP's depth error grows with the square of
  // the distance), the per-axis angle sigma as a + b d; least squares on |error| scaled to sigma
  // (E|x| = sigma sqrt(2/pi) for a normal x; a rotation angle drawn with sigma per axis has a
  // mean of 2 sqrt(2/pi) sigma, a Maxwell distribution).
  auto fitLine = [](const std::vector<std::pair<double, double>>& points, double& a, double& b) {
    double n = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
    for (const auto& [x, y] : points) n += 1, sx += x, sxx += x * x, sy += y, sxy += x * y;
    const double det = n * sxx - sx * sx;
    if (n < 6 || std::abs(det) < 1e-12) return false;
    a = (sxx * sy - sx * sxy) / det;
    b = (n * sxy - sx * sy) / det;
    return true;
  };
  std::vector<std::pair<double, double>> position_points, angle_points;
  int within_two = 0, visible_within_two = 0;
  for (const auto& r : results) {
    if (r.distance <= 2.0 && r.geometric_visible) {
      ++visible_within_two;
      within_two += r.vision_detected;
    }
    if (!r.vision_detected || !r.geometric_visible) continue;
    for (int axis = 0; axis < 3; ++axis)
      position_points.emplace_back(r.distance * r.distance,
                                   std::abs(r.position_error_vector[axis]) / std::sqrt(2.0 / M_PI));
    angle_points.emplace_back(r.distance, r.angle_error / (2.0 * std::sqrt(2.0 / M_PI)));
  }
  double position_a = 0, position_c = 0, angle_a = 0, angle_b = 0;
  const bool fit =
      fitLine(position_points, position_a, position_c) && fitLine(angle_points, angle_a, angle_b);

  std::ostringstream out;
  out << fmt::format(
      "{}: {} placements (seed {}), UGV '{}', marker {:g} m, Kinect {}x{} "
      "(pixel noise {:g})\n\n",
      loaded.scene.name, results.size(), options.seed, ugv != nullptr ? ugv->name : "-",
      m.marker_size, set.kinect.width, set.kinect.height,
      set.kinect.noise_enabled ? set.kinect.pixel_stddev : 0.0);
  out << fmt::format(kHeader, "camera to marker") << "\n";
  for (const Bin& bin : by_distance) out << row(bin) << "\n";
  out << "\n" << fmt::format(kHeader, "marker normal to ray (within 2.5 m)") << "\n";
  for (const Bin& bin : by_angle) out << row(bin) << "\n";
  out << fmt::format(
      "\nwithin 2 m where the geometric tracker sees the marker: vision found {} of {} ({:.1f} "
      "%)\n",
      within_two, visible_within_two,
      visible_within_two > 0 ? 100.0 * within_two / visible_within_two : 0.0);
  if (fit)
    out << fmt::format(
        "fitted per-axis sigma where the geometric tracker sees the marker ({} detections): "
        "position {:.4f} m + {:.5f} m/m² d² (model: {:g} + {:g} d + {:g} d²); angle {:.2f}° + "
        "{:.2f}°/m d (model: {:.2f}° + {:.2f}°/m d)\n",
        angle_points.size(), position_a, position_c, m.position_stddev, m.position_stddev_per_m,
        m.position_stddev_per_m2, angle_a / kDegree, angle_b / kDegree, m.angle_stddev / kDegree,
        m.angle_stddev_per_m / kDegree);
  std::cout << out.str();

  if (!options.csv.empty()) {
    std::ostringstream csv;
    csv << "ugv_x,ugv_y,mav_x,mav_y,mav_z,mav_yaw,marker_id,distance,normal_angle,"
           "geometric_visible,vision_detected,position_error,error_x,error_y,error_z,angle_error\n";
    for (const auto& r : results)
      csv << fmt::format(
          "{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.5f},{},{:.5f},{:.5f},{},{},{:.6f},"
          "{:.6f},{:.6f},{:.6f},{:.6f}\n",
          r.ugv.x(), r.ugv.y(), r.mav.x(), r.mav.y(), r.mav.z(), r.mav_yaw, r.marker_id, r.distance,
          r.normal_angle, r.geometric_visible ? 1 : 0, r.vision_detected ? 1 : 0, r.position_error,
          r.position_error_vector.x(), r.position_error_vector.y(), r.position_error_vector.z(),
          r.angle_error);
    world::writeFileAtomically(options.csv, csv.str());
  }
  return kExitOk;
}

void registerMarkers(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<MarkersOptions>();
  CLI::App* markers = app.add_subcommand(
      "markers",
      "Compare the geometric and the vision (ArUco, rendered Kinect) marker trackers on random "
      "placements: detection by distance and angle, pose errors");
  markers->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  markers->add_option("--placements", options->placements, "UGV-MAV placements to draw")
      ->capture_default_str();
  markers->add_option("--seed", options->seed, "Seed of the placements and the pixel noise")
      ->capture_default_str();
  markers
      ->add_option("--distance-max", options->distance_max,
                   "Largest horizontal UGV-MAV distance, m")
      ->capture_default_str();
  markers->add_option("--csv", options->csv, "Write every placement's results to this CSV file");
  markers->add_option("--set", options->set_options,
                      "Override a scene key, KEY=VALUE (repeatable; e.g. "
                      "sensors.kinect.noise.pixel_stddev=4)");
  commands.push_back({markers, [options] { return runMarkers(*options); }});
}

}  // namespace ugvmav::tools
