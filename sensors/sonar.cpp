#include "sensors/sonar.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "sensors/frames.hpp"

namespace ugvmav::sensors {
namespace {

// Evenly spread offsets across an opening: one ray in the middle, or from -w/2 to +w/2.
}  // namespace

double sonarFanOffset(int index, int count, double opening) {
  return count == 1 ? 0.0 : -0.5 * opening + index * opening / (count - 1);
}

const world::KeyTable<SonarParams>& sonarKeys() {
  using K = world::KeyMaker<SonarParams>;
  using world::Range;
  static const world::KeyTable<SonarParams> keys = [] {
    world::KeyTable<SonarParams> table = {
        K::count("transducers", Range::closed(1, 64),
                 "at k * 360 deg / transducers from the body's forward axis",
                 [](auto& s) -> auto& { return s.transducers; }),
        K::angle("beam_width_deg", Range::open(0, 180), "deg", "horizontal opening of each beam",
                 [](auto& s) -> auto& { return s.beam_width; }),
        K::angle("beam_height_deg", Range::open(0, 180), "deg", "vertical opening of each beam",
                 [](auto& s) -> auto& { return s.beam_height; }),
        K::count("fan_horizontal", Range::closed(1, 100),
                 "rays sampling each beam across its width",
                 [](auto& s) -> auto& { return s.fan_horizontal; }),
        K::count("fan_vertical", Range::closed(1, 100), "rays sampling each beam across its height",
                 [](auto& s) -> auto& { return s.fan_vertical; }),
        K::number("range_min", Range::atLeast(0), "m", "closer echoes read range_min",
                  [](auto& s) -> auto& { return s.range_min; }),
        K::number("range_max", Range::above(0), "m", "no echo reads range_max; above range_min",
                  [](auto& s) -> auto& { return s.range_max; }),
        K::number("rate", Range::openClosed(0, 1000), "Hz", "readings per second",
                  [](auto& s) -> auto& { return s.rate; }),
        K::angle("incidence_limit_deg", Range::openClosed(0, 90), "deg",
                 "a ray meeting a surface at more than this from its normal is lost",
                 [](auto& s) -> auto& { return s.incidence_limit; }),
    };
    world::appendKeys(table, "noise", rangeNoiseKeys(), [](auto& s) -> auto& { return s.noise; });
    return table;
  }();
  return keys;
}

void SonarParams::validate(const std::string& where) const {
  world::checkKeyRanges(sonarKeys(), *this, where);
  if (!(range_max > range_min))
    throw std::invalid_argument(fmt::format("{}.range_max: out of range ({:g})", where, range_max));
}

Sonar::Sonar(const SonarParams& params, world::Rng& rng) : params_(params) {
  params_.validate();
  bias_ = drawBias(params_.noise, rng);
  directions_.reserve(static_cast<std::size_t>(params_.transducers * params_.fan_horizontal *
                                               params_.fan_vertical));
  for (int k = 0; k < params_.transducers; ++k) {
    const double axis = 2.0 * M_PI * k / params_.transducers;
    for (int h = 0; h < params_.fan_horizontal; ++h) {
      const double yaw = axis + sonarFanOffset(h, params_.fan_horizontal, params_.beam_width);
      for (int v = 0; v < params_.fan_vertical; ++v) {
        const double pitch = sonarFanOffset(v, params_.fan_vertical, params_.beam_height);
        directions_.emplace_back(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                                 std::sin(pitch));
      }
    }
  }
}

std::vector<world::Ray> Sonar::rays(const Eigen::Isometry3d& X_WS) const {
  std::vector<world::Ray> rays;
  rays.reserve(directions_.size());
  const Eigen::Vector3f origin = X_WS.translation().cast<float>();
  const Eigen::Matrix3d R_WS = X_WS.rotation();
  for (const Eigen::Vector3d& direction : directions_) {
    world::Ray ray;
    ray.origin = origin;
    ray.direction = (R_WS * direction).cast<float>();
    ray.range_max = static_cast<float>(params_.range_max);
    rays.push_back(ray);
  }
  return rays;
}

SonarReading Sonar::measure(const world::RayCaster& caster, const Eigen::Isometry3d& X_WS,
                            int own_body, world::Rng& rng) const {
  const std::vector<world::Ray> all = rays(X_WS);
  std::vector<world::RayHit> hits;
  caster.cast(all, hits, own_body);
  SonarReading reading;
  reading.range_min = params_.range_min;
  reading.range_max = params_.range_max;
  const int per_transducer = params_.fan_horizontal * params_.fan_vertical;
  const double body_yaw = xyzRollPitchYaw(X_WS)[5];
  const double cos_limit = std::cos(params_.incidence_limit);
  for (int k = 0; k < params_.transducers; ++k) {
    double nearest = -1.0;
    for (int r = 0; r < per_transducer; ++r) {
      const std::size_t i = static_cast<std::size_t>(k * per_transducer + r);
      const world::RayHit& hit = hits[i];
      if (hit.kind == world::HitKind::Miss) continue;
      // Incidence: the normal faces the ray, so cos = -direction . normal.
      if (-all[i].direction.dot(hit.normal) < cos_limit) continue;
      if (nearest < 0.0 || hit.range < nearest) nearest = hit.range;
    }
    double range = params_.range_max;
    if (nearest >= 0.0) {
      range = std::clamp(noisyRange(nearest, params_.noise, bias_, rng), params_.range_min,
                         params_.range_max);
      if (params_.noise.enabled && params_.noise.dropout > 0.0 &&
          rng.bernoulli(params_.noise.dropout)) {
        range = params_.range_max;
      }
    }
    reading.ranges.push_back(range);
    reading.angles.push_back(wrapAngle(body_yaw + 2.0 * M_PI * k / params_.transducers));
  }
  return reading;
}

}  // namespace ugvmav::sensors
