#include "planner/map_fusion.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

// PCL's ICP templates, instantiated here, trip GCC 12's -Warray-bounds inside Eigen's SSE loads
// of a 3-float vector (PCL's own code, not this file's).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_2D.h>

namespace ugvmav::planner {
namespace {

// Mean and principal axis (unit eigenvector of the largest eigenvalue) of 2D points, and that
// eigenvalue (the variance along it, m²); the second eigenvalue in `minor`.
void principal(const std::vector<Eigen::Vector2d>& points, Eigen::Vector2d& mean,
               Eigen::Vector2d& axis, double& major, double& minor) {
  mean.setZero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const auto& p : points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  axis = solver.eigenvectors().col(1);  // eigenvalues ascending
  major = solver.eigenvalues()(1);
  minor = solver.eigenvalues()(0);
}

}  // namespace

Similarity PlanarAlignment::similarity() const {
  Similarity out;
  out.scale = scale;
  out.rotation = Eigen::AngleAxisd(rotation, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector2d shift =
      to_mean - scale * Eigen::Rotation2Dd(rotation).toRotationMatrix() * from_mean;
  out.translation = Eigen::Vector3d(shift.x(), shift.y(), 0.0);
  return out;
}

PlanarAlignment alignPca(const std::vector<Eigen::Vector3d>& a,
                         const std::vector<Eigen::Vector2d>& b, PcaScale scale) {
  if (a.size() < 3 || b.size() < 3)
    throw std::invalid_argument(fmt::format(
        "alignPca: need 3 or more points in each cloud ({} and {})", a.size(), b.size()));
  std::vector<Eigen::Vector2d> flat;
  flat.reserve(a.size());
  for (const auto& p : a) flat.push_back(p.head<2>());
  PlanarAlignment out;
  Eigen::Vector2d axis_a, axis_b;
  double major_a, minor_a, major_b, minor_b;
  principal(flat, out.from_mean, axis_a, major_a, minor_a);
  principal(b, out.to_mean, axis_b, major_b, minor_b);
  if (!(major_a > 1e-12 && major_b > 1e-12))
    throw std::invalid_argument("alignPca: a cloud has no extent in the plane");
  // θ = arccos(v_a1ᵀ v_b1), signed, and of ±v_b1 the one that turns A the least.
  double theta = std::atan2(axis_b.y(), axis_b.x()) - std::atan2(axis_a.y(), axis_a.x());
  while (theta > M_PI / 2) theta -= M_PI;
  while (theta <= -M_PI / 2) theta += M_PI;
  out.rotation = theta;
  const double ratio = major_b / major_a;
  out.scale = scale == PcaScale::EigenvalueRatio ? ratio : std::sqrt(ratio);
  return out;
}

Similarity refineIcp(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector2d>& b,
                     const Similarity& initial, bool& converged, int iterations,
                     double max_distance) {
  converged = false;
  if (a.size() < 3 || b.size() < 3) return initial;
  pcl::PointCloud<pcl::PointXYZ>::Ptr source(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::PointXYZ>::Ptr target(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : a) {
    const Eigen::Vector3d q = initial.apply(p);
    source->push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()), 0.0f));
  }
  for (const auto& p : b)
    target->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.0f));
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setTransformationEstimation(
      pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>::Ptr(
          new pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>));
  icp.setInputSource(source);
  icp.setInputTarget(target);
  icp.setMaximumIterations(iterations);
  icp.setMaxCorrespondenceDistance(max_distance);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned);
  if (!icp.hasConverged()) return initial;
  converged = true;
  const Eigen::Matrix4d T = icp.getFinalTransformation().cast<double>();
  // The planar correction (rotation about z, shift in x, y) after the initial similarity.
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  correction.topLeftCorner<2, 2>() = T.topLeftCorner<2, 2>();
  Similarity out = initial;
  out.rotation = correction * initial.rotation;
  out.translation = correction * initial.translation + Eigen::Vector3d(T(0, 3), T(1, 3), 0.0);
  return out;
}

std::vector<Eigen::Vector2d> unknownRegionNear(const GridCells& grid, const Eigen::Vector2d& point,
                                               double reach, bool with_outline) {
  std::vector<Eigen::Vector2d> region;
  if (grid.width <= 0 || grid.height <= 0 || grid.resolution <= 0.0) return region;
  // The seed: the unknown cell nearest the point within reach.
  int cx = 0, cy = 0;
  grid.cellOf(point, cx, cy);
  const int cells = static_cast<int>(std::ceil(reach / grid.resolution));
  int seed = -1;
  double nearest = std::numeric_limits<double>::infinity();
  for (int row = std::max(0, cy - cells); row <= std::min(grid.height - 1, cy + cells); ++row) {
    for (int column = std::max(0, cx - cells); column <= std::min(grid.width - 1, cx + cells);
         ++column) {
      if (grid.at(column, row) != -1) continue;
      const double d = (grid.centre(column, row) - point).norm();
      if (d <= reach && d < nearest) nearest = d, seed = row * grid.width + column;
    }
  }
  if (seed < 0) return region;
  std::vector<char> seen(grid.state.size(), 0);
  std::vector<int> stack = {seed};
  seen[static_cast<std::size_t>(seed)] = 1;
  while (!stack.empty()) {
    const int cell = stack.back();
    stack.pop_back();
    const int column = cell % grid.width, row = cell / grid.width;
    region.push_back(grid.centre(column, row));
    const int next[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& step : next) {
      const int c = column + step[0], r = row + step[1];
      if (c < 0 || r < 0 || c >= grid.width || r >= grid.height) continue;
      const int index = r * grid.width + c;
      if (seen[static_cast<std::size_t>(index)]) continue;
      const signed char state = grid.at(c, r);
      if (state == -1) {
        seen[static_cast<std::size_t>(index)] = 1;
        stack.push_back(index);
      } else if (with_outline && state == 1) {
        seen[static_cast<std::size_t>(index)] = 1;
        region.push_back(grid.centre(c, r));  // on the outline: not grown from
      }
    }
  }
  return region;
}

}  // namespace ugvmav::planner
