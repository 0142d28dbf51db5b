#include "world/random.hpp"

#include <catch2/catch.hpp>
#include <cmath>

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
