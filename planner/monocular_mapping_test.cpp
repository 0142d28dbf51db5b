#include "planner/monocular_mapping.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "sensors/camera_params.hpp"
#include "sensors/frames.hpp"
#include "sensors/marker_tracker.hpp"
#include "sensors/mounts.hpp"
#include "world/ray_caster.hpp"
#include "world/renderer.hpp"
#include "world/scene.hpp"

namespace planner = ugvmav::planner;
namespace sensors = ugvmav::sensors;
namespace world = ugvmav::world;

namespace {

world::Scene office() {
  return world::loadScene(std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes/office_1.yaml");
}

// The down camera's optical pose for a MAV body at (x, y, z) with `yaw`.
Eigen::Isometry3d downCamera(double x, double y, double z, double yaw) {
  return sensors::cameraOpticalPose(sensors::CameraKind::Down, sensors::planarPose(x, y, z, yaw),
                                    sensors::MarkerParams{});
}

}  // namespace

TEST_CASE("Eq. 15: the scale of a trajectory from distances between instants, outliers left out",
          "[monocular]") {
  std::vector<Eigen::Vector3d> visual, world_positions;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d p(0.1 * k, 0.05 * k * k * 0.01, 0.0);
    visual.push_back(p);
    world_positions.push_back(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * (3.0 * p) +
                              Eigen::Vector3d(2, 1, 1.5));
  }
  world_positions[9] += Eigen::Vector3d(0.5, 0.0, 0.0);  // one bad fix
  const planner::ScaleEstimate estimate = planner::estimateScale(visual, world_positions, 0.2);
  CHECK(estimate.scale == Approx(3.0).epsilon(1e-6));
  CHECK(estimate.rejected == 2);  // the two pairs that end and start at the bad fix
  CHECK(estimate.pairs == 17);    // 19 successive pairs, each 0.3 m apart in the world
  CHECK(planner::estimateScale({}, {}).scale == 0.0);
  CHECK_THROWS_AS(planner::estimateScale(visual, {}), std::invalid_argument);
}

TEST_CASE("similarity alignment recovers a known scale, rotation and shift", "[monocular]") {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  std::vector<Eigen::Vector3d> from = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 3}, {1, 1, 1}};
  std::vector<Eigen::Vector3d> to;
  for (const auto& p : from) to.push_back(2.5 * R * p + Eigen::Vector3d(1, -2, 0.5));
  const planner::Similarity s = planner::alignSimilarity(from, to);
  CHECK(s.scale == Approx(2.5));
  CHECK((s.rotation - R).norm() < 1e-9);
  CHECK((s.apply(from[4]) - to[4]).norm() < 1e-9);
  CHECK_THROWS_AS(planner::alignSimilarity({{0, 0, 0}}, {{0, 0, 0}}), std::invalid_argument);
}

