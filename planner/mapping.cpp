#include "planner/mapping.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sensors/frames.hpp"
#include "world/numeric.hpp"

namespace ugvmav::planner {
namespace {}  // namespace

const world::KeyTable<PoseNoiseParams>& poseNoiseKeys() {
  using K = world::KeyMaker<PoseNoiseParams>;
  using world::Range;
  static const world::KeyTable<PoseNoiseParams> keys = {
      K::flag("enabled", "Gaussian noise on the UGV poses used for mapping",
              [](auto& s) -> auto& { return s.enabled; }),
      K::number("position_stddev", Range::closedOpen(0, 1), "m", "of each position axis",
                [](auto& s) -> auto& { return s.position_stddev; }),
      K::angle("yaw_stddev_deg", Range::closed(0, 45), "deg", "of the heading",
               [](auto& s) -> auto& { return s.yaw_stddev; }),
  };
  return keys;
}

void PoseNoiseParams::validate() const {
  world::checkKeyRanges(poseNoiseKeys(), *this, "planner.pose_noise");
}

const world::KeyTable<MappingParams>& mappingKeys() {
  using K = world::KeyMaker<MappingParams>;
  using world::Range;
  static const world::KeyTable<MappingParams> keys = [] {
    world::KeyTable<MappingParams> table = {
        K::choice(
            "aerial_source", {"depth", "camera"},
            "what the aerial map is made from: the active MAVs' depth sensors, or their down "
            "cameras (monocular mapping, Eq. 15's scale from the marker fixes, Eq. 13's "
            "placement; the paper's Section V; renders every active MAV's frames)",
            [](auto& s) -> auto& { return s.aerial_source; }),
        K::flag(
            "passive_depth_detection",
            "passive MAVs' depth frames also mark elevated area (flat tops >= 0.2 m above the "
            "floor); false: the paper's sonar method alone",
            [](auto& s) -> auto& { return s.passive_depth_detection; }),
        K::flag(
            "active_depth_detection",
            "active MAVs' depth frames mark elevated area the same way while their pose is "
            "fresh from a marker fix (a table on legs whose top they map joins the team's "
            "estimate of A without sonar passes over its legs); false: only their sonar "
            "marks it",
            [](auto& s) -> auto& { return s.active_depth_detection; }),
        K::flag(
            "look_from_above",
            "once no UGV frontier is left, MAVs look from above at the unknown pockets the "
            "LRF could not map and at suspected tables on legs before the map counts as "
            "explored; false: only the sonar's elevated region",
            [](auto& s) -> auto& { return s.look_from_above; }),
        K::number(
            "min_gain", Range::closedOpen(0, 1000), "m^2", "candidates with less gain are dropped",
            [](auto& s) -> auto& { return s.min_gain; }),
        K::number(
            "min_hole_gain", Range::closedOpen(0, 1000), "m^2",
            "a hole in the elevated area not yet seen from above, enclosed by cells that "
            "were, is a MAV target down to this gain (below min_gain), once no other "
            "target is left",
            [](auto& s) -> auto& { return s.min_hole_gain; }),
        K::count(
            "max_failures", Range::closedOpen(1, 1000),
            "an allotted target that failed this often is dropped for good",
            [](auto& s) -> auto& { return s.max_failures; }),
        K::number(
            "failure_radius", Range::closedOpen(0, 100), "m",
            "failures within it count for the same target",
            [](auto& s) -> auto& { return s.failure_radius; }),
    };
    world::appendKeys(table, "", frontierKeys(), [](auto& s) -> auto& { return s.frontiers; });
    world::appendKeys(table, "pose_noise", poseNoiseKeys(),
                      [](auto& s) -> auto& { return s.pose_noise; });
    return table;
  }();
  return keys;
}

void MappingParams::validate() const {
  occupancy.validate();
  frontiers.validate();
  elevated.validate();
  aerial.validate();
  pose_noise.validate();
  world::checkKeyRanges(mappingKeys(), *this, "planner");
  using world::checkRange;
  using world::Range;
  checkRange("planner.flight_altitude", flight_altitude, Range::open(0, 100));
  checkRange("planner.mav_radius", mav_radius, Range::closedOpen(0, 5));
  checkRange("planner.mav_clearance", mav_clearance, Range::closedOpen(0, flight_altitude));
}

std::vector<Candidate> FrontierSet::all() const {
  std::vector<Candidate> result = ugv;
  result.insert(result.end(), passive_mav.begin(), passive_mav.end());
  result.insert(result.end(), mav.begin(), mav.end());
  return result;
}

TeamMap::TeamMap(const world::Scene& scene, const MappingParams& params, world::Rng pose_noise_rng)
    : params_(params),
      rng_(pose_noise_rng),
      grid_(OccupancyGrid::forScene(scene, params.occupancy)),
      elevated_(grid_, params_.elevated),
      aerial_(grid_, params.aerial),
      inflated_(params.frontiers.robot_radius) {
  params_.validate();
}

void TeamMap::addScan(const sensors::LaserScan& scan, const Eigen::Isometry3d& X_WS,
                      std::vector<char>* observed) {
  if (!params_.pose_noise.enabled) {
    grid_.integrateScan(scan, X_WS, observed);
    return;
  }
  const double dx = rng_.gaussian(0.0, params_.pose_noise.position_stddev);
  const double dy = rng_.gaussian(0.0, params_.pose_noise.position_stddev);
  const double dyaw = rng_.gaussian(0.0, params_.pose_noise.yaw_stddev);
  Eigen::Isometry3d noisy = X_WS;
  noisy.translation() += Eigen::Vector3d(dx, dy, 0.0);
  noisy.linear() =
      Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X_WS.linear();
  grid_.integrateScan(scan, noisy, observed);
}

void TeamMap::addSonar(const sensors::SonarReading& reading, const sensors::SonarParams& sonar,
                       const Eigen::Vector2d& position, double position_stddev,
                       double yaw_stddev, const std::vector<Eigen::Vector2d>& robots) {
  elevated_.integrateSonar(grid_, reading, sonar, position, position_stddev, yaw_stddev, robots);
}

namespace {

// Radius around the point straight below a MAV within which a frame with no point means a top
// closer than the depth sensor's minimum range, m.
constexpr double kNadirRadius = 0.15;

// The points of a depth frame that lie on upward-facing surfaces, and (in `below`) how many
// points lie within kNadirRadius of the point straight below the camera.
sensors::DepthCloud upwardPoints(const sensors::DepthCloud& cloud, const Eigen::Isometry3d& X_WC,
                                 std::size_t& below) {
  // Faces of walls and furniture are not tops: in an organized frame, a point whose surface
  // (from its image neighbours) faces sideways, more than 60 degrees from up, is left out.
  std::vector<int> at;  // pixel -> point index, -1 for none
  const bool organized = cloud.columns > 0 && cloud.pixel.size() == cloud.points.size();
  int rows = 0;
  if (organized) {
    for (const int pixel : cloud.pixel) rows = std::max(rows, pixel / cloud.columns + 1);
    at.assign(static_cast<std::size_t>(rows) * cloud.columns, -1);
    for (std::size_t i = 0; i < cloud.pixel.size(); ++i)
      at[static_cast<std::size_t>(cloud.pixel[i])] = static_cast<int>(i);
  }
  auto neighbour = [&](int u, int v) -> int {
    if (u < 0 || v < 0 || u >= cloud.columns || v >= rows) return -1;
    return at[static_cast<std::size_t>(v * cloud.columns + u)];
  };
  const Eigen::Vector3d up_in_camera = X_WC.rotation().transpose() * Eigen::Vector3d::UnitZ();
  sensors::DepthCloud tops;
  tops.points.reserve(cloud.points.size());
  tops.robot_hit.reserve(cloud.robot_hit.size());
  below = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d point = X_WC * cloud.points[i];
    if ((point.head<2>() - X_WC.translation().head<2>()).norm() <= kNadirRadius) ++below;
    if (organized) {
      // Both corners of the pixel's neighbourhood (right-down, left-up) that have their points:
      // any facing sideways, or none at all (an isolated return), and the point is left out.
      const int u = cloud.pixel[i] % cloud.columns, v = cloud.pixel[i] / cloud.columns;
      const int corners[2][2] = {{neighbour(u + 1, v), neighbour(u, v + 1)},
                                 {neighbour(u - 1, v), neighbour(u, v - 1)}};
      int upward = 0, sideways = 0;
      for (const auto& corner : corners) {
        if (corner[0] < 0 || corner[1] < 0) continue;
        const Eigen::Vector3d normal =
            (cloud.points[static_cast<std::size_t>(corner[0])] - cloud.points[i])
                .cross(cloud.points[static_cast<std::size_t>(corner[1])] - cloud.points[i]);
        const double length = normal.norm();
        if (length <= 0.0) continue;
        (std::abs(normal.dot(up_in_camera)) < 0.5 * length ? sideways : upward) += 1;
      }
      if (sideways > 0 || upward == 0) continue;
    }
    tops.points.push_back(cloud.points[i]);
    if (i < cloud.robot_hit.size()) tops.robot_hit.push_back(cloud.robot_hit[i]);
  }
  return tops;
}

}  // namespace

