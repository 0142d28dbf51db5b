#include "robots/pose_estimate.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "sensors/frames.hpp"
#include "world/scene.hpp"

namespace world = ugvmav::world;
namespace robots = ugvmav::robots;
namespace sensors = ugvmav::sensors;

namespace {

// Flies 40 m straight at 1.5 m in 1 cm steps; the error after every 10 m.
std::vector<double> errorsAlongFlight(robots::MavPoseEstimate& estimate, Eigen::Isometry3d& pose) {
  std::vector<double> errors;
  for (int metre = 1; metre <= 40; ++metre) {
    for (int step = 0; step < 100; ++step) {
      pose.translation().x() += 0.01;
      estimate.update(pose);
    }
    if (metre % 10 == 0)
      errors.push_back((estimate.pose().translation() - pose.translation()).norm());
  }
  return errors;
}

}  // namespace

TEST_CASE("the MAV pose error grows without marker fixes and drops after one") {
  // Averaged over seeds: a random walk grows like the square root of the distance, the scale
  // error makes it grow faster.
  std::vector<double> mean(4, 0.0);
  const int seeds = 40;
  double after_fix = 0.0;
  for (int seed = 0; seed < seeds; ++seed) {
    Eigen::Isometry3d pose = sensors::planarPose(0, 0, 1.5, 0);
    robots::MavPoseEstimate estimate(robots::DriftParams{}, pose,
                                     world::Rng(static_cast<std::uint64_t>(seed)));
    const auto errors = errorsAlongFlight(estimate, pose);
    for (int i = 0; i < 4; ++i)
      mean[static_cast<std::size_t>(i)] += errors[static_cast<std::size_t>(i)] / seeds;
    CHECK(estimate.distanceSinceFix() == Approx(40.0).margin(1e-6));
    estimate.correct(pose);  // a perfect fix: the position exact, the height the altimeter's
    after_fix += (estimate.pose().translation() - pose.translation()).head<2>().norm() / seeds;
    CHECK(std::abs(estimate.pose().translation().z() - pose.translation().z()) < 0.05);
    CHECK(estimate.distanceSinceFix() == 0.0);
  }
  CHECK(mean[0] > 0.05);
  CHECK(mean[1] > mean[0]);
  CHECK(mean[2] > mean[1]);
  CHECK(mean[3] > mean[2]);
  CHECK(after_fix < 1e-12);
}

TEST_CASE("without drift the estimate is the true pose") {
  robots::DriftParams params;
  params.enabled = false;
  Eigen::Isometry3d pose = sensors::planarPose(0, 0, 1.5, 0.3);
  robots::MavPoseEstimate estimate(params, pose, world::Rng(1));
  errorsAlongFlight(estimate, pose);
  CHECK(estimate.pose().isApprox(pose));
}

TEST_CASE("Eq. 12 recovers the MAV's body pose from an ideal marker detection") {
  const world::Scene scene = world::parseScene(
      "name: fix\nworld: {size: [6, 6]}\nrobots: [{name: u, type: ugv, pose: [1, 1, 0]}]\n",
      "fix.yaml", ".");
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  sensors::MarkerParams params;
  params.noise_enabled = false;
  const sensors::MarkerTracker tracker(params);
  const Eigen::Isometry3d body = sensors::planarPose(2.0, 1.6, 1.5, 0.7);
  const Eigen::Vector3d marker = body * Eigen::Vector3d(0, 0, -0.05);
  const auto detection = tracker.observe(*caster, {1, 1}, -1, marker, 0.7, 0);
  REQUIRE(detection.detected);
  const Eigen::Isometry3d recovered = robots::bodyPoseFromMarker(detection, 0.10);
  CHECK((recovered.translation() - body.translation()).norm() < 1e-9);
  CHECK(recovered.linear().isApprox(body.linear(), 1e-9));
}

TEST_CASE("the predicted position uncertainty follows the drift's spread, and a fix resets it") {
  // 200 seeds flying 3 m: the RMS of the error along each horizontal axis against the
  // predicted standard deviation.
  double squares = 0.0, predicted = 0.0;
  const int seeds = 200;
  for (int seed = 0; seed < seeds; ++seed) {
    Eigen::Isometry3d pose = sensors::planarPose(0, 0, 1.5, 0);
    robots::MavPoseEstimate estimate(robots::DriftParams{}, pose,
                                     world::Rng(static_cast<std::uint64_t>(seed) + 1000));
    CHECK(estimate.positionStddev() == 0.0);
    for (int step = 0; step < 300; ++step) {
      pose.translation().x() += 0.01;
      estimate.update(pose);
    }
    const Eigen::Vector3d error = estimate.pose().translation() - pose.translation();
    squares += 0.5 * (error.x() * error.x() + error.y() * error.y());
    predicted = estimate.positionStddev();
    CHECK(estimate.yawStddev() == Approx(0.01 * std::sqrt(3.0)).epsilon(1e-6));
    estimate.correct(pose);
    CHECK(estimate.positionStddev() == 0.0);
  }
  const double observed = std::sqrt(squares / seeds);
  INFO("observed " << observed << ", predicted " << predicted);
  CHECK(observed > 0.6 * predicted);
  CHECK(observed < 1.5 * predicted);
  robots::DriftParams off;
  off.enabled = false;
  robots::MavPoseEstimate still(off, sensors::planarPose(0, 0, 1.5, 0), world::Rng(1));
  still.update(sensors::planarPose(5, 0, 1.5, 0));
  CHECK(still.positionStddev() == 0.0);
}
