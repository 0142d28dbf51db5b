#include "sensors/depth.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::sensors {

const world::KeyTable<DepthParams>& depthKeys() {
  using K = world::KeyMaker<DepthParams>;
  using world::Range;
  static const world::KeyTable<DepthParams> keys = {
      K::angle("fov_horizontal_deg", Range::open(0, 180), "deg", "horizontal field of view",
               [](auto& s) -> auto& { return s.fov_horizontal; }),
      K::angle("fov_vertical_deg", Range::open(0, 180), "deg", "vertical field of view",
               [](auto& s) -> auto& { return s.fov_vertical; }),
      K::count("columns", Range::closed(1, 4096), "rays (pixels) across the field of view",
               [](auto& s) -> auto& { return s.columns; }),
      K::count("rows", Range::closed(1, 4096), "rays (pixels) down the field of view",
               [](auto& s) -> auto& { return s.rows; }),
      K::number("range_min", Range::atLeast(0), "m",
                "depth along the optical axis; closer, a pixel returns nothing",
                [](auto& s) -> auto& { return s.range_min; }),
      K::number("range_max", Range::above(0), "m",
                "farther, a pixel returns nothing; above range_min",
                [](auto& s) -> auto& { return s.range_max; }),
      K::number("rate_active", Range::openClosed(0, 1000), "Hz", "while the MAV maps (active)",
                [](auto& s) -> auto& { return s.rate_active; }),
      K::number("rate_passive", Range::openClosed(0, 1000), "Hz",
                "while the MAV follows its UGV (passive)",
                [](auto& s) -> auto& { return s.rate_passive; }),
      K::flag("noise.enabled", "false: exact depths",
              [](auto& s) -> auto& { return s.noise_enabled; }),
      K::number("noise.scale", Range::atLeast(0), "",
                "multiplies the Kinect axial noise 0.0012 + 0.0019 (z - 0.4)^2 m (Nguyen 2012)",
                [](auto& s) -> auto& { return s.noise_scale; }),
      K::number("noise.edge_threshold", Range::above(0), "m",
                "a pixel whose 4-neighbour differs in depth by more is an edge",
                [](auto& s) -> auto& { return s.edge_threshold; }),
      K::number("noise.edge_dropout", Range::closed(0, 1), "",
                "probability that an edge pixel returns nothing",
                [](auto& s) -> auto& { return s.edge_dropout; }),
  };
  return keys;
}

void DepthParams::validate(const std::string& where) const {
  world::checkKeyRanges(depthKeys(), *this, where);
  if (!(range_max > range_min))
    throw std::invalid_argument(fmt::format("{}.range_max: out of range ({:g})", where, range_max));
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
  cloud.points.reserve(hits.size());
  cloud.robot_hit.reserve(hits.size());
  cloud.pixel.reserve(hits.size());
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
