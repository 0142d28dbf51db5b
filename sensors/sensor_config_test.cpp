#include "sensors/sensor_config.hpp"

#include <catch2/catch.hpp>

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;

namespace {

const std::string kHead = R"(name: config
world: {size: [6, 4]}
robots:
  - {name: ugv1, type: ugv, pose: [1, 1, 0]}
  - {name: mav1, type: mav, pose: [1, 2, 0], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [3, 1, 0]}
)";

sensors::SensorConfig read(const std::string& section) {
  return sensors::readSensorConfig(world::parseScene(kHead + section, "config.yaml", "."));
}

std::vector<world::SceneDiagnostic> errorsOf(const std::string& section) {
  try {
    read(section);
  } catch (const world::SceneError& error) {
    return error.diagnostics();
  }
  FAIL("accepted");
  return {};
}

}  // namespace

TEST_CASE("without a sensors section every robot gets the defaults") {
  const sensors::SensorConfig config = read("");
  CHECK(config.forRobot("ugv1").lrf.beams == 361);
  CHECK(config.forRobot("mav1").sonar.transducers == 8);
  CHECK(config.per_robot.size() == 3);
  const world::GroundTruthParams truth = sensors::groundTruthParams(config, 0.05);
  CHECK(truth.laser_height == 0.30);
  CHECK(truth.depth_min_range == 0.5);
}

TEST_CASE("per-type sections and per-robot overrides apply, degrees become radians") {
  const sensors::SensorConfig config = read(R"(sensors:
  lrf: {fov_deg: 270, beams: 541, mount_height: 0.25, noise: {stddev: 0.03}}
  sonar: {incidence_limit_deg: 45}
  robots:
    ugv2:
      lrf: {range_max: 5.5, noise: {enabled: false}}
)");
  CHECK(config.forRobot("ugv1").lrf.fov == Approx(1.5 * M_PI));
  CHECK(config.forRobot("ugv1").lrf.beams == 541);
  CHECK(config.forRobot("ugv1").lrf.range_max == 8.0);
  CHECK(config.forRobot("ugv1").lrf.noise.stddev == 0.03);
  CHECK(config.forRobot("ugv2").lrf.range_max == 5.5);
  CHECK(config.forRobot("ugv2").lrf.beams == 541);
  CHECK_FALSE(config.forRobot("ugv2").lrf.noise.enabled);
  CHECK(config.forRobot("ugv1").lrf.noise.enabled);
  CHECK(config.forRobot("mav1").sonar.incidence_limit == Approx(M_PI / 4));
  CHECK(sensors::groundTruthParams(config, 0.05).laser_height == 0.25);
}

TEST_CASE("noise switches off globally") {
  const sensors::SensorConfig config = read("sensors:\n  noise: false\n");
  CHECK_FALSE(config.forRobot("ugv1").lrf.noise.enabled);
  CHECK_FALSE(config.forRobot("mav1").depth.noise_enabled);
  CHECK_FALSE(config.forRobot("mav1").sonar.noise.enabled);
  CHECK_FALSE(config.forRobot("ugv2").marker.noise_enabled);
}

TEST_CASE("bad sensor settings give FILE:LINE: errors, unknown keys first") {
  const auto errors = errorsOf(R"(sensors:
  lrf:
    beams: 1
    range_mx: 4
  depth: {rows: many}
  robots:
    mav1: {lrf: {beams: 10}}
    ugv9: {lrf: {beams: 10}}
)");
  REQUIRE(errors.size() == 5);
  CHECK(
      errors[0].str() ==
      "config.yaml:10: unknown key 'sensors.lrf.range_mx' (did you mean 'sensors.lrf.range_max'?)");
  CHECK(errors[1].str() ==
        "config.yaml:13: unknown key 'sensors.robots.mav1.lrf' (known keys: sonar, depth, "
        "camera_front, camera_down)");
  CHECK(errors[2].str() == "config.yaml:9: sensors.lrf.beams: must lie in [2, 100000] (1)");
  CHECK(errors[3].str() == "config.yaml:11: sensors.depth.rows: must be a number (many)");
  CHECK(errors[4].str() ==
        "config.yaml:14: sensors.robots.ugv9: 'ugv9' is not a robot of this scene");
}

TEST_CASE("sensor settings survive a scene round trip") {
  const world::Scene scene = world::parseScene(
      kHead + "sensors:\n  lrf: {beams: 181, noise: {stddev: 0.02}}\n", "config.yaml", ".");
  const world::Scene again = world::parseScene(world::writeScene(scene), "again.yaml", ".");
  CHECK(again == scene);
  CHECK(sensors::readSensorConfig(again).forRobot("ugv1").lrf.beams == 181);
}

TEST_CASE("camera settings: per type and per robot, checked at their lines") {
  const sensors::SensorConfig config = read(R"(sensors:
  camera_front: {width: 320, height: 240, fov_horizontal_deg: 90, noise: {pixel_stddev: 0}}
  robots:
    ugv2: {kinect: {fx: 500, fy: 500, rate: 5}}
)");
  const sensors::SensorSet& mav = config.forRobot("mav1");
  CHECK(mav.camera_front.width == 320);
  CHECK(mav.camera_front.intrinsics().fovHorizontal() == Approx(M_PI / 2));
  CHECK(mav.camera_front.pixel_stddev == 0.0);
  CHECK(mav.camera(sensors::CameraKind::Down).width == 320);  // the down camera's default
  CHECK(config.forRobot("ugv2").kinect.intrinsics().fx == 500);
  CHECK(config.forRobot("ugv2").kinect.rate == 5);
  CHECK(config.forRobot("ugv1").kinect.rate == 10);
  const auto errors = errorsOf(R"(sensors:
  camera_down: {width: 0}
  robots:
    ugv1: {camera_front: {width: 10}}
)");
  REQUIRE(errors.size() == 2);
  CHECK(errors[0].str() ==
        "config.yaml:10: unknown key 'sensors.robots.ugv1.camera_front' (known keys: lrf, marker, "
        "kinect)");
  CHECK(errors[1].str() == "config.yaml:8: sensors.camera_down.width: must lie in [1, 8192] (0)");
  const auto alone = errorsOf(R"(sensors:
  robots:
    mav1: {camera_front: {fx: 400}}
)");
  REQUIRE(alone.size() == 1);
  CHECK(
      alone[0].str() ==
      "config.yaml:9: sensors.robots.mav1.camera_front.fx: give fx and fy together (fx 400, fy 0)");
}
