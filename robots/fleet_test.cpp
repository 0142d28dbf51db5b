#include "robots/fleet.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <map>

// GCC 12 reports a dangling pointer to a compiler temporary in Setup's constructor once it is
// inlined into a test that makes two of them (a known false positive of -Wdangling-pointer
// with initializer lists).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wdangling-pointer"
#endif

namespace world = ugvmav::world;
namespace robots = ugvmav::robots;
namespace sensors = ugvmav::sensors;

namespace {

world::Scene office() {
  return world::loadScene(std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes/office_1.yaml");
}

// A pose at a position (world, m) with a yaw (rad).
Eigen::Isometry3d placed(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(position);
  pose.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}

struct Setup {
  world::Scene scene = office();
  sensors::SensorConfig config = sensors::readSensorConfig(scene);
  world::World world{scene};
  robots::Fleet fleet{world, config, world::defaultRayCasterBackend()};
};

}  // namespace

TEST_CASE("the fleet makes an agent of every robot with its partner and sensors") {
  Setup setup;
  REQUIRE(setup.fleet.agents().size() == 6);
  const int ugv1 = setup.fleet.find("ugv1"), mav1 = setup.fleet.find("mav1");
  CHECK(setup.fleet.agents()[ugv1]->state().partner == mav1);
  CHECK(setup.fleet.agents()[mav1]->state().partner == ugv1);
  CHECK(setup.fleet.agents()[mav1]->state().role == robots::MavRole::Passive);
  CHECK(setup.fleet.agents()[ugv1]->kind() == robots::RobotKind::Ugv);
  CHECK(setup.fleet.agents()[ugv1]->lrf().params().rate == Approx(10.0));
  CHECK(setup.fleet.agents()[mav1]->kind() == robots::RobotKind::Mav);
  CHECK(setup.fleet.agents()[mav1]->depth().params().rate_passive == Approx(2.0));
}

TEST_CASE("an agent's spec is what the scene says, and asking for the other kind's part throws") {
  Setup setup;
  const int ugv1 = setup.fleet.find("ugv1"), mav1 = setup.fleet.find("mav1");
  const robots::Agent& ugv = *setup.fleet.agents()[ugv1];
  const robots::Agent& mav = *setup.fleet.agents()[mav1];
  const world::RobotSpec& scene_mav = *setup.scene.findRobot("mav1");
  CHECK(mav.name() == "mav1");
  CHECK(mav.spec().partner == scene_mav.partner);
  CHECK(mav.spec().start == scene_mav.position);
  CHECK(mav.spec().robot_index == mav1);
  CHECK(ugv.spec().partner.empty());
  // The bodies' dimensions are the world's, the ones the scene checked the starts with.
  CHECK(ugv.spec().dimensions.radius == world::defaultFootprintRadius(world::RobotType::Ugv));
  CHECK(mav.spec().dimensions.height == world::defaultBodyHeight(world::RobotType::Mav));
  CHECK(ugv.ugvBody().dimensions().mass == world::kUgvDimensions.mass);
  CHECK(mav.mavBody().dimensions().mass == world::kMavDimensions.mass);
  const std::vector<world::RobotBody> bodies = setup.fleet.robotBodies();
  CHECK(bodies[static_cast<std::size_t>(ugv1)].radius == world::kUgvDimensions.radius);
  CHECK(bodies[static_cast<std::size_t>(mav1)].z_max -
            bodies[static_cast<std::size_t>(mav1)].z_min ==
        Approx(world::kMavDimensions.height));
  CHECK_THROWS_AS(ugv.mavBody(), std::logic_error);
  CHECK_THROWS_WITH(ugv.estimate(), Catch::Contains("ugv1 has no pose estimate"));
  CHECK_THROWS_AS(mav.follower(), std::logic_error);
  CHECK_THROWS_AS(mav.lrf(), std::logic_error);
  CHECK_THROWS_AS(setup.fleet.clearFlightPath(ugv1), std::invalid_argument);
  CHECK_THROWS_AS(setup.fleet.driveTo(mav1, {}), std::invalid_argument);
}

TEST_CASE("sensor sample times are exact multiples of their periods") {
  Setup setup;
  std::map<std::pair<int, std::size_t>, std::vector<double>> stamps;
  setup.fleet.onMeasurement([&](const robots::Measurement& m) {
    stamps[{m.agent, m.data.index()}].push_back(m.stamp);
  });
  setup.fleet.run(2.0);
  const int ugv1 = setup.fleet.find("ugv1"), mav1 = setup.fleet.find("mav1");
  const auto& lrf = stamps[{ugv1, 0}];
  REQUIRE(lrf.size() == 20);  // 10 Hz for 2 s
  for (std::size_t k = 0; k < lrf.size(); ++k) CHECK(lrf[k] == static_cast<double>(k + 1) / 10.0);
  const auto& depth = stamps[{mav1, 3}];
  REQUIRE(depth.size() == 4);  // passive: 2 Hz
  for (std::size_t k = 0; k < depth.size(); ++k)
    CHECK(depth[k] == static_cast<double>(k + 1) / 2.0);
  CHECK(stamps[{mav1, 2}].size() == 20);      // sonar 10 Hz
  CHECK(stamps[{ugv1, 1}].size() == 20 * 3);  // marker: every MAV each time
}

TEST_CASE("a passive MAV follows its moving partner through a doorway without collision") {
  Setup setup;
  const int ugv3 = setup.fleet.find("ugv3"), mav3 = setup.fleet.find("mav3");
  // ugv3 turns south through the door at x 3.0-4.2 into the open-plan office.
  setup.fleet.driveTo(ugv3, {{3.4, 6.7}, {3.6, 6.9}, {3.6, 2.5}});
  setup.fleet.run(25.0);
  const auto& ugv = *setup.fleet.agents()[ugv3];
  const auto& mav = *setup.fleet.agents()[mav3];
  CHECK(ugv.follower().status() == robots::FollowStatus::Arrived);
  CHECK(mav.state().collisions == 0);
  CHECK(ugv.state().collisions == 0);
  const Eigen::Vector3d position = mav.pose().translation();
  CHECK(position.y() < 5.9);  // through the door
  CHECK(position.z() == Approx(1.5).margin(0.1));
  CHECK((position.head<2>() - ugv.ugvBody().position()).norm() == Approx(0.8).margin(0.25));
  CHECK(mav.state().flight_time > 20.0);
  CHECK(setup.fleet.collisions().empty());
}

TEST_CASE("role changes happen on command, are recorded, and a UGV takes one passive MAV") {
  Setup setup;
  const int mav1 = setup.fleet.find("mav1"), ugv2 = setup.fleet.find("ugv2"),
            ugv1 = setup.fleet.find("ugv1");
  setup.fleet.run(3.0);
  // Above the other MAVs, which hover at 1.5 m where they took off.
  setup.fleet.flyTo(mav1, {{1.0, 7.4, 2.0}, {6.0, 7.0, 2.0}});
  CHECK(setup.fleet.agents()[mav1]->state().role == robots::MavRole::Active);
  CHECK(setup.fleet.agents()[ugv1]->state().partner == -1);
  setup.fleet.run(10.0);
  CHECK((setup.fleet.agents()[mav1]->pose().translation() - Eigen::Vector3d(6.0, 7.0, 2.0)).norm() <
        0.2);
  CHECK(setup.fleet.collisions().empty());
  CHECK_THROWS_WITH(setup.fleet.joinPartner(mav1, ugv2),
                    Catch::Contains("already followed by mav2"));
  setup.fleet.joinPartner(mav1, ugv1);
  REQUIRE(setup.fleet.transitions().size() == 2);
  CHECK(setup.fleet.transitions()[0].time == Approx(3.0));
  CHECK(setup.fleet.transitions()[0].to == robots::MavRole::Active);
  CHECK(setup.fleet.transitions()[1].partner == "ugv1");
  CHECK(setup.fleet.agents()[mav1]->state().role == robots::MavRole::Passive);
  // Sent back to it on a path: the approach is set, counted, and no role changes.
  setup.fleet.rejoinPartner(mav1, {{5.0, 7.0, 2.0}});
  CHECK(setup.fleet.agents()[mav1]->state().rejoins == 1);
  CHECK(setup.fleet.agents()[mav1]->state().flight_path.size() == 1);
  CHECK(setup.fleet.transitions().size() == 2);
  CHECK_THROWS_WITH(setup.fleet.rejoinPartner(ugv1, {}), Catch::Contains("not a passive MAV"));
  setup.fleet.flyTo(mav1, {{6.0, 7.0, 2.0}});
  CHECK_THROWS_WITH(setup.fleet.rejoinPartner(mav1, {}), Catch::Contains("not a passive MAV"));
}

TEST_CASE("the same scene and commands give the same trajectories") {
  Setup a, b;
  for (Setup* setup : {&a, &b}) {
    setup->fleet.driveTo(setup->fleet.find("ugv3"), {{3.4, 6.7}, {8.0, 7.0}});
    setup->fleet.run(6.0);
  }
  for (std::size_t i = 0; i < a.fleet.agents().size(); ++i) {
    CHECK(a.fleet.agents()[i]->pose().matrix() == b.fleet.agents()[i]->pose().matrix());
    CHECK(a.fleet.agents()[i]->state().distance.total() ==
          b.fleet.agents()[i]->state().distance.total());
  }
}

TEST_CASE("two UGVs crossing in a doorway both get through, the second yielding") {
  const world::Scene scene = world::parseScene(R"(name: doorway
world:
  size: [5, 6]
  walls:
    - [[0.0, 3.0], [1.5, 3.0]]
    - [[2.7, 3.0], [5.0, 3.0]]
robots:
  - {name: a, type: ugv, pose: [1.5, 1.0, 90]}
  - {name: b, type: ugv, pose: [3.4, 5.2, -120]}
)",
                                               "doorway.yaml", ".");
  const sensors::SensorConfig config = sensors::readSensorConfig(scene);
  world::World world(scene);
  robots::Fleet fleet(world, config, world::defaultRayCasterBackend());
  fleet.driveTo(0, {{1.5, 1.0}, {2.0, 2.4}, {2.0, 3.6}, {1.0, 5.0}});
  fleet.driveTo(1, {{3.4, 5.2}, {2.2, 3.6}, {2.2, 2.4}, {3.4, 1.0}});
  fleet.run(40.0);
  const auto& a = *fleet.agents()[0];
  const auto& b = *fleet.agents()[1];
  CHECK(a.follower().status() == robots::FollowStatus::Arrived);
  CHECK(b.follower().status() == robots::FollowStatus::Arrived);
  CHECK(fleet.collisions().empty());
  CHECK(a.state().waited == 0.0);  // the first has priority
  CHECK(b.state().waited > 1.0);   // the second waited for it
}

