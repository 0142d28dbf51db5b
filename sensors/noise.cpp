#include "sensors/noise.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::sensors {

const world::KeyTable<RangeNoise>& rangeNoiseKeys() {
  using K = world::KeyMaker<RangeNoise>;
  using world::Range;
  static const world::KeyTable<RangeNoise> keys = {
      K::flag("enabled", "false: ideal ranges", [](auto& s) -> auto& { return s.enabled; }),
      K::number("mean", Range::any(), "m", "added to every return",
                [](auto& s) -> auto& { return s.mean; }),
      K::number("stddev", Range::atLeast(0), "m", "Gaussian noise of every return",
                [](auto& s) -> auto& { return s.stddev; }),
      K::number("bias_mean", Range::any(), "m",
                "the bias is drawn once per sensor from N(bias_mean, bias_stddev)",
                [](auto& s) -> auto& { return s.bias_mean; }),
      K::number("bias_stddev", Range::atLeast(0), "m",
                "stddev of that draw; the bias is added or subtracted with equal probability "
                "(Gazebo)",
                [](auto& s) -> auto& { return s.bias_stddev; }),
      K::number("quantisation", Range::atLeast(0), "m",
                "returns are rounded to multiples of it (0 = off)",
                [](auto& s) -> auto& { return s.quantisation; }),
      K::number("dropout", Range::closed(0, 1), "", "probability that a return is lost",
                [](auto& s) -> auto& { return s.dropout; }),
  };
  return keys;
}

void RangeNoise::validate(const std::string& where) const {
  world::checkKeyRanges(rangeNoiseKeys(), *this, where + ".noise");
}

double drawBias(const RangeNoise& noise, world::Rng& rng) {
  if (!noise.enabled) return 0.0;
  const double bias = rng.gaussian(noise.bias_mean, noise.bias_stddev);
  return rng.bernoulli(0.5) ? bias : -bias;
}

double noisyRange(double ideal, const RangeNoise& noise, double bias, world::Rng& rng) {
  if (!noise.enabled) return ideal;
  double range = ideal + bias + rng.gaussian(noise.mean, noise.stddev);
  if (noise.quantisation > 0.0) range = std::round(range / noise.quantisation) * noise.quantisation;
  return range;
}

}  // namespace ugvmav::sensors
