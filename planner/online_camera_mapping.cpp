#include "planner/online_camera_mapping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "world/geometry.hpp"

namespace ugvmav::planner {

OnlineCameraMapper::OnlineCameraMapper(const world::CameraIntrinsics& intrinsics,
                                       const CameraMappingParams& params)
    : intrinsics_(intrinsics), params_(params) {}

OnlineCameraMapper::~OnlineCameraMapper() = default;

void OnlineCameraMapper::endSegment() {
  if (mapper_ && mapper_->initialised()) {
    const VisualSegment& segment = mapper_->segment();
    ++totals_.segments;
    totals_.keyframes += static_cast<int>(segment.keyframes.size());
    // The placed segment's errors against the truth, with the estimates it ended with.
    if (placed_once_ && segment.keyframes.size() >= 3) {
      std::vector<Eigen::Vector3d> visual, estimated, truth;
      for (const VisualKeyframe& keyframe : segment.keyframes) {
        visual.push_back(keyframe.X_MC.translation());
        estimated.push_back(estimated_[static_cast<std::size_t>(keyframe.frame)]);
        truth.push_back(truth_[static_cast<std::size_t>(keyframe.frame)]);
      }
      const ScaleEstimate scale = estimateScale(visual, estimated, params_.scale_baseline);
      if (scale.scale > 0.0) {
        const Similarity best = alignSimilarity(visual, truth);
        const Similarity placed = placeSegment(segment, visual, estimated, scale.scale);
        totals_.scale_errors.push_back(scale.scale / best.scale - 1.0);
        totals_.placement_errors.push_back(placementError(placed, visual, truth));
      }
    }
  }
  mapper_.reset();
  estimated_.clear();
  truth_.clear();
  given_.clear();
  placed_tops_.clear();
  keyframes_seen_ = keyframes_given_ = 0;
  placed_once_ = false;
}

CameraMapUpdate OnlineCameraMapper::addFrame(const world::RenderedFrame& image, double stamp,
                                             const Eigen::Vector3d& gravity,
                                             const Eigen::Vector3d& estimated_position,
                                             const Eigen::Isometry3d& truth) {
  ++totals_.frames;
  if (!mapper_) mapper_ = std::make_unique<MonocularMapper>(intrinsics_, params_.monocular);
  estimated_.push_back(estimated_position);
  truth_.push_back(truth.translation());
  mapper_->addFrame(image, stamp, gravity);
  if (mapper_->lost()) {
    // The frame that lost it is not the segment's; the next frame starts a new one.
    estimated_.pop_back();
    truth_.pop_back();
    endSegment();
    return {};
  }
  if (!mapper_->initialised()) return {};
  const std::size_t keyframes = mapper_->segment().keyframes.size();
  if (keyframes == keyframes_seen_) return {};
  keyframes_seen_ = keyframes;
  if (static_cast<int>(keyframes) < params_.min_keyframes) return {};
  return update();
}

CameraMapUpdate OnlineCameraMapper::update() {
  const VisualSegment& segment = mapper_->segment();
  std::vector<Eigen::Vector3d> visual, estimated;
  for (const VisualKeyframe& keyframe : segment.keyframes) {
    visual.push_back(keyframe.X_MC.translation());
    estimated.push_back(estimated_[static_cast<std::size_t>(keyframe.frame)]);
  }
  const ScaleEstimate scale = estimateScale(visual, estimated, params_.scale_baseline);
  // Eq. 15 needs pairs of keyframes far enough apart: until there are enough, nothing is placed.
  if (scale.scale <= 0.0 || scale.pairs - scale.rejected < params_.min_scale_pairs) return {};
  const Similarity placed = placeSegment(segment, visual, estimated, scale.scale);
  // The placed keyframes must lie on the estimate's positions: a visual trajectory that bends
  // away from them (a bad initialisation, a chance match) places its points wrongly too.
  if (placementResidual(placed, visual, estimated) > params_.max_placement_residual) return {};
  placed_once_ = true;
  // Where a point can be: above the floor, and below the camera by more than the closest a
  // camera focuses on (a chance match triangulates anywhere along the rays).
  const double camera_height = estimated.back().z();
  CameraMapUpdate out;
  given_.resize(segment.points.size(), 0);
  // The segment's points seen often enough, placed, in cubes of neighbour_radius: a point is
  // given once it has min_neighbours others within a cube's reach (a chance match lies alone;
  // a surface is sampled by many).
  const double cube = params_.neighbour_radius;
  auto keyOf = [cube](const Eigen::Vector3d& p) {
    const auto c = [cube](double v) { return static_cast<std::int64_t>(std::floor(v / cube)); };
    return (c(p.x()) & 0x1FFFFF) | ((c(p.y()) & 0x1FFFFF) << 21) | ((c(p.z()) & 0x1FFFFF) << 42);
  };
  std::vector<Eigen::Vector3d> placed_points(segment.points.size());
  std::unordered_map<std::int64_t, int> counts;
  for (std::size_t i = 0; i < segment.points.size(); ++i) {
    if (segment.observations[i] < params_.min_observations) continue;
    placed_points[i] = placed.apply(segment.points[i]);
    ++counts[keyOf(placed_points[i])];
  }
  auto neighbours = [&](const Eigen::Vector3d& p) {
    int n = -1;  // itself
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = counts.find(keyOf(p + cube * Eigen::Vector3d(dx, dy, dz)));
          if (it != counts.end()) n += it->second;
        }
    return n;
  };
  for (std::size_t i = 0; i < segment.points.size(); ++i) {
    if (given_[i] || segment.observations[i] < params_.min_observations) continue;
    const Eigen::Vector3d& point = placed_points[i];
    if (point.z() < -params_.floor_tolerance ||
        point.z() > camera_height - params_.min_point_depth ||
        neighbours(point) < params_.min_neighbours)
      continue;  // not given now; a later placement may give it
    given_[i] = 1;
    out.points.push_back(point);
    placed_tops_.push_back(out.points.back());
  }
  totals_.points += static_cast<int>(out.points.size());
  // The footprints of the keyframes not given yet: the image corners, inset by a tenth, on the
  // floor; then on the plane of the highest tenth of the segment's points under that (a camera
  // over a desk sees less of it than of the floor: the footprint claims no more than that).
  const double inset_u = 0.1 * intrinsics_.width, inset_v = 0.1 * intrinsics_.height;
  const Eigen::Vector2d corners[4] = {{inset_u, inset_v},
                                      {intrinsics_.width - inset_u, inset_v},
                                      {intrinsics_.width - inset_u, intrinsics_.height - inset_v},
                                      {inset_u, intrinsics_.height - inset_v}};
  for (; keyframes_given_ < segment.keyframes.size(); ++keyframes_given_) {
    const Eigen::Isometry3d& X_MC = segment.keyframes[keyframes_given_].X_MC;
    const Eigen::Matrix3d R_WC = placed.rotation * X_MC.linear();
    const Eigen::Vector3d centre = placed.apply(X_MC.translation());
    auto onPlane = [&](double height, std::array<Eigen::Vector2d, 4>& quad) {
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d ray =
            R_WC * Eigen::Vector3d((corners[k].x() - intrinsics_.cx) / intrinsics_.fx,
                                   (corners[k].y() - intrinsics_.cy) / intrinsics_.fy, 1.0);
        if (ray.z() > -1e-3) return false;  // a corner at or above the horizon
        quad[static_cast<std::size_t>(k)] =
            (centre + ray * ((height - centre.z()) / ray.z())).head<2>();
      }
      return true;
    };
    std::array<Eigen::Vector2d, 4> floor{};
    if (!onPlane(0.0, floor)) continue;
    // The corners' order round the quad (clockwise or not) follows the camera's handedness.
    world::makeCounterClockwise(floor);
    CameraFootprint footprint;
    std::vector<double> heights;
    for (const Eigen::Vector3d& p : placed_tops_) {
      if (!world::convexQuadContains(floor, p.head<2>())) continue;
      footprint.samples.push_back(p);
      heights.push_back(p.z());
    }
    double height = 0.0;
    if (!heights.empty()) {
      std::sort(heights.begin(), heights.end());
      height = std::max(0.0, heights[heights.size() * 9 / 10]);
    }
    if (centre.z() - height < 0.2) continue;
    std::array<Eigen::Vector2d, 4>& quad = footprint.corners;
    if (footprint.samples.empty() || !onPlane(height, quad)) continue;
    world::makeCounterClockwise(quad);
    out.footprints.push_back(std::move(footprint));
  }
  return out;
}

}  // namespace ugvmav::planner