TEST_CASE("two MAVs head-on in a corridor both get through, the second making room") {
  const world::Scene scene = world::parseScene(R"(name: corridor
world: {size: [10, 3]}
robots:
  - {name: u, type: ugv, pose: [0.6, 0.5, 0]}
  - {name: a, type: mav, pose: [1.5, 1.5, 0], partner: u}
  - {name: v, type: ugv, pose: [9.4, 2.5, 180]}
  - {name: b, type: mav, pose: [8.5, 1.5, 180], partner: v}
)",
                                               "corridor.yaml", ".");
  const sensors::SensorConfig config = sensors::readSensorConfig(scene);
  world::World world(scene);
  robots::Fleet fleet(world, config, world::defaultRayCasterBackend());
  const Eigen::Vector3d a_goal(8.5, 1.5, 1.5), b_goal(1.5, 1.5, 1.5);
  const int a_index = fleet.find("a"), b_index = fleet.find("b");
  fleet.flyTo(a_index, {{1.5, 1.5, 1.5}, a_goal});
  fleet.flyTo(b_index, {{8.5, 1.5, 1.5}, b_goal});
  fleet.run(40.0);
  const auto& a = *fleet.agents()[static_cast<std::size_t>(a_index)];
  const auto& b = *fleet.agents()[static_cast<std::size_t>(b_index)];
  // Without making room, b held in a's way and a's safety layer stopped it short of b: neither
  // got through (a's flight ended stuck, and b's after it).
  CHECK((a.pose().translation() - a_goal).norm() < 0.3);
  CHECK((b.pose().translation() - b_goal).norm() < 0.3);
  CHECK(fleet.collisions().empty());
  CHECK(a.state().waited == 0.0);  // the first has priority
  CHECK(b.state().waited > 0.0);   // the second gave way
}

