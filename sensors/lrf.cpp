#include "sensors/lrf.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::sensors {

void LrfParams::validate(const std::string& where) const {
  auto fail = [&](const char* key, double value) {
    throw std::invalid_argument(where + "." + key + ": out of range (" +
                                fmt::format("{:g}", value) + ")");
  };
  if (!(fov > 0.0 && fov <= 2.0 * M_PI)) fail("fov_deg", fov * 180.0 / M_PI);
  if (beams < 2 || beams > 100000) fail("beams", beams);
  if (!(range_min >= 0.0)) fail("range_min", range_min);
  if (!(range_max > range_min && std::isfinite(range_max))) fail("range_max", range_max);
  if (!(rate > 0.0 && rate <= 1000.0)) fail("rate", rate);
  if (!(mount_height > 0.0 && std::isfinite(mount_height))) fail("mount_height", mount_height);
  noise.validate(where);
}

Lrf::Lrf(const LrfParams& params, world::Rng& rng) : params_(params) {
  params_.validate();
  bias_ = drawBias(params_.noise, rng);
}

std::vector<world::Ray> Lrf::rays(const Eigen::Isometry3d& X_WS) const {
  std::vector<world::Ray> rays(static_cast<std::size_t>(params_.beams));
  const double increment = params_.fov / (params_.beams - 1);
  const Eigen::Vector3f origin = X_WS.translation().cast<float>();
  for (int i = 0; i < params_.beams; ++i) {
    const double angle = -0.5 * params_.fov + i * increment;
    world::Ray& ray = rays[static_cast<std::size_t>(i)];
    ray.origin = origin;
    ray.direction =
        (X_WS.rotation() * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0)).cast<float>();
    ray.range_min = 0.0f;
    ray.range_max = static_cast<float>(params_.range_max);
  }
  return rays;
}

LaserScan Lrf::measure(const world::RayCaster& caster, const Eigen::Isometry3d& X_WS, int own_body,
                       world::Rng& rng) const {
  const std::vector<world::Ray> beams = rays(X_WS);
  std::vector<world::RayHit> hits;
  caster.cast(beams, hits, own_body);
  LaserScan scan;
  scan.angle_min = -0.5 * params_.fov;
  scan.angle_max = 0.5 * params_.fov;
  scan.angle_increment = params_.fov / (params_.beams - 1);
  scan.range_min = params_.range_min;
  scan.range_max = params_.range_max;
  scan.ranges.resize(hits.size());
  scan.robot_hit.resize(hits.size());
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const world::RayHit& hit = hits[i];
    scan.robot_hit[i] = hit.kind == world::HitKind::Robot ? hit.index : -1;
    double range = params_.range_max;
    if (hit.kind != world::HitKind::Miss && hit.range >= params_.range_min) {
      range = std::clamp(noisyRange(hit.range, params_.noise, bias_, rng), params_.range_min,
                         params_.range_max);
      if (params_.noise.enabled && params_.noise.dropout > 0.0 &&
          rng.bernoulli(params_.noise.dropout)) {
        range = params_.range_max;
      }
    }
    if (range == params_.range_max) scan.robot_hit[i] = -1;
    scan.ranges[i] = range;
  }
  return scan;
}

}  // namespace ugvmav::sensors
