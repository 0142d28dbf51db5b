// Seeded random streams. No global RNG: each sensor and agent owns a stream derived from the
// scene's master seed and its own names, so adding one stream never changes another.
#pragma once

#include <cstdint>
#include <string_view>

namespace ugvmav::world {

/// A random stream (SplitMix64 seeding, xoshiro256** generator). Same seed, same sequence, on
/// every platform: the distributions below are computed here, not by the standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  /// The stream of (master seed, robot name, sensor name).
  static Rng stream(std::uint64_t master_seed, std::string_view robot, std::string_view sensor);

  std::uint64_t next();
  /// Uniform in [0, 1).
  double uniform();
  /// Standard normal (Marsaglia and Tsang's ziggurat: one draw of the stream, and no libm call,
  /// for about 99 % of values).
  double gaussian();
  /// Normal with this mean and standard deviation.
  double gaussian(double mean, double stddev) { return mean + stddev * gaussian(); }
  /// True with probability p.
  bool bernoulli(double p) { return uniform() < p; }

 private:
  std::uint64_t state_[4];
};

/// Standard normal cumulative distribution function at x.
double normalCdf(double x);

/// Standard normal quantile (inverse CDF) of a probability in (0, 1): Acklam's rational
/// approximation refined by one Halley step, accurate to about 1e-15 relative. Throws
/// std::invalid_argument outside (0, 1).
double normalQuantile(double probability);

}  // namespace ugvmav::world