TEST_CASE("a robot that waits past the limit reports stuck instead of deadlocking") {
  const world::Scene scene = world::parseScene(R"(name: blocked
world: {size: [6, 3]}
robots:
  - {name: a, type: ugv, pose: [3.0, 1.5, 180]}
  - {name: b, type: ugv, pose: [1.0, 1.5, 0]}
)",
                                               "blocked.yaml", ".");
  const sensors::SensorConfig config = sensors::readSensorConfig(scene);
  world::World world(scene);
  robots::FleetParams params;
  params.wait_limit = 3.0;
  robots::Fleet fleet(world, config, world::defaultRayCasterBackend(), params);
  // a keeps driving to and fro in front of b; b waits for it, then gives up.
  fleet.driveTo(
      0, {{3.0, 1.5}, {2.4, 1.5}, {3.6, 1.5}, {2.4, 1.5}, {3.6, 1.5}, {2.4, 1.5}, {3.6, 1.5}});
  fleet.driveTo(1, {{1.0, 1.5}, {5.0, 1.5}});
  fleet.run(8.0);
  CHECK(fleet.agents()[1]->follower().status() == robots::FollowStatus::Stuck);
  CHECK(fleet.agents()[1]->state().waited == Approx(3.0).margin(0.1));
  CHECK(fleet.collisions().empty());
}

