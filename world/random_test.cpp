#include "world/random.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

namespace world = ugvmav::world;

TEST_CASE("a stream depends on its seed and names only") {
  world::Rng a = world::Rng::stream(1, "ugv1", "lrf");
  world::Rng b = world::Rng::stream(1, "ugv1", "lrf");
  world::Rng c = world::Rng::stream(1, "ugv1", "sonar");
  world::Rng d = world::Rng::stream(2, "ugv1", "lrf");
  const std::uint64_t first = a.next();
  CHECK(first == b.next());
  CHECK(first != c.next());
  CHECK(first != d.next());
}

TEST_CASE("uniform and gaussian draws have the right moments") {
  world::Rng rng(42);
  const int n = 200000;
  double sum = 0, sum_squares = 0, uniform_sum = 0;
  for (int i = 0; i < n; ++i) {
    const double g = rng.gaussian(0.5, 2.0);
    sum += g;
    sum_squares += g * g;
    const double u = rng.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    uniform_sum += u;
  }
  const double mean = sum / n;
  CHECK(mean == Approx(0.5).margin(0.02));
  CHECK(std::sqrt(sum_squares / n - mean * mean) == Approx(2.0).epsilon(0.01));
  CHECK(uniform_sum / n == Approx(0.5).margin(0.005));
}

TEST_CASE("gaussian draws follow the normal distribution, tails and centre included") {
  // Kolmogorov-Smirnov distance of 10^6 draws from the normal CDF (the 0.1 % critical value is
  // 1.95 / sqrt(n)), and the frequencies of the ziggurat's special regions: the top layer
  // (|x| < 0.215), the tail (|x| > 3.654) and far out (|x| > 4.5).
  world::Rng rng(7);
  const int n = 1000000;
  std::vector<double> draws(n);
  for (double& draw : draws) draw = rng.gaussian();
  std::sort(draws.begin(), draws.end());
  double distance = 0.0;
  for (int i = 0; i < n; ++i) {
    const double cdf = world::normalCdf(draws[static_cast<std::size_t>(i)]);
    distance = std::max(
        {distance, cdf - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - cdf});
  }
  CHECK(distance < 1.95 / std::sqrt(static_cast<double>(n)));
  auto fractionBeyond = [&](double limit) {
    return static_cast<double>(std::count_if(draws.begin(), draws.end(),
                                             [&](double x) { return std::abs(x) > limit; })) /
           n;
  };
  auto twoSided = [](double limit) { return std::erfc(limit / std::sqrt(2.0)); };
  // Binomial standard errors: 4.5 sigma of slack each.
  for (const double limit : {0.215, 1.0, 3.654, 4.5}) {
    const double p = twoSided(limit);
    INFO("|x| > " << limit);
    CHECK(std::abs(fractionBeyond(limit) - p) < 4.5 * std::sqrt(p * (1 - p) / n) + 1e-6);
  }
  // A chi-square test of |x| in bins 0.05 wide up to 4 and one beyond (81 degrees of freedom;
  // 0.1 % critical value 124.8): a ziggurat's wrong wedge shows as excess just inside each
  // layer's edge.
  {
    constexpr int kBins = 80;
    std::vector<double> observed(kBins + 1, 0.0);
    for (const double draw : draws)
      observed[std::min<std::size_t>(kBins, static_cast<std::size_t>(std::abs(draw) / 0.05))] += 1;
    double chi_square = 0.0;
    for (int bin = 0; bin <= kBins; ++bin) {
      const double expected =
          n * (twoSided(0.05 * bin) - (bin < kBins ? twoSided(0.05 * (bin + 1)) : 0.0));
      const double difference = observed[static_cast<std::size_t>(bin)] - expected;
      chi_square += difference * difference / expected;
    }
    CHECK(chi_square < 124.8);
  }
  CHECK(draws.front() < -4.0);
  CHECK(draws.back() > 4.0);
}
