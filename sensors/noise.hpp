// Range noise shared by the range sensors (LRF, sonar), with Gazebo's parameter names.
#pragma once

#include <string>

#include "world/random.hpp"
#include "world/settings.hpp"

namespace ugvmav::sensors {

/// Gaussian range noise, quantisation and dropout. Lengths in m, probabilities in [0, 1].
struct RangeNoise {
  bool enabled = true;     ///< false: ideal ranges
  double mean = 0.0;       ///< m added to every return
  double stddev = 0.01;    ///< m, Gaussian
  double bias_mean = 0.0;  ///< m: the bias is drawn once per sensor from N(bias_mean, bias_stddev)
  double bias_stddev = 0.0;   ///< m (with equal probability added or subtracted, as Gazebo does)
  double quantisation = 0.0;  ///< m; returns are rounded to multiples of it; 0 = off
  double dropout = 0.0;       ///< probability that a return is lost (reported as a miss)
  /// Throws std::invalid_argument naming `where` and the offending value.
  void validate(const std::string& where) const;
};

/// The scene keys of a range noise model (`noise:` of an lrf or sonar section).
const world::KeyTable<RangeNoise>& rangeNoiseKeys();

/// The sensor's bias, drawn once when it is created (0 when noise is off).
double drawBias(const RangeNoise& noise, world::Rng& rng);

/// A noisy return of an ideal range (m): Gaussian plus bias, then quantised. Dropout is the
/// caller's (it decides what a lost return looks like).
double noisyRange(double ideal, const RangeNoise& noise, double bias, world::Rng& rng);

}  // namespace ugvmav::sensors