TEST_CASE("a MAV's pose estimate drifts out of sight of the UGVs and is fixed on its return") {
  Setup setup;
  const int mav1 = setup.fleet.find("mav1");
  const auto& mav = *setup.fleet.agents()[mav1];
  auto error = [&]() {
    return (mav.estimate().pose().translation() - mav.pose().translation()).norm();
  };
  setup.fleet.run(3.0);  // passive beside ugv1, seen: fixed again and again
  CHECK(mav.state().marker_fixes > 10);
  CHECK(error() < 0.1);
  // Out along the corridor above the other MAVs, far beyond the trackers' 1.8 m, and back.
  setup.fleet.flyTo(mav1, {{1.0, 7.4, 2.0}, {18.0, 7.0, 2.0}, {18.0, 7.0, 1.5}});
  setup.fleet.run(25.0);
  const int fixes_away = mav.state().marker_fixes;
  const double error_away = error();
  CHECK(mav.estimate().distanceSinceFix() > 10.0);
  CHECK(error_away > 0.05);
  setup.fleet.flyTo(mav1, {{18.0, 7.0, 2.0}, {1.0, 7.4, 2.0}, {1.0, 7.4, 1.5}});
  setup.fleet.run(30.0);
  CHECK(mav.state().marker_fixes > fixes_away);
  CHECK(error() < error_away);
  CHECK(error() < 0.1);
  CHECK(setup.fleet.collisions().empty());
}

TEST_CASE(
    "with the vision marker tracker, MAVs are fixed from rendered Kinect frames in sight only",
    "[vision]") {
  world::Scene scene = office();
  sensors::SensorConfig config = sensors::readSensorConfig(scene);
  // ugv1 only (each of its frames costs a render); the others' trackers see nothing, so every
  // fix comes from ugv1's frames.
  config.per_robot.at("ugv1").marker.model = sensors::MarkerModel::Vision;
  // (Its geometric model would see nothing at a 1° normal limit; the vision tracker has none.)
  config.per_robot.at("ugv1").marker.normal_limit = M_PI / 180;
  for (const char* other : {"ugv2", "ugv3"}) config.per_robot.at(other).marker.range_max = 0.51;
  world::World world{scene};
  robots::Fleet fleet{world, config, world::defaultRayCasterBackend()};
  const int mav1 = fleet.find("mav1");
  const auto& mav = *fleet.agents()[mav1];
  auto error = [&]() {
    return (mav.estimate().pose().translation() - mav.pose().translation()).norm();
  };
  fleet.run(3.0);  // passive beside ugv1: its marker read in ugv1's frames
  CHECK(mav.state().marker_fixes > 10);
  CHECK(fleet.agents()[fleet.find("ugv1")]->spec().sensors.marker.model ==
        sensors::MarkerModel::Vision);
  CHECK(error() < 0.1);
  // Far along the corridor, out of every UGV's range: no frame shows it, no fix.
  fleet.flyTo(mav1, {{1.0, 7.4, 2.0}, {18.0, 7.0, 2.0}, {18.0, 7.0, 1.5}});
  fleet.run(22.0);
  const int fixes_away = mav.state().marker_fixes;
  fleet.run(3.0);
  CHECK(mav.state().marker_fixes == fixes_away);
  CHECK(mav.estimate().distanceSinceFix() > 10.0);
  CHECK(fleet.collisions().empty());
}