std::size_t TeamMap::addPassiveDepth(const sensors::DepthCloud& cloud,
                                     const Eigen::Isometry3d& X_WC) {
  if (!params_.passive_depth_detection) return 0;
  std::size_t below = 0;
  return markFlatTops(upwardPoints(cloud, X_WC, below), X_WC);
}

std::size_t TeamMap::markFlatTops(const sensors::DepthCloud& tops, const Eigen::Isometry3d& X_WC) {
  const std::vector<Cell> marks = passiveDepthMarks(grid_, tops, X_WC, params_.aerial);
  for (const Cell& cell : marks) elevated_.markElevated(cell.column, cell.row);
  return marks.size();
}

std::size_t TeamMap::addActiveDepth(const sensors::DepthCloud& cloud, const Eigen::Isometry3d& X_WC,
                                    bool fresh) {
  // Faces of walls and furniture are not tops; nothing measured straight below the MAV is a top
  // closer than the depth's minimum range (a sideboard a little below flight altitude): those
  // cells are seen from above and too close, without a top.
  std::size_t below = 0;
  const sensors::DepthCloud tops = upwardPoints(cloud, X_WC, below);
  if (params_.active_depth_detection && fresh) markFlatTops(tops, X_WC);
  // Every return shows its cell from above, faces too (the floor at a desk's edge returns
  // points whose neighbours lie on the edge, so their normals are no use).
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (i < cloud.robot_hit.size() && cloud.robot_hit[i] >= 0) continue;
    int column = 0, row = 0;
    if (grid_.cellOf((X_WC * cloud.points[i]).head<2>(), column, row))
      aerial_.markSeen(column, row);
  }
  if (below == 0 && !cloud.points.empty()) {
    const Eigen::Vector2d nadir = X_WC.translation().head<2>();
    int column = 0, row = 0;
    grid_.cellOf(nadir, column, row);
    const int cells = static_cast<int>(std::ceil(kNadirRadius / grid_.resolution()));
    for (int r = std::max(0, row - cells); r <= std::min(grid_.height() - 1, row + cells); ++r) {
      for (int c = std::max(0, column - cells); c <= std::min(grid_.width() - 1, column + cells);
           ++c) {
        const Eigen::Vector2d centre = grid_.centre(c, r);
        if ((centre - nadir).norm() <= kNadirRadius) aerial_.markTooClose(c, r);
      }
    }
  }
  return aerial_.addFrame(tops, X_WC);
}

