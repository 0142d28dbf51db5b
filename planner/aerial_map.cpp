#include "planner/aerial_map.hpp"

#include <fmt/format.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <system_error>

#include "planner/elevated_map.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::planner {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const std::vector<Eigen::Vector3f>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const Eigen::Vector3f& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

// The outer contours of a set of points projected into a binary grid of `cell` m cells: per
// contour the centres of its cells in order, a closed loop (OpenCV's border following on the
// padded grid).
std::vector<std::vector<Eigen::Vector2d>> traceContours(const std::vector<Eigen::Vector3f>& points,
                                                        double cell) {
  Eigen::Vector2d lower(std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity());
  Eigen::Vector2d upper = -lower;
  for (const Eigen::Vector3f& p : points) {
    lower = lower.cwiseMin(p.head<2>().cast<double>());
    upper = upper.cwiseMax(p.head<2>().cast<double>());
  }
  lower -= Eigen::Vector2d::Constant(cell);  // one empty cell of padding on each side
  const int columns = static_cast<int>(std::floor((upper.x() - lower.x()) / cell)) + 2;
  const int rows = static_cast<int>(std::floor((upper.y() - lower.y()) / cell)) + 2;
  cv::Mat image = cv::Mat::zeros(rows, columns, CV_8UC1);
  for (const Eigen::Vector3f& p : points) {
    const int column = static_cast<int>(std::floor((p.x() - lower.x()) / cell));
    const int row = static_cast<int>(std::floor((p.y() - lower.y()) / cell));
    image.at<std::uint8_t>(row, column) = 255;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(image, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<std::vector<Eigen::Vector2d>> result;
  for (const auto& contour : contours) {
    std::vector<Eigen::Vector2d> loop;
    for (const cv::Point& point : contour)
      loop.push_back(lower + cell * Eigen::Vector2d(point.x + 0.5, point.y + 0.5));
    result.push_back(std::move(loop));
  }
  return result;
}

}  // namespace

void AerialParams::validate() const {
  using world::checkRange;
  using world::Range;
  checkRange("planner.aerial.floor_margin", floor_margin, Range::closedOpen(0, 2));
  checkRange("planner.aerial.voxel_size", voxel_size, Range::closed(0.005, 1));
  checkRange("planner.aerial.cluster_tolerance", cluster_tolerance, Range::openClosed(0, 2));
  checkRange("planner.aerial.min_cluster_points", min_cluster_points,
             Range::closedOpen(1, 1000000));
  checkRange("planner.aerial.contour_cell", contour_cell, Range::closed(0.01, 2));
  checkRange("planner.aerial.passive_height", passive_height, Range::open(0, 5));
  checkRange("planner.aerial.passive_flatness", passive_flatness, Range::open(0, 1));
  checkRange("planner.aerial.passive_min_points", passive_min_points, Range::closedOpen(1, 10000));
}

void AerialMap::mergeFrom(const AerialMap& other) {
  if (other.width_ != width_ || other.height_ != height_ || !other.origin_.isApprox(origin_) ||
      other.resolution_ != resolution_)
    throw std::invalid_argument("AerialMap::mergeFrom: maps of another geometry");
  for (std::size_t i = 0; i < seen_.size(); ++i) {
    seen_[i] = seen_[i] || other.seen_[i];
    too_close_[i] = too_close_[i] || other.too_close_[i];
    top_[i] = std::max(top_[i], other.top_[i]);
  }
  // The other's leaves in the order of its cloud, so that the merged cloud's order does not
  // depend on the hash table's.
  std::vector<std::pair<std::size_t, std::int64_t>> order;
  order.reserve(other.leaves_.size());
  for (const auto& [key, leaf] : other.leaves_) order.emplace_back(leaf.index, key);
  std::sort(order.begin(), order.end());
  for (const auto& [their_index, key] : order) {
    const Leaf& theirs = other.leaves_.at(key);
    auto [found, inserted] = leaves_.try_emplace(key, Leaf{cloud_.size(), theirs.frames});
    if (inserted) {
      cloud_.push_back(other.cloud_[their_index]);
    } else if (theirs.frames > found->second.frames) {
      cloud_[found->second.index] = other.cloud_[their_index];
      found->second.frames = theirs.frames;
    }
  }
  blobs_valid_ = false;
}

AerialMap::AerialMap(const OccupancyGrid& grid, const AerialParams& params)
    : params_(params),
      origin_(grid.origin()),
      resolution_(grid.resolution()),
      width_(grid.width()),
      height_(grid.height()),
      seen_(static_cast<std::size_t>(grid.width()) * grid.height(), 0),
      too_close_(seen_.size(), 0),
      top_(seen_.size(), -std::numeric_limits<float>::infinity()) {
  params_.validate();
}

std::size_t AerialMap::addFrame(const sensors::DepthCloud& cloud, const Eigen::Isometry3d& X_WC) {
  std::size_t added = 0;
  std::vector<Eigen::Vector3f> frame;
  frame.reserve(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (i < cloud.robot_hit.size() && cloud.robot_hit[i] >= 0) continue;
    const Eigen::Vector3d point = X_WC * cloud.points[i];
    const Eigen::Vector2d cell = (point.head<2>() - origin_) / resolution_;
    const int column = static_cast<int>(std::floor(cell.x()));
    const int row = static_cast<int>(std::floor(cell.y()));
    if (column < 0 || row < 0 || column >= width_ || row >= height_) continue;
    seen_[index(column, row)] = 1;
    if (point.z() <= params_.floor_margin) continue;
    float& top = top_[index(column, row)];
    top = std::max(top, static_cast<float>(point.z()));
    frame.push_back(point.cast<float>());
    ++added;
  }
  if (added == 0) return 0;
  blobs_valid_ = false;
  // The frame's points are voxel-filtered on their own (PCL VoxelGrid: one centroid per
  // occupied leaf); each centroid joins the cloud point of its leaf as a running mean over the
  // frames that saw the leaf, or starts one. Per frame, so the cloud does not depend on when
  // anyone looked at it.
  const auto input = toPcl(frame);
  pcl::PointCloud<pcl::PointXYZ> output;
  pcl::VoxelGrid<pcl::PointXYZ> voxels;
  voxels.setInputCloud(input);
  const float leaf = static_cast<float>(params_.voxel_size);
  voxels.setLeafSize(leaf, leaf, leaf);
  voxels.filter(output);
  for (const pcl::PointXYZ& p : output) {
    const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x / leaf));
    const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y / leaf));
    const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z / leaf));
    const std::int64_t key = (x & 0x1FFFFF) | ((y & 0x1FFFFF) << 21) | ((z & 0x1FFFFF) << 42);
    const Eigen::Vector3f centroid(p.x, p.y, p.z);
    auto [found, inserted] = leaves_.try_emplace(key, Leaf{cloud_.size(), 1});
    if (inserted) {
      cloud_.push_back(centroid);
      continue;
    }
    Leaf& held = found->second;
    ++held.frames;
    cloud_[held.index] += (centroid - cloud_[held.index]) / static_cast<float>(held.frames);
  }
  return added;
}