TEST_CASE(
    "a real UGV measures nothing itself, stands where it is placed, and its data reach the "
    "observers") {
  Setup setup;
  const int ugv1 = setup.fleet.find("ugv1"), ugv2 = setup.fleet.find("ugv2");
  const int mav1 = setup.fleet.find("mav1");
  CHECK_THROWS_AS(
      setup.fleet.placeReal(static_cast<std::size_t>(ugv1), placed({1.0, 1.0, 0.0}, 0.0)),
      std::logic_error);
  setup.fleet.makeReal(static_cast<std::size_t>(ugv1));
  CHECK(setup.fleet.isReal(static_cast<std::size_t>(ugv1)));
  CHECK_THROWS_AS(setup.fleet.driveExternally(static_cast<std::size_t>(ugv1)),
                  std::invalid_argument);
  std::map<int, int> scans;  // per agent
  std::vector<robots::Measurement> seen;
  setup.fleet.onMeasurement([&](const robots::Measurement& measurement) {
    if (std::holds_alternative<sensors::LaserScan>(measurement.data)) ++scans[measurement.agent];
    seen.push_back(measurement);
  });
  const Eigen::Vector2d start = setup.fleet.agents()[ugv1]->ugvBody().position();
  const Eigen::Vector2d moved = start + Eigen::Vector2d(0.3, 0.1);
  setup.fleet.placeReal(static_cast<std::size_t>(ugv1), placed({moved.x(), moved.y(), 0.0}, 0.5));
  setup.fleet.run(1.0);
  CHECK(scans[ugv1] == 0);
  CHECK(scans[ugv2] >= 9);
  // It stays where it was put, at rest (no controller drives it).
  CHECK((setup.fleet.agents()[ugv1]->ugvBody().position() - moved).norm() < 1e-3);
  CHECK(setup.fleet.agents()[ugv1]->ugvBody().yaw() == Approx(0.5).margin(1e-3));
  robots::Measurement measurement;
  measurement.stamp = setup.fleet.time();
  measurement.agent = ugv1;
  measurement.data = sensors::LaserScan{};
  measurement.body_pose = Eigen::Isometry3d::Identity();
  setup.fleet.publishReal(measurement);
  CHECK(scans[ugv1] == 1);
  CHECK(seen.back().body_pose.has_value());
  measurement.agent = ugv2;
  CHECK_THROWS_AS(setup.fleet.publishReal(measurement), std::logic_error);
  // Its marker detection of mav1 (the first MAV: id 0) fixes mav1's estimate by Eq. 12.
  const robots::Agent& mav = *setup.fleet.agents()[static_cast<std::size_t>(mav1)];
  const int fixes = mav.state().marker_fixes;
  sensors::MarkerDetection detection;
  detection.visible = detection.detected = true;
  detection.id = 0;
  detection.camera_pose = setup.fleet.agents()[ugv1]->pose();
  detection.position = Eigen::Vector3d(1.0, 0.5, 1.2);
  measurement.agent = ugv1;
  measurement.data = detection;
  setup.fleet.publishReal(measurement);
  CHECK(mav.state().marker_fixes == fixes + 1);
  const Eigen::Vector3d fixed =
      robots::bodyPoseFromMarker(detection, mav.spec().dimensions.height).translation();
  CHECK((mav.estimate().pose().translation().head<2>() - fixed.head<2>()).norm() < 1e-9);
}

