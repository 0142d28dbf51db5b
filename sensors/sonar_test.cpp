#include "sensors/sonar.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "sensors/frames.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;

namespace {

// 8 m x 6 m; a 0.75 m desk east of the MAV, a 1.9 m cabinet north of it.
const std::string kRoom = R"(name: sonar_room
world:
  size: [8, 6]
  objects:
    - {type: desk, center: [3.0, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: box, center: [1.0, 3.5], size: [0.6, 0.6], height: 1.9}
robots: [{name: u, type: ugv, pose: [5, 5, 0]}]
)";

sensors::SonarParams quiet() {
  sensors::SonarParams params;
  params.noise.enabled = false;
  return params;
}

}  // namespace

TEST_CASE("sonar at 1.5 m passes over a 0.75 m desk and hits a 1.9 m cabinet") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(),
                                           world::parseScene(kRoom, "room.yaml", "."));
  world::Rng rng(1);
  const sensors::Sonar sonar(quiet(), rng);
  const auto reading = sonar.measure(*caster, sensors::planarPose(1.0, 2.0, 1.5, 0.0), -1, rng);
  REQUIRE(reading.ranges.size() == 8);
  CHECK(reading.ranges[0] == 5.0);  // east: over the desk, the wall is 7 m away
  CHECK(reading.ranges[2] == Approx(1.2).margin(1e-3));  // north: the cabinet's face at y = 3.2
  CHECK(reading.ranges[4] == Approx(1.0).margin(1e-3));  // west wall
  CHECK(reading.ranges[6] == Approx(2.0).margin(1e-3));  // south wall
  // The nearest ray of a 30-degree beam decides: 45 degrees to the south-west corner region.
  CHECK(reading.ranges[5] < 1.5);
  CHECK(reading.angles[2] == Approx(M_PI / 2));
  // A 1.9 m cabinet is hit at any height of the beam; at 0.5 m the same sonar sees the desk.
  const auto low = sonar.measure(*caster, sensors::planarPose(1.0, 2.0, 0.5, 0.0), -1, rng);
  CHECK(low.ranges[0] == Approx(1.2).margin(1e-3));
}

TEST_CASE("sonar angles follow the body's yaw, in the world frame") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(),
                                           world::parseScene(kRoom, "room.yaml", "."));
  world::Rng rng(1);
  const sensors::Sonar sonar(quiet(), rng);
  const auto reading =
      sonar.measure(*caster, sensors::planarPose(1.0, 2.0, 1.5, M_PI / 2), -1, rng);
  CHECK(reading.angles[0] == Approx(M_PI / 2));
  CHECK(reading.ranges[0] == Approx(1.2).margin(1e-3));  // now transducer 0 faces the cabinet
  CHECK(reading.angles[4] == Approx(-M_PI / 2));
}

TEST_CASE("sonar rays striking a surface beyond the incidence limit are lost") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(),
                                           world::parseScene(kRoom, "room.yaml", "."));
  world::Rng rng(1);
  sensors::SonarParams params = quiet();
  params.transducers = 1;
  // 1 m from the south wall, the beam axis 50 degrees off the wall's normal: its rays meet the
  // wall at 35 to 65 degrees of incidence.
  const Eigen::Isometry3d pose =
      sensors::planarPose(4.0, 1.0, 1.5, -M_PI / 2 + 50.0 * M_PI / 180.0);
  const sensors::Sonar wide(params, rng);
  CHECK(wide.measure(*caster, pose, -1, rng).ranges[0] < 5.0);
  params.incidence_limit = 30.0 * M_PI / 180.0;
  const sensors::Sonar strict(params, rng);
  CHECK(strict.measure(*caster, pose, -1, rng).ranges[0] == 5.0);
}

TEST_CASE("sonar noise statistics and a fixed seed") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(),
                                           world::parseScene(kRoom, "room.yaml", "."));
  sensors::SonarParams params;
  params.noise.stddev = 0.05;
  world::Rng rng = world::Rng::stream(3, "m", "sonar");
  const sensors::Sonar sonar(params, rng);
  const Eigen::Isometry3d pose = sensors::planarPose(1.0, 2.0, 1.5, 0.0);
  double sum = 0, sum_squares = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double error = sonar.measure(*caster, pose, -1, rng).ranges[4] - 1.0;
    sum += error, sum_squares += error * error;
  }
  CHECK(sum / n == Approx(0.0).margin(0.005));
  CHECK(std::sqrt(sum_squares / n) == Approx(0.05).epsilon(0.06));
  world::Rng a = world::Rng::stream(3, "m", "sonar"), b = world::Rng::stream(3, "m", "sonar");
  const sensors::Sonar sa(params, a), sb(params, b);
  CHECK(sa.measure(*caster, pose, -1, a).ranges == sb.measure(*caster, pose, -1, b).ranges);
}