std::size_t TeamMap::addCameraMap(const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<std::array<Eigen::Vector2d, 4>>& corners,
                                  const std::vector<std::vector<Eigen::Vector3d>>& samples,
                                  double fill_radius) {
  if (corners.size() != samples.size())
    throw std::invalid_argument("addCameraMap: one set of samples per view");
  const float floor_margin = static_cast<float>(params_.aerial.floor_margin);
  for (std::size_t v = 0; v < corners.size(); ++v) {
    const auto& quad = corners[v];
    Eigen::Vector2d lower = quad[0], upper = quad[0];
    for (const Eigen::Vector2d& corner : quad) {
      lower = lower.cwiseMin(corner);
      upper = upper.cwiseMax(corner);
    }
    int c0 = 0, r0 = 0, c1 = 0, r1 = 0;
    grid_.cellOf(lower, c0, r0);  // (outside the grid too: clamped below)
    grid_.cellOf(upper, c1, r1);
    for (int row = std::max(0, r0); row <= std::min(grid_.height() - 1, r1); ++row) {
      for (int column = std::max(0, c0); column <= std::min(grid_.width() - 1, c1); ++column) {
        const Eigen::Vector2d centre = grid_.centre(column, row);
        if (!world::convexQuadContains(quad, centre)) continue;
        const Eigen::Vector3d* nearest = nullptr;
        double best = fill_radius * fill_radius;
        for (const Eigen::Vector3d& sample : samples[v]) {
          const double d = (sample.head<2>() - centre).squaredNorm();
          if (d <= best) best = d, nearest = &sample;
        }
        if (nearest == nullptr) continue;
        aerial_.markSeen(column, row);
        if (nearest->z() > floor_margin)
          aerial_.raiseTop(column, row, static_cast<float>(nearest->z()));
      }
    }
  }
  if (points.empty()) return 0;
  sensors::DepthCloud cloud;
  cloud.points = points;
  return aerial_.addFrame(cloud, Eigen::Isometry3d::Identity());
}

