#include "planner/monocular_mapping.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

// Ceres Solver's headers pull in glog's and Eigen's; only this file sees them.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "world/numeric.hpp"

namespace ugvmav::planner {

void MonocularParams::validate() const {
  auto fail = [](const std::string& field, double value) {
    throw std::invalid_argument(fmt::format("monocular.{}: out of range ({:g})", field, value));
  };
  if (features < 50 || features > 100000) fail("features", features);
  if (fast_threshold < 1 || fast_threshold > 100) fail("fast_threshold", fast_threshold);
  if (!(init_motion > 0.0)) fail("init_motion", init_motion);
  if (init_points < 8) fail("init_points", init_points);
  if (track_points < 6) fail("track_points", track_points);
  if (!(keyframe_share > 0.0 && keyframe_share < 1.0)) fail("keyframe_share", keyframe_share);
  if (!(reprojection_error > 0.0)) fail("reprojection_error", reprojection_error);
  if (!(ratio_test > 0.0 && ratio_test <= 1.0)) fail("ratio_test", ratio_test);
  if (!(min_parallax_deg >= 0.0 && min_parallax_deg < 90.0))
    fail("min_parallax_deg", min_parallax_deg);
  if (!(max_jump_share > 0.0)) fail("max_jump_share", max_jump_share);
  if (max_skipped_frames < 0 || max_skipped_frames > 100)
    fail("max_skipped_frames", max_skipped_frames);
  if (local_map_frames < 0) fail("local_map_frames", local_map_frames);
  if (bundle_window < 0 || bundle_window > 100) fail("bundle_window", bundle_window);
  if (bundle_iterations < 1 || bundle_iterations > 1000)
    fail("bundle_iterations", bundle_iterations);
  if (!(bundle_gravity_weight >= 0.0)) fail("bundle_gravity_weight", bundle_gravity_weight);
}

namespace {

// A pose x_c = R x_m + t (map to camera), OpenCV's convention.
struct CameraPose {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t = cv::Vec3d(0, 0, 0);
  cv::Vec3d centre() const { return -(R.t() * t); }
  cv::Matx34d projection(const cv::Matx33d& K) const {
    cv::Matx34d Rt;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) Rt(r, c) = R(r, c);
      Rt(r, 3) = t[r];
    }
    return K * Rt;
  }
};

Eigen::Isometry3d cameraInMap(const CameraPose& pose) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = pose.R(r, c);
    t[r] = pose.t[r];
  }
  Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();
  X_MC.linear() = R.transpose();
  X_MC.translation() = -R.transpose() * t;
  return X_MC;
}

// One frame's features.
struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  double stamp = 0.0;
  int frame = 0;
  std::optional<cv::Vec3d> gravity;  // unit, optical frame
};

// One map point's reprojection into one keyframe, px: the pose as an angle-axis rotation and a
// translation (x_c = R x_m + t, 6 parameters), the point (3).
struct Reprojection {
  double u, v, fx, fy, cx, cy;
  template <typename T>
  bool operator()(const T* const pose, const T* const point, T* residual) const {
    T camera[3];
    ceres::AngleAxisRotatePoint(pose, point, camera);
    camera[0] += pose[3], camera[1] += pose[4], camera[2] += pose[5];
    if (camera[2] <= T(1e-9)) camera[2] = T(1e-9);
    residual[0] = T(fx) * camera[0] / camera[2] + T(cx) - T(u);
    residual[1] = T(fy) * camera[1] / camera[2] + T(cy) - T(v);
    return true;
  }
};

// The IMU's gravity in a keyframe's optical frame against the map's gravity turned by the
// keyframe's rotation, weighted: keeps the adjusted map level.
struct GravityPrior {
  double map[3], seen[3], weight;
  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    const T m[3] = {T(map[0]), T(map[1]), T(map[2])};
    T turned[3];
    ceres::AngleAxisRotatePoint(pose, m, turned);
    for (int k = 0; k < 3; ++k) residual[k] = T(weight) * (turned[k] - T(seen[k]));
    return true;
  }
};

}  // namespace

struct MonocularMapper::Impl {
  cv::Matx33d K;
  MonocularParams params;
  cv::Ptr<cv::ORB> orb;
  cv::BFMatcher matcher{cv::NORM_HAMMING};
  int frames = 0;
  bool initialised = false, lost = false;
  std::string lost_reason;
  VisualSegment segment;
  std::optional<Features> reference;  // the first frame, until the initialisation
  // The map: points (map frame) and each point's latest descriptor (a row).
  std::vector<cv::Vec3d> points;
  cv::Mat point_descriptors;
  // The last keyframe: its features, which map point each keypoint is (-1: none), its pose, and
  // how many map points it tracked.
  Features keyframe;
  std::vector<int> keyframe_point;
  CameraPose keyframe_pose;
  int keyframe_tracked = 0;
  CameraPose last_pose, previous_pose;   // the last two tracked frames'
  std::optional<cv::Vec3d> map_gravity;  // gravity in the map frame (the first keyframe's)
  bool have_previous = false;
  int frames_since_keyframe = 0;
  int jumps_in_a_row = 0;                     // frames skipped in a row for a pose that jumped
  std::vector<int> point_seen;                // per map point: the last frame that saw it
  std::vector<int> keyframes_seeing;          // per map point: the keyframes that observe it
  // Every keyframe's pose and what it observed (map point, pixel), for the bundle adjustment;
  // in the order of segment.keyframes.
  struct KeyframeRecord {
    CameraPose pose;
    std::vector<std::pair<int, cv::Point2d>> observations;
    std::optional<cv::Vec3d> gravity;
  };
  std::vector<KeyframeRecord> records;
  std::vector<char> culled;                   // per map point: removed by the bundle adjustment
  static constexpr int kKeyframeSpacing = 3;  // frames at least between keyframes

