#include "sensors/depth.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::sensors {

void DepthParams::validate(const std::string& where) const {
  auto fail = [&](const char* key, double value) {
    throw std::invalid_argument(where + "." + key + ": out of range (" +
                                fmt::format("{:g}", value) + ")");
  };
  if (!(fov_horizontal > 0.0 && fov_horizontal < M_PI))
    fail("fov_horizontal_deg", fov_horizontal * 180.0 / M_PI);
  if (!(fov_vertical > 0.0 && fov_vertical < M_PI))
    fail("fov_vertical_deg", fov_vertical * 180.0 / M_PI);
  if (columns < 1 || columns > 4096) fail("columns", columns);
  if (rows < 1 || rows > 4096) fail("rows", rows);
  if (!(range_min >= 0.0)) fail("range_min", range_min);
  if (!(range_max > range_min && std::isfinite(range_max))) fail("range_max", range_max);
  if (!(rate_active > 0.0 && rate_active <= 1000.0)) fail("rate_active", rate_active);
  if (!(rate_passive > 0.0 && rate_passive <= 1000.0)) fail("rate_passive", rate_passive);
  if (!(noise_scale >= 0.0 && std::isfinite(noise_scale))) fail("noise.scale", noise_scale);
  if (!(edge_threshold > 0.0 && std::isfinite(edge_threshold)))
    fail("noise.edge_threshold", edge_threshold);
  if (!(edge_dropout >= 0.0 && edge_dropout <= 1.0)) fail("noise.edge_dropout", edge_dropout);
}

double kinectDepthStddev(double depth) { return 0.0012 + 0.0019 * (depth - 0.4) * (depth - 0.4); }

DepthSensor::DepthSensor(const DepthParams& params) : params_(params) {
  params_.validate();
  const double fx = 0.5 * params_.columns / std::tan(0.5 * params_.fov_horizontal);
  const double fy = 0.5 * params_.rows / std::tan(0.5 * params_.fov_vertical);
  for (int v = 0; v < params_.rows; ++v) {
    for (int u = 0; u < params_.columns; ++u) {
      const double x = (u + 0.5 - 0.5 * params_.columns) / fx;
      const double y = (v + 0.5 - 0.5 * params_.rows) / fy;
      pixel_directions_.push_back(Eigen::Vector3d(x, y, 1.0).normalized());
    }
  }
}

Eigen::Matrix3d DepthSensor::bodyToOptical() {
  // Columns: the optical x, y, z axes in the body frame: right, backward (image down), down.
  Eigen::Matrix3d rotation;
  rotation.col(0) = Eigen::Vector3d(0, -1, 0);
  rotation.col(1) = Eigen::Vector3d(-1, 0, 0);
  rotation.col(2) = Eigen::Vector3d(0, 0, -1);
  return rotation;
}

std::vector<world::Ray> DepthSensor::rays(const Eigen::Isometry3d& X_WC) const {
  std::vector<world::Ray> rays(pixel_directions_.size());
  const Eigen::Vector3f origin = X_WC.translation().cast<float>();
  for (std::size_t i = 0; i < rays.size(); ++i) {
    rays[i].origin = origin;
    rays[i].direction = (X_WC.rotation() * pixel_directions_[i]).cast<float>();
    // Depth limits along the axis become range limits along each pixel's ray.
    rays[i].range_max = static_cast<float>(params_.range_max / pixel_directions_[i].z());
  }
  return rays;
}

DepthCloud DepthSensor::measure(const world::RayCaster& caster, const Eigen::Isometry3d& X_WC,
                                int own_body, world::Rng& rng) const {
  const std::vector<world::Ray> pixels = rays(X_WC);
  std::vector<world::RayHit> hits;
  caster.cast(pixels, hits, own_body);
  // Ideal depth image (0 = no return).
  std::vector<double> depth(hits.size(), 0.0);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (hits[i].kind == world::HitKind::Miss) continue;
    const double z = hits[i].range * pixel_directions_[i].z();
    if (z >= params_.range_min && z <= params_.range_max) depth[i] = z;
  }
  DepthCloud cloud;
  const int columns = params_.columns, rows = params_.rows;
  cloud.columns = columns;
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < columns; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * columns + u);
      const double z = depth[i];
      if (z == 0.0) continue;
      if (params_.noise_enabled) {
        bool edge = false;
        const int neighbours[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
        for (const auto& n : neighbours) {
          if (n[0] < 0 || n[1] < 0 || n[0] >= columns || n[1] >= rows) continue;
          const double other = depth[static_cast<std::size_t>(n[1] * columns + n[0])];
          if (other == 0.0 || std::abs(other - z) > params_.edge_threshold) edge = true;
        }
        if (edge && rng.bernoulli(params_.edge_dropout)) continue;
      }
      double noisy = z;
      if (params_.noise_enabled)
        noisy = z + rng.gaussian(0.0, params_.noise_scale * kinectDepthStddev(z));
      cloud.points.push_back(pixel_directions_[i] * (noisy / pixel_directions_[i].z()));
      cloud.robot_hit.push_back(hits[i].kind == world::HitKind::Robot ? hits[i].index : -1);
      cloud.pixel.push_back(static_cast<int>(i));
    }
  }
  return cloud;
}

}  // namespace ugvmav::sensors