std::vector<char> TeamMap::elevatedArea(std::vector<char>* suspected) const {
  return withoutLowObstacles(elevated_.region(grid_, suspected));
}

std::vector<char> TeamMap::withoutLowObstacles(std::vector<char> region) const {
  const std::vector<char> low = lowObstacleCells(grid_, region, aerial_, params_.elevated);
  for (std::size_t i = 0; i < region.size(); ++i) region[i] = region[i] && !low[i];
  return region;
}

std::vector<char> TeamMap::unmappedElevated() const {
  const std::vector<char> area = elevatedArea();
  return planner::unmappedElevated(area, mappedFromAbove(grid_, area, aerial_));
}

std::vector<char> TeamMap::mavTraversable() const {
  return mavTraversable(elevated_.region(grid_));
}

std::vector<char> TeamMap::mavTraversable(const std::vector<char>& region) const {
  const int width = grid_.width(), height = grid_.height();
  const float ceiling = static_cast<float>(params_.flight_altitude - params_.mav_clearance);
  std::vector<char> open(region.size(), 0), blocked(region.size(), 0);
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      const CellState state = grid_.state(column, row);
      const bool has_top = aerial_.hasTop(column, row);
      const bool low_top = has_top && aerial_.top(column, row) < ceiling;
      blocked[i] = (state == CellState::Occupied && !region[i]) || (has_top && !low_top);
      open[i] = !blocked[i] && (state == CellState::Free || region[i] || low_top);
    }
  }
  const std::vector<char> near_blocked =
      dilateCells(blocked, width, height, params_.mav_radius, grid_.resolution());
  for (std::size_t i = 0; i < open.size(); ++i) open[i] = open[i] && !near_blocked[i];
  return open;
}