  // Matches from `a` to `b` passing the ratio test (a's index = queryIdx).
  std::vector<cv::DMatch> match(const cv::Mat& a, const cv::Mat& b) {
    std::vector<cv::DMatch> good;
    if (a.empty() || b.rows < 2) return good;
    std::vector<std::vector<cv::DMatch>> pairs;
    matcher.knnMatch(a, b, pairs, 2);
    for (const auto& pair : pairs)
      if (pair.size() == 2 && pair[0].distance < params.ratio_test * pair[1].distance)
        good.push_back(pair[0]);
    return good;
  }

  // Projects map point p with `pose`; false when behind the camera.
  bool project(const CameraPose& pose, const cv::Vec3d& p, cv::Point2d& pixel) const {
    const cv::Vec3d c = pose.R * p + pose.t;
    if (c[2] <= 1e-9) return false;
    pixel = cv::Point2d(K(0, 0) * c[0] / c[2] + K(0, 2), K(1, 1) * c[1] / c[2] + K(1, 2));
    return true;
  }

  // Triangulates the pixel pairs seen from poses a and b; keeps those in front of both, within
  // the reprojection error in both and with enough parallax. `kept` gets the pair indices.
  std::vector<cv::Vec3d> triangulate(const CameraPose& a, const CameraPose& b,
                                     const std::vector<cv::Point2d>& pa,
                                     const std::vector<cv::Point2d>& pb, std::vector<int>& kept) {
    kept.clear();
    std::vector<cv::Vec3d> out;
    if (pa.empty()) return out;
    cv::Mat homogeneous;
    cv::triangulatePoints(a.projection(K), b.projection(K), pa, pb, homogeneous);
    homogeneous.convertTo(homogeneous, CV_64F);
    const cv::Vec3d ca = a.centre(), cb = b.centre();
    const double min_cos = std::cos(params.min_parallax_deg * world::kRadiansPerDegree);
    for (int i = 0; i < homogeneous.cols; ++i) {
      const double w = homogeneous.at<double>(3, i);
      if (std::abs(w) < 1e-12) continue;
      const cv::Vec3d p(homogeneous.at<double>(0, i) / w, homogeneous.at<double>(1, i) / w,
                        homogeneous.at<double>(2, i) / w);
      cv::Point2d qa, qb;
      if (!project(a, p, qa) || !project(b, p, qb)) continue;
      if (cv::norm(qa - pa[static_cast<std::size_t>(i)]) > params.reprojection_error ||
          cv::norm(qb - pb[static_cast<std::size_t>(i)]) > params.reprojection_error)
        continue;
      const cv::Vec3d ra = p - ca, rb = p - cb;
      if (ra.dot(rb) / (cv::norm(ra) * cv::norm(rb)) > min_cos) continue;
      out.push_back(p);
      kept.push_back(i);
    }
    return out;
  }

  // A new map point, made in fed frame `frame`.
  void addPoint(const cv::Vec3d& p, const cv::Mat& descriptor, int frame) {
    points.push_back(p);
    point_descriptors.push_back(descriptor);
    segment.points.emplace_back(p[0], p[1], p[2]);
    segment.observations.push_back(2);  // the two views it was triangulated from
    point_seen.push_back(frame);
    keyframes_seeing.push_back(0);
    culled.push_back(0);
  }

  void makeKeyframe(const Features& features, const std::vector<int>& point_of,
                    const CameraPose& pose, int tracked) {
    frames_since_keyframe = 0;
    keyframe = features;
    keyframe_point = point_of;
    keyframe_pose = pose;
    keyframe_tracked = tracked;
    segment.keyframes.push_back(VisualKeyframe{features.stamp, cameraInMap(pose), features.frame});
    KeyframeRecord record;
    record.pose = pose;
    record.gravity = features.gravity;
    for (std::size_t i = 0; i < point_of.size(); ++i)
      if (point_of[i] >= 0) observe(record, point_of[i], features.keypoints[i].pt);
    records.push_back(std::move(record));
  }

