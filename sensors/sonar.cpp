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

void SonarParams::validate(const std::string& where) const {
  auto fail = [&](const char* key, double value) {
    throw std::invalid_argument(where + "." + key + ": out of range (" +
                                fmt::format("{:g}", value) + ")");
  };
  if (transducers < 1 || transducers > 64) fail("transducers", transducers);
  if (!(beam_width > 0.0 && beam_width < M_PI)) fail("beam_width_deg", beam_width * 180.0 / M_PI);
  if (!(beam_height > 0.0 && beam_height < M_PI))
    fail("beam_height_deg", beam_height * 180.0 / M_PI);
  if (fan_horizontal < 1 || fan_horizontal > 100) fail("fan_horizontal", fan_horizontal);
  if (fan_vertical < 1 || fan_vertical > 100) fail("fan_vertical", fan_vertical);
  if (!(range_min >= 0.0)) fail("range_min", range_min);
  if (!(range_max > range_min && std::isfinite(range_max))) fail("range_max", range_max);
  if (!(rate > 0.0 && rate <= 1000.0)) fail("rate", rate);
  if (!(incidence_limit > 0.0 && incidence_limit <= 0.5 * M_PI)) {
    fail("incidence_limit_deg", incidence_limit * 180.0 / M_PI);
  }
  noise.validate(where);
}

Sonar::Sonar(const SonarParams& params, world::Rng& rng) : params_(params) {
  params_.validate();
  bias_ = drawBias(params_.noise, rng);
}

std::vector<world::Ray> Sonar::rays(const Eigen::Isometry3d& X_WS) const {
  std::vector<world::Ray> rays;
  rays.reserve(static_cast<std::size_t>(params_.transducers * params_.fan_horizontal *
                                        params_.fan_vertical));
  const Eigen::Vector3f origin = X_WS.translation().cast<float>();
  for (int k = 0; k < params_.transducers; ++k) {
    const double axis = 2.0 * M_PI * k / params_.transducers;
    for (int h = 0; h < params_.fan_horizontal; ++h) {
      const double yaw = axis + sonarFanOffset(h, params_.fan_horizontal, params_.beam_width);
      for (int v = 0; v < params_.fan_vertical; ++v) {
        const double pitch = sonarFanOffset(v, params_.fan_vertical, params_.beam_height);
        world::Ray ray;
        ray.origin = origin;
        const Eigen::Vector3d direction(std::cos(pitch) * std::cos(yaw),
                                        std::cos(pitch) * std::sin(yaw), std::sin(pitch));
        ray.direction = (X_WS.rotation() * direction).cast<float>();
        ray.range_max = static_cast<float>(params_.range_max);
        rays.push_back(ray);
      }
    }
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
