// Monocular aerial mapping (the paper's Section V, issue 23): from a MAV camera's frames over an
// elevated region, ORB features, a two-view initialisation (essential matrix, recoverPose),
// triangulation, tracking of later frames by PnP against the map's points, and keyframes that
// add points; the result is a sparse cloud and a keyframe trajectory in the camera's own
// arbitrary frame and scale (the first keyframe's camera frame, the first baseline of length 1),
// one segment per visit. The paper uses PTAM for this; this is a small keyframe-based visual
// odometry of the same kind, on OpenCV (features2d, calib3d). No OpenCV type leaves the .cpp.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "world/camera_intrinsics.hpp"
#include "world/renderer.hpp"

namespace ugvmav::planner {

/// Settings of the monocular mapper. Pixel quantities in pixels of the camera's image.
struct MonocularParams {
  int features = 1000;  ///< ORB features per frame
  /// FAST's corner threshold (grey levels): indoor surfaces seen from 1.5 m (carpet, desk tops)
  /// have little contrast, and OpenCV's default 20 finds a handful of corners on them.
  int fast_threshold = 7;
  /// Initialisation: the median image motion of the matches with the first frame, px, before
  /// a second frame is tried for the two-view geometry.
  double init_motion = 50.0;
  int init_points = 80;   ///< the two-view map needs at least this many triangulated points
  int track_points = 30;  ///< a frame tracks when PnP keeps this many map points (else: lost)
  /// A new keyframe when the frame tracks fewer than this share of the last keyframe's points.
  double keyframe_share = 0.7;
  double reprojection_error = 2.0;  ///< px: RANSAC threshold, and what a map point may miss by
  double ratio_test = 0.8;          ///< Lowe's ratio for descriptor matches
  double min_parallax_deg = 1.0;    ///< a new point's rays must differ by at least this angle
  /// A frame whose PnP pose lies farther than this share of the median depth of its points from
  /// the predicted pose is skipped (a wrong solution, not motion); tracking is lost after
  /// max_skipped_frames of them in a row.
  double max_jump_share = 0.25;
  int max_skipped_frames = 3;
  /// A frame is matched against the map points seen in the last this many frames (0: all).
  /// Without a bundle adjustment the map drifts; where the camera comes back over what it mapped
  /// a line of the lawnmower earlier, those older points disagree with the newer ones and PnP
  /// loses the frame.
  int local_map_frames = 15;
  /// The local bundle adjustment after each keyframe: the last this many keyframes and their
  /// points (0: none).
  int bundle_window = 5;
  int bundle_iterations = 10;            ///< Levenberg-Marquardt iterations per adjustment
  double bundle_gravity_weight = 200.0;  ///< px per unit of gravity-direction error (~rad)
  void validate() const;            ///< throws std::invalid_argument naming the field
};

/// One keyframe: when it was taken and where the camera was (X_MC: camera optical frame in the
/// map's frame, map units), with the map points it saw.
struct VisualKeyframe {
  double stamp = 0.0;  ///< s
  Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();
  int frame = 0;  ///< index of the frame it was made from (0 = the first frame fed)
};

/// What one visit mapped, in its own frame and scale.
struct VisualSegment {
  std::vector<VisualKeyframe> keyframes;
  std::vector<Eigen::Vector3d> points;  ///< the sparse cloud, map frame, map units
  /// Per point: the frames that saw it (the two it was triangulated from, then each frame whose
  /// PnP kept it as an inlier; 0: culled by the bundle adjustment). A point seen once more is a
  /// match by chance more rarely.
  std::vector<int> observations;
  /// Every tracked frame's camera pose (frame index, stamp s, X_MC), keyframes included.
  struct Pose {
    int frame = 0;
    double stamp = 0.0;
    Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();
  };
  std::vector<Pose> poses;
  /// Gravity in the map frame (unit; from the first keyframe's), when the frames gave it.
  std::optional<Eigen::Vector3d> gravity;
};

/// The mapper's state for one visit: feed it the visit's frames in order.
class MonocularMapper {
 public:
  MonocularMapper(const world::CameraIntrinsics& intrinsics, const MonocularParams& params = {});
  ~MonocularMapper();
  MonocularMapper(const MonocularMapper&) = delete;
  MonocularMapper& operator=(const MonocularMapper&) = delete;

  /// Feeds the next colour frame (stamp in s) with, when known, the direction of gravity in the
  /// camera's optical frame (a MAV's IMU gives its roll and pitch; any length). Returns whether
  /// the frame's pose is known (after the initialisation and while tracking); once tracking is
  /// lost the segment ends and later frames are ignored.
  bool addFrame(const world::RenderedFrame& frame, double stamp,
                const std::optional<Eigen::Vector3d>& gravity = std::nullopt);
  bool initialised() const;
  bool lost() const;
  /// Why tracking was lost ("" while it was not).
  const std::string& lostReason() const;
  const VisualSegment& segment() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The similarity that maps `from` onto `to` (point i onto point i) in the least-squares sense
/// (Umeyama): to ≈ s R from + t. Needs 3 points or more, not all on one line.
struct Similarity {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const {
    return scale * rotation * p + translation;
  }
};
/// `second` after `first`: the similarity p -> second.apply(first.apply(p)).
inline Similarity compose(const Similarity& second, const Similarity& first) {
  Similarity out;
  out.scale = second.scale * first.scale;
  out.rotation = second.rotation * first.rotation;
  out.translation = second.scale * (second.rotation * first.translation) + second.translation;
  return out;
}
Similarity alignSimilarity(const std::vector<Eigen::Vector3d>& from,
                           const std::vector<Eigen::Vector3d>& to);

/// Eq. 12: the MAV camera's pose in the world from one marker detection,
/// T_MAVcam^World = T_UGVcam^World x T_Marker^UGVcam x T_MAVcam^Marker, where T_UGVcam^World is
/// T_UGVbase^World x T_UGVcam^UGVbase (the tracker's camera pose, MarkerDetection::camera_pose),
/// T_Marker^UGVcam the detection's pose, and T_MAVcam^Marker the MAV's calibration (its camera
/// in its marker's frame, from the mounts).
Eigen::Isometry3d mavCameraInWorld(const Eigen::Isometry3d& T_UGVcam_World,
                                   const Eigen::Isometry3d& T_Marker_UGVcam,
                                   const Eigen::Isometry3d& T_MAVcam_Marker);

/// Eq. 15's scale between a visual trajectory and the same instants' positions in the world.
struct ScaleEstimate {
  double scale = 0.0;   ///< world m per visual unit (0 when no pair was usable)
  int pairs = 0;        ///< pairs used
  int rejected = 0;     ///< pairs left out as outliers
  double spread = 0.0;  ///< the used pairs' ratios: their median absolute deviation / the scale
};

/// Eq. 15: for pairs of instants (each with the next one at least `min_baseline` m away in the
/// world), |C_j^world - C_k^world| = s |C_j^visual - C_k^visual|; the ratios' outliers (more
/// than 3 scaled median absolute deviations from their median) left out, then s by least
/// squares over the rest: s = sum |dw| |dv| / sum |dv|^2. `visual` and `world` are the same
/// instants, in order.
ScaleEstimate estimateScale(const std::vector<Eigen::Vector3d>& visual,
                            const std::vector<Eigen::Vector3d>& world, double min_baseline = 0.1);

}  // namespace ugvmav::planner