  // That keyframe `record` observed map point `point` at `pixel`.
  void observe(KeyframeRecord& record, int point, const cv::Point2d& pixel) {
    record.observations.emplace_back(point, pixel);
    ++keyframes_seeing[static_cast<std::size_t>(point)];
  }

  // The local bundle adjustment (PTAM's, after each keyframe): the last `bundle_window`
  // keyframes' poses and the points they observe, by Ceres (Levenberg-Marquardt, Huber loss on
  // the reprojection error, the gravity prior on each adjusted keyframe); the older keyframes
  // that observe those points hold them in place, and the first two keyframes (whose baseline
  // is the map's unit) never move. Returns false when it was not run.
  bool bundleAdjust() {
    const int count = static_cast<int>(records.size());
    if (params.bundle_window <= 0 || count < 3) return false;
    const int first_free = std::max(2, count - params.bundle_window);
    std::vector<std::array<double, 6>> poses(static_cast<std::size_t>(count));
    auto toParameters = [](const CameraPose& pose, std::array<double, 6>& out) {
      cv::Vec3d r;
      cv::Rodrigues(pose.R, r);
      out = {r[0], r[1], r[2], pose.t[0], pose.t[1], pose.t[2]};
    };
    std::vector<char> in_window(points.size(), 0);
    for (int k = first_free; k < count; ++k)
      for (const auto& [point, pixel] : records[static_cast<std::size_t>(k)].observations)
        if (!culled[static_cast<std::size_t>(point)])
          in_window[static_cast<std::size_t>(point)] = 1;
    std::vector<std::array<double, 3>> coordinates(points.size());
    ceres::Problem problem;
    std::vector<char> pose_used(static_cast<std::size_t>(count), 0);
    int residuals = 0;
    for (int k = 0; k < count; ++k) {
      const KeyframeRecord& record = records[static_cast<std::size_t>(k)];
      for (const auto& [point, pixel] : record.observations) {
        if (!in_window[static_cast<std::size_t>(point)]) continue;
        const std::size_t p = static_cast<std::size_t>(point);
        if (!pose_used[static_cast<std::size_t>(k)]) {
          toParameters(record.pose, poses[static_cast<std::size_t>(k)]);
          pose_used[static_cast<std::size_t>(k)] = 1;
        }
        if (in_window[p] == 1) {
          coordinates[p] = {points[p][0], points[p][1], points[p][2]};
          in_window[p] = 2;  // its coordinates are set
        }
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<Reprojection, 2, 6, 3>(
                new Reprojection{pixel.x, pixel.y, K(0, 0), K(1, 1), K(0, 2), K(1, 2)}),
            new ceres::HuberLoss(params.reprojection_error),
            poses[static_cast<std::size_t>(k)].data(), coordinates[p].data());
        ++residuals;
      }
    }
    if (residuals < 20) return false;
    // A point that only the two keyframes that triangulated it observe holds the poses but does
    // not move: its depth along their rays is barely held, and adjusted it drifts along them.
    for (std::size_t p = 0; p < points.size(); ++p)
      if (in_window[p] == 2 && keyframes_seeing[p] < 3) {
        problem.SetParameterBlockConstant(coordinates[p].data());
        in_window[p] = 3;  // held
      }
    for (int k = 0; k < count; ++k) {
      if (!pose_used[static_cast<std::size_t>(k)]) continue;
      double* pose = poses[static_cast<std::size_t>(k)].data();
      const KeyframeRecord& record = records[static_cast<std::size_t>(k)];
      if (k < first_free) {
        problem.SetParameterBlockConstant(pose);
      } else if (map_gravity && record.gravity) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<GravityPrior, 3, 6>(
                new GravityPrior{{(*map_gravity)[0], (*map_gravity)[1], (*map_gravity)[2]},
                                 {(*record.gravity)[0], (*record.gravity)[1], (*record.gravity)[2]},
                                 params.bundle_gravity_weight}),
            nullptr, pose);
      }
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.max_num_iterations = params.bundle_iterations;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable()) return false;
    // The results back: the free keyframes' poses and the window's points.
    for (int k = first_free; k < count; ++k) {
      if (!pose_used[static_cast<std::size_t>(k)]) continue;
      const std::array<double, 6>& q = poses[static_cast<std::size_t>(k)];
      CameraPose& pose = records[static_cast<std::size_t>(k)].pose;
      cv::Rodrigues(cv::Vec3d(q[0], q[1], q[2]), pose.R);
      pose.t = cv::Vec3d(q[3], q[4], q[5]);
      segment.keyframes[static_cast<std::size_t>(k)].X_MC = cameraInMap(pose);
    }
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (in_window[p] != 2) continue;
      points[p] = cv::Vec3d(coordinates[p][0], coordinates[p][1], coordinates[p][2]);
      segment.points[p] = Eigen::Vector3d(coordinates[p][0], coordinates[p][1], coordinates[p][2]);
    }
    // A point that still misses one of its keyframes by more than twice the reprojection
    // threshold (or lies behind it) after the adjustment is culled: no longer matched, and out
    // of the segment's cloud (its observation count set to 0).
    for (int k = first_free; k < count; ++k) {
      const KeyframeRecord& record = records[static_cast<std::size_t>(k)];
      for (const auto& [point, pixel] : record.observations) {
        const std::size_t p = static_cast<std::size_t>(point);
        if (in_window[p] != 2 || culled[p]) continue;
        cv::Point2d projected;
        if (!project(record.pose, points[p], projected) ||
            cv::norm(projected - pixel) > 2.0 * params.reprojection_error) {
          culled[p] = 1;
          segment.observations[p] = 0;
        }
      }
    }
    return true;
  }

  bool initialise(const Features& current) {
    const std::vector<cv::DMatch> matches = match(reference->descriptors, current.descriptors);
    if (static_cast<int>(matches.size()) < params.init_points) {
      reference = current;  // too little in common: start again from here
      return false;
    }
    std::vector<cv::Point2d> pa, pb;
    std::vector<double> motion;
    for (const cv::DMatch& m : matches) {
      pa.push_back(reference->keypoints[static_cast<std::size_t>(m.queryIdx)].pt);
      pb.push_back(current.keypoints[static_cast<std::size_t>(m.trainIdx)].pt);
      motion.push_back(cv::norm(pa.back() - pb.back()));
    }
    std::nth_element(motion.begin(), motion.begin() + motion.size() / 2, motion.end());
    if (motion[motion.size() / 2] < params.init_motion) return false;
    // Two models of the motion, as ORB-SLAM does: the essential matrix (any scene) and a
    // homography (a plane: a down camera over a floor sees little else, and a planar scene is
    // a degenerate case of the essential matrix, whose 5-point solutions then come in pairs).
    cv::Mat mask;
    const cv::Mat E =
        cv::findEssentialMat(pa, pb, K, cv::RANSAC, 0.999, params.reprojection_error, mask);
    const cv::Mat H = cv::findHomography(pa, pb, cv::RANSAC, params.reprojection_error);
    std::vector<CameraPose> candidates;
    auto toPose = [](const cv::Mat& R, const cv::Mat& t) {
      CameraPose pose;
      cv::Mat R64, t64;
      R.convertTo(R64, CV_64F);
      t.convertTo(t64, CV_64F);
      const double length = cv::norm(t64);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) pose.R(r, c) = R64.at<double>(r, c);
        pose.t[r] = length > 0 ? t64.at<double>(r, 0) / length : 0.0;  // baseline 1
      }
      return pose;
    };
    if (E.rows == 3 && E.cols == 3) {
      cv::Mat R, t;
      cv::recoverPose(E, pa, pb, K, R, t, mask);
      candidates.push_back(toPose(R, t));
    }
    if (!H.empty()) {
      std::vector<cv::Mat> rotations, translations, normals;
      cv::decomposeHomographyMat(H, K, rotations, translations, normals);
      for (std::size_t k = 0; k < rotations.size(); ++k)
        candidates.push_back(toPose(rotations[k], translations[k]));
    }
    // The candidate under which the most matches triangulate well (in front of both cameras,
    // within the reprojection error, with parallax). Near a plane two candidates explain the
    // matches about equally (the E solution and one of H's, or H's two); with the gravity
    // direction in both frames (the MAV's IMU), of those within 10 % of the best count the one
    // whose rotation carries the first frame's gravity onto the second's.
    CameraPose first, second;
    std::vector<int> kept;
    std::vector<cv::Vec3d> triangulated;
    struct Tried {
      CameraPose pose;
      std::vector<int> kept;
      std::vector<cv::Vec3d> points;
    };
    std::vector<Tried> tried;
    std::size_t most = 0;
    for (const CameraPose& candidate : candidates) {
      Tried t{candidate, {}, {}};
      t.points = triangulate(first, candidate, pa, pb, t.kept);
      most = std::max(most, t.points.size());
      tried.push_back(std::move(t));
    }
    const bool gravity = reference->gravity && current.gravity;
    double best = -1e9;
    for (Tried& t : tried) {
      if (t.points.empty() ||
          static_cast<double>(t.points.size()) < 0.9 * static_cast<double>(most))
        continue;
      const double score = gravity ? (t.pose.R * *reference->gravity).dot(*current.gravity)
                                   : static_cast<double>(t.points.size());
      if (score > best) {
        best = score;
        second = t.pose;
        kept = std::move(t.kept);
        triangulated = std::move(t.points);
      }
    }
    if (static_cast<int>(triangulated.size()) < params.init_points) return false;
    // The map: the first keyframe at the origin, the second one baseline away.
    Features first_features = *reference;
    std::vector<int> first_point(first_features.keypoints.size(), -1);
    std::vector<int> second_point(current.keypoints.size(), -1);
    for (std::size_t k = 0; k < triangulated.size(); ++k) {
      const cv::DMatch& m = matches[static_cast<std::size_t>(kept[k])];
      first_point[static_cast<std::size_t>(m.queryIdx)] = static_cast<int>(points.size());
      second_point[static_cast<std::size_t>(m.trainIdx)] = static_cast<int>(points.size());
      addPoint(triangulated[k], current.descriptors.row(m.trainIdx), current.frame);
    }
    makeKeyframe(first_features, first_point, first, static_cast<int>(triangulated.size()));
    segment.poses.push_back({first_features.frame, first_features.stamp, cameraInMap(first)});
    makeKeyframe(current, second_point, second, static_cast<int>(triangulated.size()));
    segment.poses.push_back({current.frame, current.stamp, cameraInMap(second)});
    last_pose = second;
    map_gravity = first_features.gravity;
    if (map_gravity)
      segment.gravity = Eigen::Vector3d((*map_gravity)[0], (*map_gravity)[1], (*map_gravity)[2]);
    initialised = true;
    reference.reset();
    return true;
  }

  // Matches of the map's points to the current frame's keypoints, guided by the predicted pose:
  // each point projected, the best keypoint within `radius` px of it (Hamming distance under
  // kMaxDistance, better than the second best by the ratio test), each keypoint taken once.
  // trainIdx = the map point, queryIdx = the keypoint.
  std::vector<cv::DMatch> guidedMatches(const Features& current, const CameraPose& predicted,
                                        double radius) {
    constexpr int kMaxDistance = 64;
    const double cell = radius;  // grid cells as wide as the radius: 3 x 3 of them cover it
    // The keypoints by grid cell.
    const int columns = static_cast<int>(std::ceil((2.0 * K(0, 2) + 1.0) / cell)) + 1;
    const int rows = static_cast<int>(std::ceil((2.0 * K(1, 2) + 1.0) / cell)) + 1;
    std::vector<std::vector<int>> grid(static_cast<std::size_t>(columns * rows));
    auto cellOf = [&](double x, double y, int& cx, int& cy) {
      cx = static_cast<int>(std::floor(x / cell));
      cy = static_cast<int>(std::floor(y / cell));
      return cx >= 0 && cy >= 0 && cx < columns && cy < rows;
    };
    for (std::size_t i = 0; i < current.keypoints.size(); ++i) {
      int cx, cy;
      if (cellOf(current.keypoints[i].pt.x, current.keypoints[i].pt.y, cx, cy))
        grid[static_cast<std::size_t>(cy * columns + cx)].push_back(static_cast<int>(i));
    }
    std::vector<cv::DMatch> best_of_keypoint(current.keypoints.size(), cv::DMatch(-1, -1, 1e9f));
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (culled[p] ||
          (params.local_map_frames > 0 && current.frame - point_seen[p] > params.local_map_frames))
        continue;
      cv::Point2d pixel;
      if (!project(predicted, points[p], pixel)) continue;
      int cx, cy;
      if (!cellOf(pixel.x, pixel.y, cx, cy)) continue;
      int best = -1;
      double best_distance = 1e9, second = 1e9;
      for (int gy = cy - 1; gy <= cy + 1; ++gy) {
        for (int gx = cx - 1; gx <= cx + 1; ++gx) {
          if (gx < 0 || gy < 0 || gx >= columns || gy >= rows) continue;
          for (const int i : grid[static_cast<std::size_t>(gy * columns + gx)]) {
            if (cv::norm(current.keypoints[static_cast<std::size_t>(i)].pt - cv::Point2f(pixel)) >
                radius)
              continue;
            const double d = cv::norm(point_descriptors.row(static_cast<int>(p)),
                                      current.descriptors.row(i), cv::NORM_HAMMING);
            if (d < best_distance) {
              second = best_distance;
              best_distance = d;
              best = i;
            } else if (d < second) {
              second = d;
            }
          }
        }
      }
      if (best < 0 || best_distance > kMaxDistance || best_distance > params.ratio_test * second)
        continue;
      cv::DMatch& slot = best_of_keypoint[static_cast<std::size_t>(best)];
      if (best_distance < slot.distance)
        slot = cv::DMatch(best, static_cast<int>(p), static_cast<float>(best_distance));
    }
    std::vector<cv::DMatch> matches;
    for (const cv::DMatch& m : best_of_keypoint)
      if (m.queryIdx >= 0) matches.push_back(m);
    return matches;
  }

  // With gravity known in the map (the first keyframe's) and in this frame: the rotation
  // turned the least that carries the one onto the other (roll and pitch from the IMU, the yaw
  // from PnP), then the translation fitted anew to the inliers with that rotation (linear least
  // squares on the normalised image points). A down camera over a floor sees a near-fronto-
  // parallel plane, where PnP trades a small tilt against a sideways shift (the bas-relief
  // ambiguity) and the trade drifts from frame to frame.
  void levelPose(CameraPose& pose, const cv::Vec3d& gravity, const std::vector<cv::Point3d>& object,
                 const std::vector<cv::Point2d>& image, const std::vector<int>& inliers) const {
    const cv::Vec3d predicted = pose.R * *map_gravity;
    const cv::Vec3d axis = predicted.cross(gravity);
    const double sine = cv::norm(axis), cosine = predicted.dot(gravity);
    if (sine > 1e-12) {
      cv::Matx33d Q;
      cv::Rodrigues(axis * (std::atan2(sine, cosine) / sine), Q);
      pose.R = Q * pose.R;
    }
    cv::Mat A(2 * static_cast<int>(inliers.size()), 3, CV_64F), b(A.rows, 1, CV_64F);
    int row = 0;
    for (const int i : inliers) {
      const cv::Point3d& X3 = object[static_cast<std::size_t>(i)];
      const cv::Vec3d X = pose.R * cv::Vec3d(X3.x, X3.y, X3.z);
      const cv::Point2d& q = image[static_cast<std::size_t>(i)];
      const double x = (q.x - K(0, 2)) / K(0, 0), y = (q.y - K(1, 2)) / K(1, 1);
      A.at<double>(row, 0) = 1, A.at<double>(row, 1) = 0, A.at<double>(row, 2) = -x;
      b.at<double>(row++, 0) = x * X[2] - X[0];
      A.at<double>(row, 0) = 0, A.at<double>(row, 1) = 1, A.at<double>(row, 2) = -y;
      b.at<double>(row++, 0) = y * X[2] - X[1];
    }
    cv::Mat t;
    if (row >= 6 && cv::solve(A, b, t, cv::DECOMP_SVD))
      pose.t = cv::Vec3d(t.at<double>(0, 0), t.at<double>(1, 0), t.at<double>(2, 0));
  }

  static constexpr double kSearchRadius = 20.0;  // px, around a map point's predicted pixel

  bool track(const Features& current) {
    // The predicted pose: the last frame's motion once more (constant velocity).
    CameraPose predicted = last_pose;
    if (have_previous) {
      const cv::Matx33d dR = last_pose.R * previous_pose.R.t();
      const cv::Vec3d dt = last_pose.t - dR * previous_pose.t;
      predicted.R = dR * last_pose.R;
      predicted.t = dR * last_pose.t + dt;
    }
    std::vector<cv::DMatch> matches = guidedMatches(current, predicted, kSearchRadius);
    if (static_cast<int>(matches.size()) < 2 * params.track_points) {
      // The motion changed: from the last pose, searching twice as far.
      predicted = last_pose;
      matches = guidedMatches(current, predicted, 2.0 * kSearchRadius);
    }
    auto lose = [&](const std::string& why) {
      lost = true;
      lost_reason = fmt::format("frame {}: {}", current.frame, why);
      return false;
    };
    if (static_cast<int>(matches.size()) < params.track_points)
      return lose(fmt::format("{} matches with the map", matches.size()));
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    for (const cv::DMatch& m : matches) {
      const cv::Vec3d& p = points[static_cast<std::size_t>(m.trainIdx)];
      object.emplace_back(p[0], p[1], p[2]);
      image.push_back(current.keypoints[static_cast<std::size_t>(m.queryIdx)].pt);
    }
    cv::Vec3d rvec, tvec = predicted.t;
    cv::Rodrigues(predicted.R, rvec);
    std::vector<int> inliers;
    if (!cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, true, 200,
                            static_cast<float>(params.reprojection_error), 0.999, inliers,
                            cv::SOLVEPNP_ITERATIVE) ||
        static_cast<int>(inliers.size()) < params.track_points)
      return lose(fmt::format("PnP keeps {} of {} matches", inliers.size(), matches.size()));
    // Refined on the inliers alone, from the RANSAC pose (Levenberg-Marquardt on the
    // reprojection error; kept only where it lowers it).
    std::vector<cv::Point3d> inlier_object;
    std::vector<cv::Point2d> inlier_image;
    for (const int i : inliers) {
      inlier_object.push_back(object[static_cast<std::size_t>(i)]);
      inlier_image.push_back(image[static_cast<std::size_t>(i)]);
    }
    auto reprojection = [&](const cv::Vec3d& r, const cv::Vec3d& t) {
      std::vector<cv::Point2d> projected;
      cv::projectPoints(inlier_object, r, t, K, cv::noArray(), projected);
      double sum = 0.0;
      for (std::size_t k = 0; k < projected.size(); ++k)
        sum += cv::norm(projected[k] - inlier_image[k]);
      return sum / static_cast<double>(projected.size());
    };
    {
      cv::Mat r(rvec), t(tvec);
      r = r.clone(), t = t.clone();
      cv::solvePnPRefineLM(inlier_object, inlier_image, K, cv::noArray(), r, t);
      const cv::Vec3d refined_r(r), refined_t(t);
      if (reprojection(refined_r, refined_t) < reprojection(rvec, tvec))
        rvec = refined_r, tvec = refined_t;
    }
    CameraPose pose;
    cv::Rodrigues(rvec, pose.R);
    pose.t = tvec;
    // A pose that jumps from the prediction by more than a share of the scene's depth in one
    // frame is a wrong PnP solution (near-planar points allow them), not motion: the frame is
    // skipped, and tracking is lost only after several in a row.
    {
      std::vector<double> depths;
      for (const cv::Point3d& X : inlier_object)
        depths.push_back((pose.R * cv::Vec3d(X) + pose.t)[2]);
      std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
      const double depth = depths[depths.size() / 2];
      const cv::Vec3d centre = -(pose.R.t() * pose.t), expected = -(predicted.R.t() * predicted.t);
      if (!(cv::norm(centre - expected) <= params.max_jump_share * std::abs(depth))) {
        if (++jumps_in_a_row > params.max_skipped_frames)
          return lose(fmt::format("the pose jumps {:.2f} depths in {} frames in a row",
                                  cv::norm(centre - expected) / std::abs(depth), jumps_in_a_row));
        have_previous = false;  // predict from the last good pose next time
        return false;
      }
      jumps_in_a_row = 0;
    }
    if (map_gravity && current.gravity) levelPose(pose, *current.gravity, object, image, inliers);
    for (const int i : inliers) {
      ++segment
            .observations[static_cast<std::size_t>(matches[static_cast<std::size_t>(i)].trainIdx)];
      point_seen[static_cast<std::size_t>(matches[static_cast<std::size_t>(i)].trainIdx)] =
          current.frame;
    }
    previous_pose = last_pose;
    have_previous = true;
    last_pose = pose;
    segment.poses.push_back({current.frame, current.stamp, cameraInMap(pose)});
    const int tracked = static_cast<int>(inliers.size());
    ++frames_since_keyframe;
    // A keyframe when the frame tracks too small a share of what the last one mapped, or few
    // points at all; not twice within kKeyframeSpacing frames (new points need parallax).
    const bool few = tracked < 3 * params.track_points;
    if ((tracked >= params.keyframe_share * keyframe_tracked && !few) ||
        frames_since_keyframe < kKeyframeSpacing)
      return true;

    // A keyframe: the inliers' descriptors refreshed, new points from the last keyframe's
    // unmapped features matched to this frame's unmatched ones.
    std::vector<int> point_of(current.keypoints.size(), -1);
    for (const int i : inliers) {
      const cv::DMatch& m = matches[static_cast<std::size_t>(i)];
      point_of[static_cast<std::size_t>(m.queryIdx)] = m.trainIdx;
      current.descriptors.row(m.queryIdx).copyTo(point_descriptors.row(m.trainIdx));
    }
    std::vector<int> free_keyframe, free_current;
    for (std::size_t i = 0; i < keyframe_point.size(); ++i)
      if (keyframe_point[i] < 0) free_keyframe.push_back(static_cast<int>(i));
    for (std::size_t i = 0; i < point_of.size(); ++i)
      if (point_of[i] < 0) free_current.push_back(static_cast<int>(i));
    cv::Mat a, b;
    for (const int i : free_keyframe) a.push_back(keyframe.descriptors.row(i));
    for (const int i : free_current) b.push_back(current.descriptors.row(i));
    const std::vector<cv::DMatch> fresh = match(a, b);
    std::vector<cv::Point2d> pa, pb;
    for (const cv::DMatch& m : fresh) {
      pa.push_back(keyframe
                       .keypoints[static_cast<std::size_t>(
                           free_keyframe[static_cast<std::size_t>(m.queryIdx)])]
                       .pt);
      pb.push_back(current
                       .keypoints[static_cast<std::size_t>(
                           free_current[static_cast<std::size_t>(m.trainIdx)])]
                       .pt);
    }
    std::vector<int> kept;
    const std::vector<cv::Vec3d> triangulated = triangulate(keyframe_pose, pose, pa, pb, kept);
    for (std::size_t k = 0; k < triangulated.size(); ++k) {
      const cv::DMatch& m = fresh[static_cast<std::size_t>(kept[k])];
      const int keypoint = free_current[static_cast<std::size_t>(m.trainIdx)];
      const int point = static_cast<int>(points.size());
      point_of[static_cast<std::size_t>(keypoint)] = point;
      addPoint(triangulated[k], current.descriptors.row(keypoint), current.frame);
      // The last keyframe saw it too (it was triangulated from there).
      if (!records.empty()) observe(records.back(), point, pa[static_cast<std::size_t>(kept[k])]);
    }
    makeKeyframe(current, point_of, pose, tracked + static_cast<int>(triangulated.size()));
    if (bundleAdjust()) {
      // The tracked frame is this keyframe: carry its adjusted pose on, and the previous
      // frame's with it (the same motion between the two).
      const CameraPose& adjusted = records.back().pose;
      const cv::Matx33d dR = last_pose.R * previous_pose.R.t();
      const cv::Vec3d dt = last_pose.t - dR * previous_pose.t;
      previous_pose.R = dR.t() * adjusted.R;
      previous_pose.t = dR.t() * (adjusted.t - dt);
      last_pose = adjusted;
      keyframe_pose = adjusted;
      segment.poses.back().X_MC = cameraInMap(adjusted);
    }
    return true;
  }
};

