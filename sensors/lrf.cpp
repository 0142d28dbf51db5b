#include "sensors/lrf.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::sensors {

const world::KeyTable<LrfParams>& lrfKeys() {
  using K = world::KeyMaker<LrfParams>;
  using world::Range;
  static const world::KeyTable<LrfParams> keys = [] {
    world::KeyTable<LrfParams> table = {
        K::angle("fov_deg", Range::openClosed(0, 360), "deg",
                 "scan width, centred on the body's forward axis",
                 [](auto& s) -> auto& { return s.fov; }),
        K::count("beams", Range::closed(2, 100000),
                 "beams across the width, the first at -fov/2, the last at +fov/2",
                 [](auto& s) -> auto& { return s.beams; }),
        K::number("range_min", Range::atLeast(0), "m", "a return closer than this reads range_max",
                  [](auto& s) -> auto& { return s.range_min; }),
        K::number("range_max", Range::above(0), "m", "a miss reads range_max; above range_min",
                  [](auto& s) -> auto& { return s.range_max; }),
        K::number("rate", Range::openClosed(0, 1000), "Hz", "scans per second",
                  [](auto& s) -> auto& { return s.rate; }),
        K::number("mount_height", Range::above(0), "m", "above the floor: the scan plane",
                  [](auto& s) -> auto& { return s.mount_height; }),
    };
    world::appendKeys(table, "noise", rangeNoiseKeys(), [](auto& s) -> auto& { return s.noise; });
    return table;
  }();
  return keys;
}

void LrfParams::validate(const std::string& where) const {
  world::checkKeyRanges(lrfKeys(), *this, where);
  if (!(range_max > range_min))
    throw std::invalid_argument(fmt::format("{}.range_max: out of range ({:g})", where, range_max));
}

Lrf::Lrf(const LrfParams& params, world::Rng& rng) : params_(params) {
  params_.validate();
  bias_ = drawBias(params_.noise, rng);
  const double increment = params_.fov / (params_.beams - 1);
  for (int i = 0; i < params_.beams; ++i) {
    const double angle = -0.5 * params_.fov + i * increment;
    directions_.emplace_back(std::cos(angle), std::sin(angle), 0.0);
  }
}

std::vector<world::Ray> Lrf::rays(const Eigen::Isometry3d& X_WS) const {
  std::vector<world::Ray> rays(static_cast<std::size_t>(params_.beams));
  const Eigen::Vector3f origin = X_WS.translation().cast<float>();
  const Eigen::Matrix3d R_WS = X_WS.rotation();
  for (int i = 0; i < params_.beams; ++i) {
    world::Ray& ray = rays[static_cast<std::size_t>(i)];
    ray.origin = origin;
    ray.direction = (R_WS * directions_[static_cast<std::size_t>(i)]).cast<float>();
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