std::vector<char> TeamMap::ugvTraversable() {
  inflated_.update(grid_);
  const std::vector<CellState>& states = grid_.states();
  std::vector<char> open(states.size());
  for (std::size_t i = 0; i < states.size(); ++i)
    open[i] = states[i] == CellState::Free && !inflated_.near(i);
  return open;
}

std::vector<char> reachableCells(const OccupancyGrid& grid, const std::vector<char>& open,
                                 const std::vector<Eigen::Vector2d>& starts) {
  const int width = grid.width(), height = grid.height();
  std::vector<char> reached(open.size(), 0);
  std::deque<Cell> queue;
  for (const Eigen::Vector2d& start : starts) {
    Cell cell;
    if (!grid.cellOf(start, cell.column, cell.row)) continue;
    const std::size_t i = static_cast<std::size_t>(cell.row) * width + cell.column;
    if (reached[i]) continue;
    reached[i] = 1;
    queue.push_back(cell);
  }
  constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (!queue.empty()) {
    const Cell cell = queue.front();
    queue.pop_front();
    for (const auto& step : kSteps) {
      const int column = cell.column + step[0], row = cell.row + step[1];
      if (column < 0 || row < 0 || column >= width || row >= height) continue;
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      if (reached[i] || !open[i]) continue;
      reached[i] = 1;
      queue.push_back(Cell{column, row});
    }
  }
  return reached;
}

bool TeamMap::nearDropped(const Candidate& candidate) const {
  for (const DroppedTarget& target : dropped_) {
    if (target.kind == candidate.kind &&
        (target.position - candidate.position).norm() <= params_.failure_radius)
      return true;
  }
  return false;
}

std::vector<char> TeamMap::closedCells() const {
  std::vector<char> closed;
  const int reach = static_cast<int>(std::ceil(params_.failure_radius / grid_.resolution()));
  for (const DroppedTarget& target : dropped_) {
    if (target.kind != CandidateKind::Ugv) continue;
    if (closed.empty()) closed.assign(static_cast<std::size_t>(grid_.width()) * grid_.height(), 0);
    int column = 0, row = 0;
    grid_.cellOf(target.position, column, row);
    for (int r = std::max(0, row - reach); r <= std::min(grid_.height() - 1, row + reach); ++r) {
      for (int c = std::max(0, column - reach); c <= std::min(grid_.width() - 1, column + reach);
           ++c) {
        const Eigen::Vector2d centre = grid_.centre(c, r);
        if ((centre - target.position).norm() <= params_.failure_radius)
          closed[static_cast<std::size_t>(r) * grid_.width() + c] = 1;
      }
    }
  }
  return closed;
}

void TeamMap::checkReachedTargets(FrontierSet& set, std::vector<Candidate>& held) {
  const std::vector<Candidate> reached = std::move(reached_);
  reached_.clear();
  for (const Candidate& target : reached) {
    auto near = [&](const Candidate& candidate) {
      return candidate.kind == target.kind &&
             (candidate.position - target.position).norm() <= params_.failure_radius;
    };
    std::vector<Candidate>& list = target.kind == CandidateKind::Ugv           ? set.ugv
                                   : target.kind == CandidateKind::PassiveMav ? set.passive_mav
                                                                               : set.mav;
    if (std::none_of(list.begin(), list.end(), near) &&
        std::none_of(held.begin(), held.end(), near))
      continue;  // seen: gone
    if (recordFailure(target, "reached, but it stayed a frontier")) {
      list.erase(std::remove_if(list.begin(), list.end(), near), list.end());
      held.erase(std::remove_if(held.begin(), held.end(), near), held.end());
    }
  }
}

