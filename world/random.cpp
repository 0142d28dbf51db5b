#include "world/random.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ugvmav::world {
namespace {

std::uint64_t splitMix(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t hash = 0xCBF29CE484222325ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001B3ull;
  }
  return hash;
}

std::uint64_t rotateLeft(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

Rng::Rng(std::uint64_t seed) {
  for (std::uint64_t& word : state_) word = splitMix(seed);
}

Rng Rng::stream(std::uint64_t master_seed, std::string_view robot, std::string_view sensor) {
  std::uint64_t mixed = master_seed;
  mixed = splitMix(mixed) ^ fnv1a(robot);
  mixed = splitMix(mixed) ^ rotateLeft(fnv1a(sensor), 17);
  return Rng(splitMix(mixed));
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotateLeft(state_[1] * 5, 7) * 9;
  const std::uint64_t t = state_[1] << 17;
  state_[2] ^= state_[0];
  state_[3] ^= state_[1];
  state_[1] ^= state_[2];
  state_[0] ^= state_[3];
  state_[2] ^= t;
  state_[3] = rotateLeft(state_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

namespace {

// Marsaglia and Tsang's ziggurat for the standard normal (J. Stat. Softw. 5(8), 2000): 256
// layers of equal area under exp(-x^2/2) on x >= 0, the lowest being the strip under the tail
// start plus the tail beyond it.
constexpr int kLayers = 256;
constexpr double kTailStart = 3.6541528853610088;  // r, where the tail begins
constexpr double kLayerArea = 4.92867323399e-3;    // v, every layer's area

// The standard normal's density without its normalisation, exp(-x^2/2).
double unnormalisedDensity(double x) { return std::exp(-0.5 * x * x); }

struct Ziggurat {
  double x[kLayers + 1];        // right edge of layer i (x[0]: the base strip's equivalent width)
  double density[kLayers + 1];  // exp(-x[i]^2/2)
};

const Ziggurat& ziggurat() {
  static const Ziggurat table = [] {
    Ziggurat z{};
    const auto density = unnormalisedDensity;
    z.x[0] = kLayerArea / density(kTailStart);
    z.x[1] = kTailStart;
    for (int i = 1; i < kLayers - 1; ++i)
      z.x[i + 1] = std::sqrt(-2.0 * std::log(kLayerArea / z.x[i] + density(z.x[i])));
    z.x[kLayers] = 0.0;
    for (int i = 0; i <= kLayers; ++i) z.density[i] = density(z.x[i]);
    return z;
  }();
  return table;
}

}  // namespace

double Rng::gaussian() {
  const Ziggurat& z = ziggurat();
  for (;;) {
    // One word gives both the layer (its low 8 bits) and the abscissa (its high 53 bits).
    const std::uint64_t bits = next();
    const int layer = static_cast<int>(bits & 0xFF);
    const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;  // [-1, 1)
    const double x = u * z.x[layer];
    if (std::abs(x) < z.x[layer + 1]) return x;  // inside the layer's part under the curve
    if (layer == 0) {
      // The tail beyond r (Marsaglia 1964).
      double a = 0.0, b = 0.0;
      do {
        a = -std::log(1.0 - uniform()) / kTailStart;
        b = -std::log(1.0 - uniform());
      } while (2.0 * b < a * a);
      return u < 0.0 ? -(kTailStart + a) : kTailStart + a;
    }
    // The wedge between the layer's rectangle and the curve.
    const double height = z.density[layer] + uniform() * (z.density[layer + 1] - z.density[layer]);
    if (height < unnormalisedDensity(x)) return x;
  }
}

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double normalQuantile(double probability) {
  if (!(probability > 0.0 && probability < 1.0)) {
    throw std::invalid_argument("normalQuantile: probability must lie in (0, 1) (got " +
                                std::to_string(probability) + ")");
  }
  // Acklam's coefficients.
  constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                          1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                          6.680131188771972e+01, -1.328068155288572e+01};
  constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                          -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                          3.754408661907416e+00};
  constexpr double kLowBreak = 0.02425;
  double x = 0.0;
  if (probability < kLowBreak) {
    const double q = std::sqrt(-2.0 * std::log(probability));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (probability <= 1.0 - kLowBreak) {
    const double q = probability - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-probability));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // One Halley step on the CDF; the error is taken on the smaller tail so it stays accurate far
  // into either tail.
  const double error = probability < 0.5
                           ? normalCdf(x) - probability
                           : (1.0 - probability) - 0.5 * std::erfc(x / std::sqrt(2.0));
  constexpr double kSqrtTwoPi = 2.506628274631000502415765;
  const double u = error * kSqrtTwoPi * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

}  // namespace ugvmav::world