MonocularMapper::MonocularMapper(const world::CameraIntrinsics& intrinsics,
                                 const MonocularParams& params)
    : impl_(std::make_unique<Impl>()) {
  params.validate();
  intrinsics.validate();
  impl_->K = cv::Matx33d(intrinsics.fx, 0, intrinsics.cx, 0, intrinsics.fy, intrinsics.cy, 0, 0, 1);
  impl_->params = params;
  impl_->orb = cv::ORB::create(params.features, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                               params.fast_threshold);
}

MonocularMapper::~MonocularMapper() = default;

bool MonocularMapper::addFrame(const world::RenderedFrame& frame, double stamp,
                               const std::optional<Eigen::Vector3d>& gravity) {
  Impl& impl = *impl_;
  const int index = impl.frames++;
  if (impl.lost || frame.width <= 0 || frame.height <= 0) return false;
  const cv::Mat rgb(frame.height, frame.width, CV_8UC3,
                    const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  Features features;
  features.stamp = stamp;
  features.frame = index;
  if (gravity && gravity->norm() > 1e-9) {
    const Eigen::Vector3d g = gravity->normalized();
    features.gravity = cv::Vec3d(g.x(), g.y(), g.z());
  }
  impl.orb->detectAndCompute(grey, cv::noArray(), features.keypoints, features.descriptors);
  if (!impl.initialised) {
    if (!impl.reference) {
      impl.reference = features;
      return false;
    }
    return impl.initialise(features);
  }
  return impl.track(features);
}

bool MonocularMapper::initialised() const { return impl_->initialised; }
bool MonocularMapper::lost() const { return impl_->lost; }
const std::string& MonocularMapper::lostReason() const { return impl_->lost_reason; }
const VisualSegment& MonocularMapper::segment() const { return impl_->segment; }

Similarity alignSimilarity(const std::vector<Eigen::Vector3d>& from,
                           const std::vector<Eigen::Vector3d>& to) {
  if (from.size() != to.size() || from.size() < 3)
    throw std::invalid_argument(fmt::format(
        "alignSimilarity: need 3 or more point pairs ({} and {})", from.size(), to.size()));
  Eigen::Matrix3Xd a(3, from.size()), b(3, to.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = from[i];
    b.col(static_cast<Eigen::Index>(i)) = to[i];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(a, b, true);
  Similarity out;
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  out.scale = std::cbrt(sR.determinant());
  out.rotation = sR / out.scale;
  out.translation = T.topRightCorner<3, 1>();
  return out;
}

Eigen::Isometry3d mavCameraInWorld(const Eigen::Isometry3d& T_UGVcam_World,
                                   const Eigen::Isometry3d& T_Marker_UGVcam,
                                   const Eigen::Isometry3d& T_MAVcam_Marker) {
  return T_UGVcam_World * T_Marker_UGVcam * T_MAVcam_Marker;
}

ScaleEstimate estimateScale(const std::vector<Eigen::Vector3d>& visual,
                            const std::vector<Eigen::Vector3d>& world, double min_baseline) {
  if (visual.size() != world.size())
    throw std::invalid_argument(fmt::format("estimateScale: {} visual and {} world positions",
                                            visual.size(), world.size()));
  // The pairs: each instant with the next one far enough away in the world.
  std::vector<std::pair<double, double>> pairs;  // (|dv|, |dw|)
  std::size_t k = 0;
  for (std::size_t j = 1; j < world.size(); ++j) {
    const double dw = (world[j] - world[k]).norm();
    if (dw < min_baseline) continue;
    const double dv = (visual[j] - visual[k]).norm();
    if (dv > 1e-12) pairs.emplace_back(dv, dw);
    k = j;
  }
  ScaleEstimate out;
  if (pairs.empty()) return out;
  using world::median;
  std::vector<double> ratios, deviations;
  for (const auto& [dv, dw] : pairs) ratios.push_back(dw / dv);
  const double centre = median(ratios);
  for (const double r : ratios) deviations.push_back(std::abs(r - centre));
  const double mad = 1.4826 * median(deviations);
  double numerator = 0.0, denominator = 0.0;
  std::vector<double> kept;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (mad > 0.0 && std::abs(ratios[i] - centre) > 3.0 * mad) {
      ++out.rejected;
      continue;
    }
    numerator += pairs[i].first * pairs[i].second;
    denominator += pairs[i].first * pairs[i].first;
    kept.push_back(ratios[i]);
    ++out.pairs;
  }
  out.scale = denominator > 0.0 ? numerator / denominator : 0.0;
  if (out.scale > 0.0) {
    std::vector<double> spread;
    const double kept_median = median(kept);
    for (const double r : kept) spread.push_back(std::abs(r - kept_median));
    out.spread = median(spread) / out.scale;
  }
  return out;
}

}  // namespace ugvmav::planner
