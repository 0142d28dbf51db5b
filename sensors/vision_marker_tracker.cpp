#include "sensors/vision_marker_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace ugvmav::sensors {
namespace {

// A pose from OpenCV's rotation vector and translation.
void setPose(const cv::Vec3d& rotation_vector, const cv::Vec3d& translation, FoundMarker& marker) {
  cv::Matx33d rotation;
  cv::Rodrigues(rotation_vector, rotation);
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = rotation(r, c);
  marker.position = Eigen::Vector3d(translation[0], translation[1], translation[2]);
  marker.orientation = Eigen::Quaterniond(R).normalized();
}

}  // namespace

std::vector<FoundMarker> findMarkers(const world::RenderedFrame& frame,
                                     const world::CameraIntrinsics& intrinsics, double marker_size,
                                     const std::optional<Eigen::Vector3d>& expected_normal) {
  std::vector<FoundMarker> found;
  if (frame.width <= 0 || frame.height <= 0) return found;
  // OpenCV's image header over the frame's bytes (not copied); the detector works on grey.
  const cv::Mat rgb(frame.height, frame.width, CV_8UC3,
                    const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  static const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  // Subpixel corners in a 5 x 5 window: OpenCV's default 11 x 11 reaches past the border into
  // the bits of a marker 2 m away (cells of ~4 pixels) and pulls the corners inwards (docs/
  // sensors.md has the comparison).
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  parameters->cornerRefinementWinSize = 2;
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(grey, dictionary, corners, ids, parameters);

  const cv::Matx33d camera(intrinsics.fx, 0.0, intrinsics.cx, 0.0, intrinsics.fy, intrinsics.cy,
                           0.0, 0.0, 1.0);
  const double half = 0.5 * marker_size;
  // IPPE_SQUARE's object points, in the detector's corner order.
  const std::vector<cv::Point3d> object = {
      {-half, half, 0.0}, {half, half, 0.0}, {half, -half, 0.0}, {-half, -half, 0.0}};
  for (std::size_t k = 0; k < ids.size(); ++k) {
    std::vector<cv::Point2d> image;
    for (const cv::Point2f& corner : corners[k]) image.emplace_back(corner.x, corner.y);
    // Both of IPPE's solutions (a square seen small has two poses that project nearly alike).
    std::vector<cv::Vec3d> rotations, translations;
    std::vector<double> errors;
    const int solutions =
        cv::solvePnPGeneric(object, image, camera, cv::noArray(), rotations, translations, false,
                            cv::SOLVEPNP_IPPE_SQUARE, cv::noArray(), cv::noArray(), errors);
    if (solutions < 1) continue;
    std::vector<FoundMarker> poses(static_cast<std::size_t>(solutions));
    for (std::size_t s = 0; s < poses.size(); ++s) {
      setPose(rotations[s], translations[s], poses[s]);
      poses[s].reprojection_error = s < errors.size() ? errors[s] : 0.0;
    }
    // The one whose normal lies nearer the expected one, else IPPE's first (the smaller error).
    std::size_t chosen = 0;
    if (expected_normal) {
      double best = -2.0;
      for (std::size_t s = 0; s < poses.size(); ++s) {
        const double agreement =
            (poses[s].orientation * Eigen::Vector3d::UnitZ()).dot(expected_normal->normalized());
        if (agreement > best) best = agreement, chosen = s;
      }
    }
    FoundMarker marker = poses[chosen];
    marker.id = ids[k];
    for (std::size_t c = 0; c < 4; ++c) marker.corners[c] = Eigen::Vector2d(image[c].x, image[c].y);
    found.push_back(marker);
  }
  std::sort(found.begin(), found.end(),
            [](const FoundMarker& a, const FoundMarker& b) { return a.id < b.id; });
  return found;
}

VisionMarkerTracker::VisionMarkerTracker(const MarkerParams& marker, const CameraParams& kinect)
    : geometric_(marker), camera_(CameraKind::Kinect, kinect) {}

MarkerDetection VisionMarkerTracker::measure(world::Renderer& renderer, const Eigen::Vector2d& ugv,
                                             int ugv_body, const Eigen::Vector3d& marker_center,
                                             int marker_id, world::Rng& rng,
                                             world::RenderedFrame* frame) const {
  MarkerDetection detection;
  detection.id = marker_id;
  detection.camera_pose = geometric_.cameraPose(ugv, marker_center);
  // Nothing to render for a marker beyond the tracker's range or whose centre lies outside the
  // frame (the camera pans to face the MAV; the tilt may leave it above or below the frame).
  const Eigen::Vector3d in_camera = detection.camera_pose.inverse() * marker_center;
  const world::CameraIntrinsics& k = camera_.intrinsics();
  if (in_camera.norm() > geometric_.params().range_max || in_camera.z() <= 0.0) return detection;
  const double u = k.fx * in_camera.x() / in_camera.z() + k.cx;
  const double v = k.fy * in_camera.y() / in_camera.z() + k.cy;
  if (u < -0.5 || u > k.width - 0.5 || v < -0.5 || v > k.height - 0.5) return detection;
  world::RenderedFrame local;
  world::RenderedFrame& image = frame != nullptr ? *frame : local;
  camera_.capture(renderer, detection.camera_pose, ugv_body, rng, image);
  // A flying MAV is nearly level, so its marker faces the floor (what a real tracker knows from
  // the MAV's IMU): of IPPE's two poses, the one whose normal is nearer straight down.
  const Eigen::Vector3d down =
      detection.camera_pose.rotation().transpose() * -Eigen::Vector3d::UnitZ();
  for (const FoundMarker& marker :
       findMarkers(image, camera_.intrinsics(), geometric_.params().marker_size, down)) {
    if (marker.id != marker_id) continue;
    detection.visible = detection.detected = true;
    detection.probability = 1.0;
    detection.position = marker.position;
    detection.orientation = marker.orientation;
    detection.distance = marker.position.norm();
    // The angle between the marker's normal (its z) and the ray back to the camera.
    const Eigen::Vector3d normal = marker.orientation * Eigen::Vector3d::UnitZ();
    detection.normal_angle =
        std::acos(std::clamp(-normal.dot(marker.position) / detection.distance, -1.0, 1.0));
    break;
  }
  return detection;
}

}  // namespace ugvmav::sensors