TEST_CASE(
    "a real MAV measures nothing itself, hovers where it is placed with its estimate there, and "
    "only a real UGV's detection fixes it") {
  Setup setup;
  const std::size_t ugv1 = static_cast<std::size_t>(setup.fleet.find("ugv1"));
  const std::size_t mav1 = static_cast<std::size_t>(setup.fleet.find("mav1"));
  std::map<int, int> sonar;  // readings per agent
  setup.fleet.onMeasurement([&](const robots::Measurement& measurement) {
    if (std::holds_alternative<sensors::SonarReading>(measurement.data)) ++sonar[measurement.agent];
  });
  setup.fleet.makeReal(mav1);
  CHECK(setup.fleet.isReal(mav1));
  const robots::Agent& mav = *setup.fleet.agents()[mav1];
  const Eigen::Vector3d start = mav.pose().translation();
  const Eigen::Isometry3d up = placed(start + Eigen::Vector3d(0.4, -0.2, 1.0), 0.7);
  setup.fleet.placeReal(mav1, up);
  setup.fleet.run(1.0);
  CHECK(sonar[static_cast<int>(mav1)] == 0);
  CHECK(sonar[setup.fleet.find("mav2")] >= 9);
  // It holds the pose it was put at (its controller hovers there), level, with its estimate there.
  CHECK((mav.pose().translation() - up.translation()).norm() < 0.02);
  CHECK(world::yawOf(mav.pose()) == Approx(0.7).margin(1e-2));
  CHECK((mav.estimate().pose().translation() - up.translation()).norm() < 1e-9);
  CHECK(mav.estimate().distanceSinceFix() == Approx((up.translation() - start).norm()));
  // Passive: it is to fly to the point behind its UGV; with a flight path, to the path's end.
  REQUIRE(setup.fleet.flightGoal(mav1).has_value());
  CHECK_THROWS_AS(setup.fleet.flightGoal(ugv1), std::logic_error);
  const Eigen::Vector3d target = up.translation() + Eigen::Vector3d(1.0, 0.0, 0.0);
  setup.fleet.flyTo(static_cast<int>(mav1), {target});
  CHECK((*setup.fleet.flightGoal(mav1) - target).norm() < 1e-12);
  setup.fleet.run(0.5);
  CHECK((mav.pose().translation() - up.translation()).norm() < 0.02);  // it is not flown here
  // The simulated UGV next to it sees its marker, but does not fix it.
  const int fixes = mav.state().marker_fixes;
  setup.fleet.run(2.0);
  CHECK(mav.state().marker_fixes == fixes);
  // A real UGV's detection does: the estimate moves to the pose measured.
  setup.fleet.makeReal(ugv1);
  sensors::MarkerDetection detection;
  detection.visible = detection.detected = true;
  detection.id = 0;  // mav1: the first MAV
  detection.camera_pose = setup.fleet.agents()[ugv1]->pose();
  detection.position = Eigen::Vector3d(0.5, 0.2, 1.1);
  robots::Measurement measurement;
  measurement.stamp = setup.fleet.time();
  measurement.agent = static_cast<int>(ugv1);
  measurement.data = detection;
  measurement.body_pose = setup.fleet.agents()[ugv1]->pose();
  setup.fleet.publishReal(measurement);
  CHECK(mav.state().marker_fixes == fixes + 1);
  const Eigen::Vector3d fixed =
      robots::bodyPoseFromMarker(detection, mav.spec().dimensions.height).translation();
  CHECK((mav.estimate().pose().translation().head<2>() - fixed.head<2>()).norm() < 1e-9);
  CHECK(mav.estimate().distanceSinceFix() == 0.0);
}

TEST_CASE("an externally driven UGV follows the commands it is given") {
  Setup setup;
  const int ugv1 = setup.fleet.find("ugv1");
  CHECK_THROWS_AS(setup.fleet.commandExternal(static_cast<std::size_t>(ugv1), {0.0, 0.5}),
                  std::logic_error);
  setup.fleet.driveExternally(static_cast<std::size_t>(ugv1));
  CHECK_THROWS_AS(setup.fleet.makeReal(static_cast<std::size_t>(ugv1)), std::invalid_argument);
  const double yaw = setup.fleet.agents()[ugv1]->ugvBody().yaw();
  setup.fleet.run(0.5);  // no command yet: it stands
  CHECK(setup.fleet.agents()[ugv1]->ugvBody().yaw() == Approx(yaw).margin(1e-3));
  setup.fleet.commandExternal(static_cast<std::size_t>(ugv1), {0.0, 0.5});  // turn on the spot
  setup.fleet.run(2.0);
  CHECK(std::remainder(setup.fleet.agents()[ugv1]->ugvBody().yaw() - yaw, 2.0 * M_PI) > 0.6);
}