FrontierSet TeamMap::frontiers(const std::vector<Eigen::Vector2d>& ugvs,
                               const std::vector<Eigen::Vector2d>& mavs) {
  using Clock = world::WallClock;
  auto since = world::millisecondsSince;
  auto start = Clock::now();
  FrontierSet set;
  auto threshold = [&](const Candidate& candidate) {
    return candidate.hole ? params_.min_hole_gain : params_.min_gain;
  };
  auto keep = [&](const Candidate& candidate) {
    return candidate.gain >= threshold(candidate) && !nearDropped(candidate);
  };
  if (incremental_) inflated_.update(grid_);
  const std::vector<char> closed = closedCells();
  const std::vector<Frontier> ground =
      ugvFrontiers(grid_, ugvs, params_.frontiers, incremental_ ? &inflated_ : nullptr,
                   closed.empty() ? nullptr : &closed);
  set.ugv_detection_ms = since(start);
  for (const Candidate& candidate :
       ugvCandidates(grid_, ground, params_.frontiers, incremental_ ? &gains_ : nullptr)) {
    if (keep(candidate)) set.ugv.push_back(candidate);
  }
  set.ugv_ms = since(start);
  start = Clock::now();
  const std::vector<AerialBlob>& blobs = aerial_.blobs();
  set.cloud_ms = since(start);
  start = Clock::now();
  // Once no UGV frontier is left: the pockets the LRF could not map and the suspected tables,
  // each worth a look from above before the map counts as explored.
  const bool looking = params_.look_from_above && set.ugv.empty();
  std::vector<char> suspected;
  const std::vector<char> region = elevated_.region(grid_, looking ? &suspected : nullptr);
  // What is left to map from above: the region less what is too high to map (a sideboard).
  const std::vector<char> area = withoutLowObstacles(region);
  const std::vector<char> seen = mappedFromAbove(grid_, area, aerial_);
  const std::vector<char> unexplored = unexploredFromAbove(grid_, area, seen);
  std::vector<Candidate> aerial_candidates =
      passiveMavCandidates(grid_, area, seen, params_.elevated, params_.frontiers);
  if (looking) {
    std::vector<char> look_cells;
    const std::vector<Candidate> looks =
        elevated_.lookCandidates(grid_, area, suspected, seen, params_.frontiers, look_cells);
    aerial_candidates.insert(aerial_candidates.end(), looks.begin(), looks.end());
  }
  // A blob's outline is complete once every cell next to it has been seen from above (the
  // floor beyond a top's edge, or more of the top); cells of full-height obstacles never are.
  // So a table on legs, whose top the ground map holds as free floor, is mapped to its edges.
  std::vector<char> unseen(seen.size(), 0);
  for (std::size_t i = 0; i < seen.size(); ++i)
    unseen[i] = !seen[i] && !(grid_.states()[i] == CellState::Occupied && !area[i]);
  const std::vector<Candidate> contour =
      mavCandidates(grid_, blobs, unseen, params_.aerial.contour_cell, params_.elevated.footprint,
                    params_.frontiers.cluster_length);
  aerial_candidates.insert(aerial_candidates.end(), contour.begin(), contour.end());
  const std::vector<char> reachable = reachableCells(grid_, mavTraversable(region), mavs);
  const double footprint = params_.elevated.footprint;
  const int reach = static_cast<int>(std::ceil(footprint / grid_.resolution()));
  // Into `into`: the candidate, or the count of those no MAV can reach.
  auto place = [&](Candidate candidate, FrontierSet& into) {
    if (!keep(candidate)) return;
    // A MAV maps what lies within its footprint: a target whose own cell it cannot reach moves
    // to the nearest reachable cell within the footprint, its gain taken again there (a look
    // keeps its own: the sonar and the depth frame's edge make it from there).
    int column = 0, row = 0;
    grid_.cellOf(candidate.position, column, row);
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector2d best_position = candidate.position;
    for (int r = std::max(0, row - reach); r <= std::min(grid_.height() - 1, row + reach); ++r) {
      for (int c = std::max(0, column - reach); c <= std::min(grid_.width() - 1, column + reach);
           ++c) {
        if (!reachable[static_cast<std::size_t>(r) * grid_.width() + c]) continue;
        const Eigen::Vector2d centre = grid_.centre(c, r);
        const double distance = (centre - candidate.position).norm();
        if (distance < best && distance <= footprint) {
          best = distance;
          best_position = centre;
        }
      }
    }
    if (!std::isfinite(best)) {
      ++into.unreachable;
      into.unreachable_targets.push_back(candidate);
      return;
    }
    if (best > 0.5 * grid_.resolution()) {
      candidate.position = best_position;
      if (!candidate.look) {
        candidate.gain =
            unmappedArea(grid_, candidate.kind == CandidateKind::Mav ? unseen : unexplored,
                         candidate.position, footprint);
        if (candidate.gain < threshold(candidate)) return;
      }
    }
    (candidate.kind == CandidateKind::Mav ? into.mav : into.passive_mav).push_back(candidate);
  };
  for (const Candidate& candidate : aerial_candidates) place(candidate, set);
  // The holes from above that the MAVs' passes left in the tops they mapped: held back until
  // nothing else is left (small, they would draw MAVs away from larger gains), but a reached
  // one that stayed counts its failure like any target.
  FrontierSet hole_set;
  for (const Candidate& candidate : holeCandidates(grid_, area, seen, params_.elevated))
    place(candidate, hole_set);
  set.aerial_ms = since(start);
  checkReachedTargets(set, hole_set.mav);
  if (set.empty()) {  // the holes, and those no MAV can reach, only when offered
    set.mav = std::move(hole_set.mav);
    set.unreachable += hole_set.unreachable;
    set.unreachable_targets.insert(set.unreachable_targets.end(),
                                   hole_set.unreachable_targets.begin(),
                                   hole_set.unreachable_targets.end());
  }
  return set;
}