const std::vector<AerialBlob>& AerialMap::blobs() {
  if (blobs_valid_) return blobs_;
  blobs_valid_ = true;
  std::vector<AerialBlob>& result = blobs_;
  result.clear();
  if (cloud_.empty()) return result;
  const auto input = toPcl(cloud_);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(input);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(params_.cluster_tolerance);
  extraction.setMinClusterSize(params_.min_cluster_points);
  extraction.setMaxClusterSize(std::numeric_limits<int>::max());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(input);
  std::vector<pcl::PointIndices> clusters;
  extraction.extract(clusters);
  for (const pcl::PointIndices& cluster : clusters) {
    AerialBlob blob;
    blob.points.reserve(cluster.indices.size());
    for (const int i : cluster.indices) blob.points.push_back(cloud_[static_cast<std::size_t>(i)]);
    blob.contours = traceContours(blob.points, params_.contour_cell);
    result.push_back(std::move(blob));
  }
  return result;
}

void AerialMap::writePcd(const std::filesystem::path& path) const {
  const auto cloud = toPcl(cloud_);
  // PCL refuses to write an empty cloud; the header-only file is written as text then.
  if (cloud->empty()) {
    world::writeFileAtomically(
        path,
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
        "TYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\n"
        "DATA ascii\n");
    return;
  }
  // PCL's binary PCD layout (pcl::PCDWriter::writeBinary): PCL's own header, then each point's
  // fields packed. Written here rather than by PCDWriter, whose library (pcl_io) loads VTK.
  std::string contents = pcl::PCDWriter::generateHeader<pcl::PointXYZ>(*cloud) + "DATA binary\n";
  const std::size_t header_bytes = contents.size();
  contents.resize(header_bytes + cloud->size() * 3 * sizeof(float));
  char* out = contents.data() + header_bytes;
  for (const pcl::PointXYZ& point : *cloud) {
    const float fields[3] = {point.x, point.y, point.z};
    std::memcpy(out, fields, sizeof fields);
    out += sizeof fields;
  }
  world::writeFileAtomically(path, contents);
}