TEST_CASE("an externally driven MAV climbs, flies and turns as it is asked, within its limits") {
  Setup setup;
  const int mav1 = setup.fleet.find("mav1"), ugv1 = setup.fleet.find("ugv1");
  setup.fleet.driveExternally(static_cast<std::size_t>(mav1));
  CHECK_THROWS_AS(setup.fleet.commandFlight(static_cast<std::size_t>(ugv1), {}), std::logic_error);
  CHECK_THROWS_AS(setup.fleet.commandExternal(static_cast<std::size_t>(mav1), {}),
                  std::logic_error);
  const robots::Agent& mav = *setup.fleet.agents()[static_cast<std::size_t>(mav1)];
  const Eigen::Vector3d start = mav.pose().translation();
  setup.fleet.run(1.0);  // nothing asked yet: it stays landed (a passive MAV would take off)
  CHECK((mav.pose().translation() - start).norm() < 0.02);
  robots::FlightCommand climb;
  climb.velocity = Eigen::Vector3d(0.0, 0.0, 5.0);  // clamped to its vertical limit
  setup.fleet.commandFlight(static_cast<std::size_t>(mav1), climb);
  setup.fleet.run(1.0);
  const double climbed = mav.pose().translation().z() - start.z();
  CHECK(climbed > 0.3);
  CHECK(climbed < mav.mavBody().params().max_vertical_speed * 1.0 + 0.05);
  robots::FlightCommand turn;
  turn.yaw_rate = 0.5;
  setup.fleet.commandFlight(static_cast<std::size_t>(mav1), turn);
  const double yaw = world::yawOf(mav.pose());
  setup.fleet.run(2.0);
  CHECK(std::remainder(world::yawOf(mav.pose()) - yaw, 2.0 * M_PI) > 0.6);
  // It stops climbing (overshooting by its vertical momentum) and holds its height.
  CHECK(std::abs(mav.pose().translation().z() - start.z() - climbed) < 0.3);
}

TEST_CASE("a passive MAV takes its UGV's way back and does not fly on into where the UGV turned") {
  Setup setup;
  const int ugv3 = setup.fleet.find("ugv3"), mav3 = setup.fleet.find("mav3");
  // ugv3 goes through the door at x 3.0-4.2 into the open-plan office, down to y 2.0, turns and
  // drives back the way it came: its trail passes the trailing MAV on the way back.
  setup.fleet.driveTo(ugv3, {{3.4, 6.7}, {3.6, 6.9}, {3.6, 2.0}});
  const auto& ugv = *setup.fleet.agents()[ugv3];
  const auto& mav = *setup.fleet.agents()[mav3];
  setup.fleet.run(25.0);
  REQUIRE(ugv.follower().status() == robots::FollowStatus::Arrived);
  setup.fleet.driveTo(ugv3, {{3.6, 2.0}, {3.6, 4.5}});
  // Once the UGV on its way back has passed the MAV, the MAV flies no further towards the turn.
  double passed_at = -1.0, lowest_after = 1e9;
  for (int k = 0; k < 300 && ugv.follower().status() != robots::FollowStatus::Arrived; ++k) {
    setup.fleet.run(0.1);
    const double mav_y = mav.pose().translation().y();
    if (passed_at < 0.0 && ugv.ugvBody().position().y() > mav_y) passed_at = mav_y;
    if (passed_at >= 0.0) lowest_after = std::min(lowest_after, mav_y);
  }
  CHECK(ugv.follower().status() == robots::FollowStatus::Arrived);
  REQUIRE(passed_at > 2.1);
  CHECK(lowest_after > passed_at - 0.1);
  CHECK(mav.state().collisions == 0);
  setup.fleet.run(8.0);
  // It trails its UGV again on the way back.
  CHECK((mav.pose().translation().head<2>() - ugv.ugvBody().position()).norm() < 1.3);
}