void TeamMap::mergeFrom(const TeamMap& other) {
  grid_.mergeFrom(other.grid_);
  elevated_.mergeFrom(other.elevated_);
  aerial_.mergeFrom(other.aerial_);
  for (const Failure& theirs : other.failures_) {
    auto same = std::find_if(failures_.begin(), failures_.end(), [&](const Failure& mine) {
      return mine.kind == theirs.kind && mine.position == theirs.position;
    });
    if (same == failures_.end()) {
      failures_.push_back(theirs);
    } else {
      same->count = std::max(same->count, theirs.count);
    }
  }
  for (const DroppedTarget& theirs : other.dropped_) {
    const bool known = std::any_of(dropped_.begin(), dropped_.end(), [&](const DroppedTarget& d) {
      return d.kind == theirs.kind && d.position == theirs.position && d.reason == theirs.reason;
    });
    if (!known) dropped_.push_back(theirs);
  }
  reached_.insert(reached_.end(), other.reached_.begin(), other.reached_.end());
}

bool TeamMap::recordFailure(const Candidate& target, const std::string& reason) {
  for (Failure& failure : failures_) {
    if (failure.kind != target.kind ||
        (failure.position - target.position).norm() > params_.failure_radius)
      continue;
    if (++failure.count < params_.max_failures) return false;
    dropped_.push_back(DroppedTarget{target.kind, target.position, reason});
    failure.count = 0;
    return true;
  }
  failures_.push_back(Failure{target.kind, target.position, 1});
  if (params_.max_failures > 1) return false;
  dropped_.push_back(DroppedTarget{target.kind, target.position, reason});
  return true;
}

world::GroundTruth TeamMap::truthFor(const world::Scene& scene, const OccupancyGrid& grid,
                                     const world::GroundTruthParams& params) {
  world::GroundTruthParams same = params;
  same.resolution = grid.resolution();
  return world::GroundTruth(
      scene, same, grid.origin(),
      grid.origin() + grid.resolution() * Eigen::Vector2d(grid.width(), grid.height()));
}