std::vector<Candidate> mavCandidates(const OccupancyGrid& grid,
                                     const std::vector<AerialBlob>& blobs,
                                     const std::vector<char>& unexplored, double contour_cell,
                                     double footprint, double cluster_length) {
  std::vector<Candidate> candidates;
  const double reach = contour_cell;  // the contour cell and half of each neighbour
  const int reach_cells = static_cast<int>(std::ceil(reach / grid.resolution()));
  const std::size_t piece = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(cluster_length / contour_cell)));
  auto unmappedAt = [&](int column, int row) {
    return column >= 0 && row >= 0 && column < grid.width() && row < grid.height() &&
           unexplored[static_cast<std::size_t>(row) * grid.width() + column];
  };
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    for (const std::vector<Eigen::Vector2d>& contour : blobs[b].contours) {
      const std::size_t n = contour.size();
      // Per contour cell: the summed offset towards the unexplored cells next to it (zero: none).
      std::vector<Eigen::Vector2d> towards(n, Eigen::Vector2d::Zero());
      std::vector<char> frontier(n, 0);
      for (std::size_t k = 0; k < n; ++k) {
        int column = 0, row = 0;
        if (!grid.cellOf(contour[k], column, row)) continue;
        for (int dy = -reach_cells; dy <= reach_cells; ++dy) {
          for (int dx = -reach_cells; dx <= reach_cells; ++dx) {
            if (!unmappedAt(column + dx, row + dy)) continue;
            const Eigen::Vector2d centre = grid.centre(column + dx, row + dy);
            const Eigen::Vector2d offset = centre - contour[k];
            if (offset.cwiseAbs().maxCoeff() > reach) continue;
            frontier[k] = 1;
            towards[k] += offset;
          }
        }
      }
      // Runs of frontier cells along the closed contour (a run may wrap past its first cell:
      // start after a cell that is not frontier), cut into pieces.
      std::size_t first = 0;
      while (first < n && frontier[first]) ++first;
      first = first == n ? 0 : (first + 1) % n;
      for (std::size_t step = 0; step < n;) {
        if (!frontier[(first + step) % n]) {
          ++step;
          continue;
        }
        std::size_t length = 0;
        while (step + length < n && frontier[(first + step + length) % n] && length < piece)
          ++length;
        const std::size_t middle = (first + step + length / 2) % n;
        Eigen::Vector2d direction = Eigen::Vector2d::Zero();
        for (std::size_t i = 0; i < length; ++i) direction += towards[(first + step + i) % n];
        step += length;
        if (direction.norm() < 1e-9) continue;
        direction.normalize();
        Candidate candidate;
        candidate.kind = CandidateKind::Mav;
        candidate.frontier = static_cast<int>(b);
        candidate.yaw = std::atan2(direction.y(), direction.x());
        candidate.position = contour[middle];
        const Eigen::Vector2d shifted = contour[middle] + 0.5 * footprint * direction;
        int column = 0, row = 0;
        if (grid.cellOf(shifted, column, row) && unmappedAt(column, row)) {
          candidate.position = shifted;
        }
        candidate.gain = unmappedArea(grid, unexplored, candidate.position, footprint);
        if (candidate.gain > 0.0) candidates.push_back(candidate);
      }
    }
  }
  return candidates;
}

