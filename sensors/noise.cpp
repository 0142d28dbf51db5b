#include "sensors/noise.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::sensors {

void RangeNoise::validate(const std::string& where) const {
  auto check = [&](bool ok, const char* name, double value) {
    if (!ok)
      throw std::invalid_argument(where + ".noise." + name + ": out of range (" +
                                  fmt::format("{:g}", value) + ")");
  };
  check(std::isfinite(mean), "mean", mean);
  check(std::isfinite(stddev) && stddev >= 0.0, "stddev", stddev);
  check(std::isfinite(bias_mean), "bias_mean", bias_mean);
  check(std::isfinite(bias_stddev) && bias_stddev >= 0.0, "bias_stddev", bias_stddev);
  check(std::isfinite(quantisation) && quantisation >= 0.0, "quantisation", quantisation);
  check(dropout >= 0.0 && dropout <= 1.0, "dropout", dropout);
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