MapQuality TeamMap::quality(const world::GroundTruth& truth,
                            const std::vector<world::Solid>& solids) {
  if (truth.width() != grid_.width() || truth.height() != grid_.height() ||
      (truth.origin() - grid_.origin()).norm() > 1e-9) {
    throw std::invalid_argument("TeamMap::quality: the ground truth is not over the grid's cells");
  }
  MapQuality quality;
  std::size_t free_total = 0, free_known = 0, elevated_total = 0, elevated_seen = 0;
  std::size_t contradictions = 0;
  for (int row = 0; row < grid_.height(); ++row) {
    for (int column = 0; column < grid_.width(); ++column) {
      const CellState state = grid_.state(column, row);
      const bool free_floor = truth.freeFloor(column, row);
      if (free_floor) {
        ++free_total;
        free_known += state != CellState::Unknown;
      }
      if (truth.elevated(column, row)) {
        ++elevated_total;
        elevated_seen += aerial_.hasTop(column, row);
      }
      if (state == CellState::Unknown) continue;
      ++quality.known_cells;
      if ((state == CellState::Free) != free_floor) ++contradictions;
    }
  }
  quality.coverage_F = free_total ? static_cast<double>(free_known) / free_total : 0.0;
  quality.coverage_A = elevated_total ? static_cast<double>(elevated_seen) / elevated_total : 0.0;
  quality.map_error_F =
      quality.known_cells ? static_cast<double>(contradictions) / quality.known_cells : 0.0;
  const std::vector<Eigen::Vector3f>& points = aerial_.points();
  double sum = 0.0;
  for (const Eigen::Vector3f& point : points) {
    const double distance = world::distanceToSurfaces(solids, point.cast<double>());
    sum += distance * distance;
  }
  quality.cloud_points = points.size();
  quality.aerial_rms_m = points.empty() ? 0.0 : std::sqrt(sum / points.size());
  const std::size_t cells = static_cast<std::size_t>(grid_.width()) * grid_.height();
  std::vector<char> area(cells, 0), full_height(cells, 0);
  for (int row = 0; row < grid_.height(); ++row) {
    for (int column = 0; column < grid_.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid_.width() + column;
      area[i] = truth.elevated(column, row);
      full_height[i] = truth.surface(column, row) == world::Surface::TallObstacle;
    }
  }
  const ElevatedAgreement agreement =
      elevatedAgreement(elevatedArea(), area, full_height, grid_.width(), grid_.height());
  quality.elevated_precision = agreement.precision;
  quality.elevated_recall = agreement.recall;
  quality.elevated_cells = agreement.marked;
  quality.elevated_full_height_cells = agreement.full_height;
  return quality;
}

ElevatedAgreement elevatedAgreement(const std::vector<char>& marked, const std::vector<char>& area,
                                    const std::vector<char>& full_height, int width, int height) {
  const std::size_t cells = static_cast<std::size_t>(std::max(0, width)) * std::max(0, height);
  if (marked.size() != cells || area.size() != cells || full_height.size() != cells)
    throw std::invalid_argument("elevatedAgreement: masks of another size than the grid");
  ElevatedAgreement agreement;
  std::size_t near_area = 0, area_cells = 0, area_marked = 0;
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      if (area[i]) {
        ++area_cells;
        area_marked += marked[i] != 0;
      }
      if (!marked[i]) continue;
      ++agreement.marked;
      agreement.full_height += full_height[i] != 0;
      bool near = false;
      for (int r = std::max(0, row - 1); r <= std::min(height - 1, row + 1) && !near; ++r) {
        for (int c = std::max(0, column - 1); c <= std::min(width - 1, column + 1) && !near; ++c)
          near = area[static_cast<std::size_t>(r) * width + c] != 0;
      }
      near_area += near;
    }
  }
  if (agreement.marked > 0)
    agreement.precision = static_cast<double>(near_area) / static_cast<double>(agreement.marked);
  if (area_cells > 0)
    agreement.recall = static_cast<double>(area_marked) / static_cast<double>(area_cells);
  return agreement;
}

}  // namespace ugvmav::planner