std::vector<Cell> passiveDepthMarks(const OccupancyGrid& grid, const sensors::DepthCloud& cloud,
                                    const Eigen::Isometry3d& X_WC, const AerialParams& params) {
  params.validate();
  struct Heights {
    float low = std::numeric_limits<float>::infinity();
    float high = -std::numeric_limits<float>::infinity();
    int count = 0;
    // The points' extent within the cell, world, m.
    Eigen::Vector2d lower = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d upper = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
  };
  // The points' cells, then their heights gathered in a dense window over those cells, read
  // row by row (ordered, deterministic).
  std::vector<std::pair<int, int>> at(cloud.points.size(), {-1, -1});  // (column, row), -1: none
  std::vector<Eigen::Vector3d> world_points(cloud.points.size());
  int first_column = std::numeric_limits<int>::max(), first_row = first_column;
  int last_column = -1, last_row = -1;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (i < cloud.robot_hit.size() && cloud.robot_hit[i] >= 0) continue;
    world_points[i] = X_WC * cloud.points[i];
    int column = 0, row = 0;
    if (!grid.cellOf(world_points[i].head<2>(), column, row)) continue;
    at[i] = {column, row};
    first_column = std::min(first_column, column);
    last_column = std::max(last_column, column);
    first_row = std::min(first_row, row);
    last_row = std::max(last_row, row);
  }
  std::vector<Cell> marks;
  if (last_column < 0) return marks;
  const std::size_t window_columns = static_cast<std::size_t>(last_column - first_column + 1);
  std::vector<Heights> cells(window_columns * static_cast<std::size_t>(last_row - first_row + 1));
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (at[i].first < 0) continue;
    const Eigen::Vector3d& point = world_points[i];
    Heights& heights = cells[static_cast<std::size_t>(at[i].second - first_row) * window_columns +
                             static_cast<std::size_t>(at[i].first - first_column)];
    heights.low = std::min(heights.low, static_cast<float>(point.z()));
    heights.high = std::max(heights.high, static_cast<float>(point.z()));
    heights.lower = heights.lower.cwiseMin(point.head<2>());
    heights.upper = heights.upper.cwiseMax(point.head<2>());
    ++heights.count;
  }
  for (std::size_t w = 0; w < cells.size(); ++w) {
    const Heights& heights = cells[w];
    if (heights.count == 0) continue;
    const std::pair<int, int> key{first_row + static_cast<int>(w / window_columns),
                                  first_column + static_cast<int>(w % window_columns)};
    // The top's points must span the cell's centre on both axes (their bounding box holds it),
    // where the ground truth decides what a cell is: a cell half under a desk's straight edge
    // and half in the wall behind it gets the top's points on one side only, and is left out (it
    // would put a wall cell in the elevated region). A top cut diagonally across the cell can
    // still span its centre with the centre outside it.
    const Eigen::Vector2d centre = grid.centre(key.second, key.first);
    const bool over_centre = (heights.lower.array() <= centre.array()).all() &&
                             (heights.upper.array() >= centre.array()).all();
    if (over_centre && heights.count >= params.passive_min_points &&
        heights.low >= params.passive_height &&
        heights.high - heights.low <= params.passive_flatness) {
      marks.push_back(Cell{key.second, key.first});
    }
  }
  return marks;
}

}  // namespace ugvmav::planner