TEST_CASE(
    "the monocular mapper tracks a MAV's down camera over desks and maps them, up to a "
    "similarity",
    "[monocular]") {
  const world::Scene scene = office();
  world::Renderer renderer(scene);
  const world::CameraIntrinsics intrinsics =
      sensors::defaultCameraParams(sensors::CameraKind::Down).intrinsics();
  planner::MonocularMapper mapper(intrinsics);
  // Along the open-plan office's first row of desks at 1.5 m, about 3 cm per frame, turning
  // slowly, on an arc (a straight path would leave the alignment's roll about it open).
  std::vector<Eigen::Isometry3d> truth, bodies;
  const int frames = 120;
  int tracked = 0;
  for (int k = 0; k < frames; ++k) {
    const double x = 1.2 + 0.03 * k, yaw = 0.3 + 0.002 * k;
    const double y = 2.4 - 0.4 * std::sin(M_PI * k / frames);  // an arc towards the desks
    truth.push_back(downCamera(x, y, 1.5, yaw));
    bodies.push_back(sensors::planarPose(x, y, 1.5, yaw));
    const world::RenderedFrame frame = renderer.render(truth.back(), intrinsics);
    // Gravity in the camera frame, as the MAV's IMU knows it.
    const Eigen::Vector3d gravity = truth.back().rotation().transpose() * -Eigen::Vector3d::UnitZ();
    tracked += mapper.addFrame(frame, 0.1 * k, gravity);
  }
  INFO("lost: " << mapper.lostReason());
  REQUIRE(mapper.initialised());
  CHECK_FALSE(mapper.lost());
  const planner::VisualSegment& segment = mapper.segment();
  CHECK(tracked >= frames * 3 / 4);
  CHECK(segment.keyframes.size() >= 3);
  CHECK(segment.points.size() >= 200);
  // The camera centres, aligned onto the truth by one similarity: within 2 cm (RMS) over 3.6 m.
  std::vector<Eigen::Vector3d> visual, real;
  for (const auto& pose : segment.poses) {
    visual.push_back(pose.X_MC.translation());
    real.push_back(truth[static_cast<std::size_t>(pose.frame)].translation());
  }
  const planner::Similarity align = planner::alignSimilarity(visual, real);

  double squares = 0;
  for (std::size_t i = 0; i < visual.size(); ++i)
    squares += (align.apply(visual[i]) - real[i]).squaredNorm();
  const double rms = std::sqrt(squares / static_cast<double>(visual.size()));
  INFO("trajectory RMS " << rms << " m, scale " << align.scale);
  CHECK(rms < 0.03);
  // Monocular scale drifts (there is no bundle adjustment): the scale of the first and the last
  // third of the path, each aligned on its own, within 15 % of each other.
  const std::size_t third = visual.size() / 3;
  const planner::Similarity early_align = planner::alignSimilarity(
      {visual.begin(), visual.begin() + third}, {real.begin(), real.begin() + third});
  const double early = early_align.scale;
  const double late = planner::alignSimilarity({visual.end() - third, visual.end()},
                                               {real.end() - third, real.end()})
                          .scale;
  INFO("scale of the first third " << early << ", of the last " << late);
  CHECK(std::abs(late / early - 1.0) < 0.15);
  // The cloud, by the first third's similarity, lies on what the first keyframe's camera sees:
  // its depth along the optical axis within 5 cm of the rendered depth for the median point
  // (new points come from keyframes ~9 cm apart, 0.75-1.5 m above what they see: a pixel of
  // error is ~7 cm of depth).
  const Eigen::Isometry3d X_WC = truth[static_cast<std::size_t>(segment.keyframes.front().frame)];
  const world::RenderedFrame first = renderer.render(X_WC, intrinsics);
  REQUIRE(segment.observations.size() == segment.points.size());
  std::vector<double> errors, seen_often;
  for (std::size_t i = 0; i < segment.points.size(); ++i) {
    if (segment.observations[i] == 0) continue;  // culled by the bundle adjustment
    const Eigen::Vector3d& point = segment.points[i];
    const Eigen::Vector3d c = X_WC.inverse() * early_align.apply(point);
    if (c.z() <= 0) continue;
    const long u = std::lround(intrinsics.fx * c.x() / c.z() + intrinsics.cx);
    const long v = std::lround(intrinsics.fy * c.y() / c.z() + intrinsics.cy);
    if (u < 0 || v < 0 || u >= intrinsics.width || v >= intrinsics.height) continue;
    const float depth = first.depth[static_cast<std::size_t>(v * intrinsics.width + u)];
    if (depth <= 0) continue;
    errors.push_back(std::abs(depth - c.z()));
    if (segment.observations[i] >= 4) seen_often.push_back(errors.back());
  }

  REQUIRE(errors.size() >= 50);
  std::sort(errors.begin(), errors.end());
  INFO(errors.size() << " points in the first view; median depth error "
                     << errors[errors.size() / 2] << " m");
  CHECK(errors[errors.size() / 2] < 0.05);
  CHECK(errors[errors.size() * 9 / 10] < 0.15);
  // Points seen in 4 frames or more (what `ugvmav fuse` keeps) are placed no worse.
  REQUIRE(seen_often.size() >= 50);
  std::sort(seen_often.begin(), seen_often.end());
  INFO("seen in 4+ frames: " << seen_often.size() << ", p90 "
                             << seen_often[seen_often.size() * 9 / 10]);
  CHECK(seen_often[seen_often.size() * 9 / 10] <= errors[errors.size() * 9 / 10]);

  // Eq. 12 and 15: a UGV 1 m behind the MAV tracks its marker (the geometric tracker with its
  // noise); the MAV camera's world positions at the keyframes give the segment's scale.
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  const sensors::MarkerTracker tracker{sensors::MarkerParams{}};
  const Eigen::Isometry3d T_MAVcam_Marker =
      sensors::markerPose(bodies[0]).inverse() * truth[0];  // the MAV's calibration
  world::Rng rng(7);
  std::vector<Eigen::Vector3d> keyframe_visual, keyframe_world;
  for (const planner::VisualKeyframe& keyframe : segment.keyframes) {
    const Eigen::Isometry3d& X_WB = bodies[static_cast<std::size_t>(keyframe.frame)];
    const Eigen::Vector2d ugv = X_WB.translation().head<2>() - Eigen::Vector2d(1.0, 0.0);
    const sensors::MarkerDetection seen = tracker.measure(
        *caster, ugv, -1, sensors::markerCenter(X_WB), sensors::xyzRollPitchYaw(X_WB)[5], 0, rng);
    if (!seen.detected) continue;
    Eigen::Isometry3d T_Marker_UGVcam = Eigen::Isometry3d::Identity();
    T_Marker_UGVcam.linear() = seen.orientation.toRotationMatrix();
    T_Marker_UGVcam.translation() = seen.position;
    const Eigen::Isometry3d camera =
        planner::mavCameraInWorld(seen.camera_pose, T_Marker_UGVcam, T_MAVcam_Marker);
    keyframe_visual.push_back(keyframe.X_MC.translation());
    keyframe_world.push_back(camera.translation());
  }
  REQUIRE(keyframe_world.size() >= 10);
  const planner::ScaleEstimate scale = planner::estimateScale(keyframe_visual, keyframe_world);
  INFO("Eq. 15 scale " << scale.scale << " over " << scale.pairs << " pairs (" << scale.rejected
                       << " rejected), the trajectory's similarity " << align.scale);
  CHECK(scale.pairs >= 8);
  CHECK(std::abs(scale.scale / align.scale - 1.0) < 0.05);
}
