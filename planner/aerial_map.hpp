// The aerial map: a shared point cloud of what active MAVs' downward depth sensors see above the
// floor, placed with each MAV's estimated pose, down-sampled (voxel grid), split into blobs
// (Euclidean clustering) whose contours give the MAV frontiers. PCL stays inside the .cpp.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <unordered_map>
#include <vector>

#include "planner/frontiers.hpp"
#include "planner/occupancy_grid.hpp"
#include "sensors/depth.hpp"

namespace ugvmav::planner {

/// Aerial cloud settings. Lengths in m.
struct AerialParams {
  double floor_margin = 0.1;       ///< points at or below floor + this are floor, not cloud
  double voxel_size = 0.05;        ///< VoxelGrid leaf size
  double cluster_tolerance = 0.1;  ///< Euclidean clustering distance
  int min_cluster_points = 4;      ///< smaller blobs are noise
  double contour_cell = 0.2;       ///< cell of the binary blob grid whose contour is traced
  /// Passive MAVs' depth detection: a cell counts as an elevated mark when one frame puts at
  /// least passive_min_points points in it, all within passive_flatness of each other in
  /// height and at least passive_height above the floor (a flat top, not a wall face), and
  /// spanning the cell's centre on both axes (a cell half in the wall behind a desk is none).
  double passive_height = 0.2;
  double passive_flatness = 0.05;
  int passive_min_points = 3;
  void validate() const;
};

/// One blob of the aerial cloud.
struct AerialBlob {
  std::vector<Eigen::Vector3f> points;  ///< world, m
  /// The outer contours of the blob's binary grid (contour_cell sized cells): per contour the
  /// cell centres in order around a closed loop, world, m.
  std::vector<std::vector<Eigen::Vector2d>> contours;
};

/// The shared aerial map. Per cell of the occupancy grid's geometry it also keeps what has been
/// seen from above (any depth point, floor included) and the highest cloud point.
class AerialMap {
 public:
  AerialMap(const OccupancyGrid& grid, const AerialParams& params);

  const AerialParams& params() const { return params_; }
  /// Adds one depth frame taken from optical pose X_WC (the MAV's estimated pose, world):
  /// points on robots are skipped, those above floor + floor_margin join the cloud, voxel
  /// down-sampled (PCL VoxelGrid on the frame; each leaf's point is the running mean of the
  /// frames' centroids in it). Returns the number of raw points that joined.
  std::size_t addFrame(const sensors::DepthCloud& cloud, const Eigen::Isometry3d& X_WC);
  /// The down-sampled cloud, world, m.
  const std::vector<Eigen::Vector3f>& points() const { return cloud_; }
  std::size_t size() const { return cloud_.size(); }

  /// True when a depth point (floor or above) has fallen in the cell: mapped from above.
  bool seen(int column, int row) const { return seen_[index(column, row)] != 0; }
  /// Marks a cell seen from above: a depth return fell in it (floor, top or face).
  void markSeen(int column, int row) { seen_[index(column, row)] = 1; }
  /// Marks a cell seen from above and found too close to measure: a frame showed nothing
  /// straight below the MAV there (a top closer than the depth sensor's minimum range).
  void markTooClose(int column, int row) {
    seen_[index(column, row)] = 1;
    too_close_[index(column, row)] = 1;
  }
  /// Raises the cell's top to `height` (m) when it is higher than the top held: a surface
  /// sampled there without a cloud point in the cell (the camera's views, TeamMap::addCameraMap).
  void raiseTop(int column, int row, float height) {
    float& top = top_[index(column, row)];
    top = std::max(top, height);
  }
  /// True when a frame found the cell's top too close to measure (markTooClose).
  bool tooClose(int column, int row) const { return too_close_[index(column, row)] != 0; }
  /// Highest cloud point over the cell, m; -infinity when none.
  float top(int column, int row) const { return top_[index(column, row)]; }
  /// True when a cloud point (above the floor margin) lies over the cell.
  bool hasTop(int column, int row) const {
    return top_[index(column, row)] > -std::numeric_limits<float>::infinity();
  }

  /// The blobs of the down-sampled cloud (Euclidean clustering), largest first, each with its
  /// traced contour; clustered again only when points were added since the last call.
  const std::vector<AerialBlob>& blobs();

  /// The seen cells as a row-by-row mask.
  std::vector<char> seenMask() const { return std::vector<char>(seen_.begin(), seen_.end()); }

  /// Merges another team's aerial map over the same grid: seen and too-close cells united, per cell
  /// the higher top; per voxel leaf the other's point where this map has none, and where both have
  /// one the point made from more frames (a copy merged back changes nothing). The blobs are
  /// clustered again on the next blobs(). Throws std::invalid_argument for another geometry.
  void mergeFrom(const AerialMap& other);

  /// Writes the down-sampled cloud as a binary PCD file (x y z float), atomically.
  void writePcd(const std::filesystem::path& path) const;

 private:
  std::size_t index(int column, int row) const {
    return static_cast<std::size_t>(row) * width_ + column;
  }
  AerialParams params_;
  Eigen::Vector2d origin_;
  double resolution_;
  int width_, height_;
  struct Leaf {
    std::size_t index;  // into cloud_
    int frames;         // frames whose centroid fell in this leaf
  };
  std::vector<Eigen::Vector3f> cloud_;  // down-sampled
  std::unordered_map<std::int64_t, Leaf> leaves_;
  std::vector<std::uint8_t> seen_, too_close_;
  std::vector<float> top_;
  std::vector<AerialBlob> blobs_;
  bool blobs_valid_ = false;
};

/// MAV frontiers: the contour cells of the blobs that border cells not yet explored from above
/// (set in `unexplored`, row by row over `grid`: see unexploredFromAbove) within one contour
/// cell; runs of them along a contour are cut into pieces of `cluster_length` m, one candidate per
/// piece at its middle, facing the unexplored cells and moved `footprint` / 2 towards them when
/// that lands on an unexplored cell; gain = unexplored area within `footprint` m of it, m².
/// Candidates without gain are left out.
std::vector<Candidate> mavCandidates(const OccupancyGrid& grid,
                                     const std::vector<AerialBlob>& blobs,
                                     const std::vector<char>& unexplored, double contour_cell,
                                     double footprint, double cluster_length);

/// Cells that a passive MAV's depth frame (optical pose X_WC, world) shows as flat tops well
/// above the floor (see AerialParams), as cells of `grid`.
std::vector<Cell> passiveDepthMarks(const OccupancyGrid& grid, const sensors::DepthCloud& cloud,
                                    const Eigen::Isometry3d& X_WC, const AerialParams& params);

}  // namespace ugvmav::planner
