// Map fusion (the paper's Section V, issue 23): a scaled aerial cloud aligned onto the points of
// the occupancy grid's region it should cover, by the paper's PCA method (the rotation from the
// principal eigenvectors, the scale from their eigenvalues, the translation from the means, all
// in the grid's plane), optionally refined by ICP (PCL). No PCL type leaves the .cpp.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "planner/monocular_mapping.hpp"

namespace ugvmav::planner {

/// How the PCA method's scale is taken from the principal eigenvalues λ₁ (variances, m²) of the
/// two clouds.
enum class PcaScale {
  EigenvalueRatio,  ///< the paper's s* = λ_b1 / λ_a1 (a ratio of squared lengths)
  DeviationRatio    ///< s* = sqrt(λ_b1 / λ_a1): the ratio of the spreads, lengths over lengths
};

/// The result of the PCA alignment of A onto B in the plane: x' y' = s R(θ) (x y - ā) + b̄,
/// z' = s z (heights scale with the map).
struct PlanarAlignment {
  double rotation = 0.0;  ///< θ, rad, counter-clockwise, in (-π/2, π/2]
  double scale = 1.0;
  Eigen::Vector2d from_mean = Eigen::Vector2d::Zero(), to_mean = Eigen::Vector2d::Zero();  ///< ā, b̄
  Similarity similarity() const;  ///< as a 3D similarity
};

/// The paper's fusion: A's points (the aerial cloud, m) and B's (samples of the grid's region,
/// m) projected on the floor plane; θ between their principal eigenvectors (of the two signs of
/// an eigenvector, the smaller rotation: A is already in the world frame up to its errors), the
/// scale by `scale`, the translation joining the means. Needs 3 points in each, not all on a
/// line (else std::invalid_argument).
PlanarAlignment alignPca(const std::vector<Eigen::Vector3d>& a,
                         const std::vector<Eigen::Vector2d>& b,
                         PcaScale scale = PcaScale::DeviationRatio);

/// A planar correction of `initial` by ICP both ways: each iteration pairs every point of A
/// (after `initial` and the correction so far) with its nearest of B, and every point of B with
/// its nearest of A, within `max_distance` m, and fits the correction to the pairs by Eigen's
/// Umeyama (a similarity with `with_scale`, else a rigid motion; in the plane, the heights
/// scaled with it). A cloud inside a filled region has each point on a cell already, so ICP one
/// way cannot centre or size it; B's points pull it over the cells it leaves out. Returns the
/// corrected similarity; `converged`: whether it settled within `iterations`.
Similarity refineSymmetric(const std::vector<Eigen::Vector3d>& a,
                           const std::vector<Eigen::Vector2d>& b, const Similarity& initial,
                           bool with_scale, bool& converged, int iterations = 50,
                           double max_distance = 0.3);

/// An occupancy grid as its map image holds it (map.pgm with map.yaml): each cell's state,
/// rows from the lowest y up.
struct GridCells {
  int width = 0, height = 0;
  double resolution = 0.05;                          ///< m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world position of cell (0, 0)'s corner, m
  std::vector<signed char> state;                    ///< -1 unknown, 0 free, 1 occupied
  signed char at(int column, int row) const {
    return state[static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(column)];
  }
  Eigen::Vector2d centre(int column, int row) const {
    return origin + resolution * Eigen::Vector2d(column + 0.5, row + 0.5);
  }
  /// The cell a floor point (world, m) falls in, set even when it lies off the grid; returns
  /// whether it lies on it.
  bool cellOf(const Eigen::Vector2d& point, int& column, int& row) const {
    const Eigen::Vector2d local = (point - origin) / resolution;
    column = static_cast<int>(std::floor(local.x()));
    row = static_cast<int>(std::floor(local.y()));
    return column >= 0 && row >= 0 && column < width && row < height;
  }
  /// Row-by-row index of a cell on the grid.
  std::size_t index(int column, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(column);
  }
};

/// The paper's region for a cloud: the cell centres (m) of the 4-connected unknown region of
/// the grid nearest `point` (its cell, else the nearest unknown cell within `reach` m); empty
/// when there is none. With `with_outline`, also the occupied cells 4-adjacent to the region: a
/// solid desk's outline as the LRF mapped it round its unknown inside, so that the region spans
/// the whole top the aerial cloud sees.
std::vector<Eigen::Vector2d> unknownRegionNear(const GridCells& grid, const Eigen::Vector2d& point,
                                               double reach, bool with_outline = false);

}  // namespace ugvmav::planner
