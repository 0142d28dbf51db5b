#include "planner/map_fusion.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>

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

Similarity refineSymmetric(const std::vector<Eigen::Vector3d>& a,
                           const std::vector<Eigen::Vector2d>& b, const Similarity& initial,
                           bool with_scale, bool& converged, int iterations, double max_distance) {
  converged = false;
  if (a.size() < 3 || b.size() < 3) return initial;
  // The correction after `initial`, fitted on A's points as `initial` places them.
  std::vector<Eigen::Vector2d> from;
  for (const auto& p : a) from.push_back(initial.apply(p).head<2>());
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();  // 2D homogeneous
  const double limit = max_distance * max_distance;
  auto nearest = [](const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& set,
                    double& best) {
    std::size_t at = 0;
    best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < set.size(); ++k) {
      const double d = (set[k] - q).squaredNorm();
      if (d < best) best = d, at = k;
    }
    return at;
  };
  for (int iteration = 0; iteration < iterations; ++iteration) {
    std::vector<Eigen::Vector2d> moved(from.size());
    for (std::size_t i = 0; i < from.size(); ++i)
      moved[i] = (correction * from[i].homogeneous()).head<2>();
    std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (index in A, index in B)
    double d = 0.0;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      const std::size_t j = nearest(moved[i], b, d);
      if (d <= limit) pairs.emplace_back(i, j);
    }
    for (std::size_t j = 0; j < b.size(); ++j) {
      const std::size_t i = nearest(b[j], moved, d);
      if (d <= limit) pairs.emplace_back(i, j);
    }
    if (pairs.size() < 3) return initial;
    // (Dynamic-size matrices: with Matrix2Xd, GCC 12 warns about Eigen's own SSE stores.)
    Eigen::MatrixXd source(2, static_cast<Eigen::Index>(pairs.size())),
        target(2, static_cast<Eigen::Index>(pairs.size()));
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      source.col(static_cast<Eigen::Index>(k)) = from[pairs[k].first];
      target.col(static_cast<Eigen::Index>(k)) = b[pairs[k].second];
    }
    const Eigen::Matrix3d next = Eigen::umeyama(source, target, with_scale);  // 3 x 3
    const double change = (next - correction).norm();
    correction = next;
    if (change < 1e-7) {
      converged = true;
      break;
    }
  }
  // initial, then x -> s R x + t in the plane (heights scaled by s as the similarity does).
  const double scale =
      with_scale ? std::sqrt(std::abs(correction.topLeftCorner<2, 2>().determinant())) : 1.0;
  Similarity step;
  step.scale = scale;
  step.rotation.topLeftCorner<2, 2>() = correction.topLeftCorner<2, 2>() / scale;
  step.translation = Eigen::Vector3d(correction(0, 2), correction(1, 2), 0.0);
  return compose(step, initial);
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
