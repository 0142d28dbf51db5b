#include "planner/frontiers.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace ugvmav::planner {
namespace {

constexpr int kNeighbours4[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
constexpr int kNeighbours8[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                    {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

bool inside(const OccupancyGrid& grid, int column, int row) {
  return column >= 0 && row >= 0 && column < grid.width() && row < grid.height();
}

// Free cells at least robot_radius from every occupied cell.
std::vector<char> traversable(const OccupancyGrid& grid, double robot_radius) {
  const std::vector<CellState>& states = grid.states();
  std::vector<char> occupied(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) occupied[i] = states[i] == CellState::Occupied;
  std::vector<char> result =
      dilateCells(occupied, grid.width(), grid.height(), robot_radius, grid.resolution());
  for (std::size_t i = 0; i < states.size(); ++i)
    result[i] = states[i] == CellState::Free && !result[i];
  return result;
}

// The 8-connected groups of the set cells of `mask`, each started from the first seed (cells in
// row-major order: all set cells) not yet grouped; cells in flood order.
std::vector<Frontier> groupSeeded(const std::vector<char>& mask, const std::vector<int>& seeds,
                                  int width, int height, int min_size) {
  std::vector<Frontier> groups;
  std::vector<char> grouped(mask.size(), 0);
  std::vector<Cell> pending;
  for (const int seed : seeds) {
    if (grouped[static_cast<std::size_t>(seed)]) continue;
    Frontier group;
    pending.assign(1, Cell{seed % width, seed / width});
    grouped[static_cast<std::size_t>(seed)] = 1;
    for (std::size_t head = 0; head < pending.size(); ++head) {
      const Cell cell = pending[head];
      group.cells.push_back(cell);
      for (const auto& n : kNeighbours8) {
        const Cell next{cell.column + n[0], cell.row + n[1]};
        if (next.column < 0 || next.row < 0 || next.column >= width || next.row >= height) continue;
        const std::size_t i = static_cast<std::size_t>(next.row) * width + next.column;
        if (!mask[i] || grouped[i]) continue;
        grouped[i] = 1;
        pending.push_back(next);
      }
    }
    if (static_cast<int>(group.cells.size()) >= min_size) groups.push_back(std::move(group));
  }
  return groups;
}

// Whether unknown cells' 4-connected regions are large (at least `min_cells` cells), measured
// on demand: a flood from a cell stops as soon as it has seen min_cells cells or a cell already
// known to lie in a large region, and every cell it visited gets the answer. Each cell is
// visited at most once, so a call costs at most the small regions plus min_cells per query.
class UnknownRegions {
 public:
  UnknownRegions(const std::vector<CellState>& states, int width, int height,
                 std::size_t min_cells)
      : states_(states),
        width_(width),
        height_(height),
        min_cells_(min_cells),
        answer_(states.size(), 0) {}

  bool large(int start) {
    char& known = answer_[static_cast<std::size_t>(start)];
    if (known != 0) return known == kLarge;
    visited_.assign(1, start);
    known = kVisiting;
    bool is_large = min_cells_ <= 1;
    for (std::size_t head = 0; head < visited_.size() && !is_large; ++head) {
      const int i = visited_[head];
      const int column = i % width_, row = i / width_;
      for (const auto& n : kNeighbours4) {
        const int c = column + n[0], r = row + n[1];
        if (c < 0 || r < 0 || c >= width_ || r >= height_) continue;
        const int next = r * width_ + c;
        if (states_[static_cast<std::size_t>(next)] != CellState::Unknown) continue;
        char& mark = answer_[static_cast<std::size_t>(next)];
        if (mark == kLarge) {
          is_large = true;
          break;
        }
        if (mark != 0) continue;  // visiting (a small region is never reached again)
        mark = kVisiting;
        visited_.push_back(next);
        if (visited_.size() >= min_cells_) {
          is_large = true;
          break;
        }
      }
    }
    for (const int i : visited_) answer_[static_cast<std::size_t>(i)] = is_large ? kLarge : kSmall;
    return is_large;
  }

 private:
  static constexpr char kLarge = 1, kSmall = 2, kVisiting = 3;
  const std::vector<CellState>& states_;
  int width_, height_;
  std::size_t min_cells_;
  std::vector<char> answer_;
  std::vector<int> visited_;
};

}  // namespace

const char* toString(CandidateKind kind) {
  switch (kind) {
    case CandidateKind::Ugv:
      return "ugv";
    case CandidateKind::PassiveMav:
      return "passive_mav";
    case CandidateKind::Mav:
      return "mav";
  }
  return "?";
}

const world::KeyTable<FrontierParams>& frontierKeys() {
  using K = world::KeyMaker<FrontierParams>;
  using world::Range;
  static const world::KeyTable<FrontierParams> keys = {
      K::number("cluster_length", Range::closedOpen(0.05, 100), "m",
                "frontiers are cut into pieces this long, one target each (the clustering knob)",
                [](auto& s) -> auto& { return s.cluster_length; }),
      K::count("min_frontier_cells", Range::closedOpen(1, 100000),
               "UGV frontiers whose opening (free cells next to the same unknown, reached or "
               "not) has fewer cells are dropped",
               [](auto& s) -> auto& { return s.min_size; }),
      K::number("min_unknown_area", Range::closedOpen(0, 1000), "m^2",
                "a UGV frontier cell must border a 4-connected unknown region at least this "
                "large; smaller pockets enclosed by known cells are not explored (0: any)",
                [](auto& s) -> auto& { return s.min_unknown_area; }),
  };
  return keys;
}

void FrontierParams::validate() const {
  world::checkKeyRanges(frontierKeys(), *this, "planner");
  world::checkRange("planner.frontiers.robot_radius", robot_radius, world::Range::closedOpen(0, 5));
  world::checkRange("planner.frontiers.sensor_range", sensor_range, world::Range::open(0, 100));
  world::checkRange("planner.frontiers.sensor_fov", sensor_fov,
                    world::Range::openClosed(0, 2.0 * M_PI));
  world::checkRange("planner.frontiers.gain_rays", gain_rays, world::Range::closedOpen(2, 100000));
}

void InflatedObstacles::apply(const OccupancyGrid& grid, std::size_t index, int amount) {
  const int column = static_cast<int>(index % grid.width());
  const int row = static_cast<int>(index / grid.width());
  for (const auto& [dx, dy] : disc_) {
    const int c = column + dx, r = row + dy;
    if (c < 0 || r < 0 || c >= width_ || r >= height_) continue;
    std::uint16_t& count = counts_[static_cast<std::size_t>(r) * width_ + c];
    count = static_cast<std::uint16_t>(count + amount);
  }
}

void InflatedObstacles::update(OccupancyGrid& grid) {
  const std::vector<CellState>& states = grid.states();
  if (width_ != grid.width() || height_ != grid.height() || grid.occupiedLogOverflowed() ||
      disc_.empty()) {
    width_ = grid.width();
    height_ = grid.height();
    disc_.clear();
    const int reach = static_cast<int>(std::floor(radius_ / grid.resolution() + 1e-9));
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        if (std::hypot(dx, dy) <= radius_ / grid.resolution() + 1e-9) disc_.emplace_back(dx, dy);
      }
    }
    counts_.assign(states.size(), 0);
    occupied_.assign(states.size(), 0);
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (states[i] != CellState::Occupied) continue;
      occupied_[i] = 1;
      apply(grid, i, 1);
    }
    grid.clearOccupiedLog();
    return;
  }
  for (const std::uint32_t i : grid.occupiedLog()) {
    const bool now = states[i] == CellState::Occupied;
    if (now == static_cast<bool>(occupied_[i])) continue;  // repeated, or changed back
    occupied_[i] = now;
    apply(grid, i, now ? 1 : -1);
  }
  grid.clearOccupiedLog();
}

std::vector<Frontier> ugvFrontiers(const OccupancyGrid& grid,
                                   const std::vector<Eigen::Vector2d>& robots,
                                   const FrontierParams& params,
                                   const InflatedObstacles* inflated,
                                   const std::vector<char>* closed) {
  params.validate();
  // Traversable: known free and no occupied cell within the robot radius (from the kept
  // inflation counts, or inflated here). Border cells count as closed, so that a traversable
  // cell's four neighbours always exist (no bounds checks in the wave).
  const std::vector<CellState>& states = grid.states();
  const int width = grid.width(), height = grid.height();
  std::vector<char> open;
  if (inflated != nullptr) {
    open.resize(states.size());
    for (std::size_t i = 0; i < states.size(); ++i)
      open[i] = (states[i] == CellState::Free) & !inflated->near(i);
  } else {
    open = traversable(grid, params.robot_radius);
  }
  for (int column = 0; column < width; ++column) {
    open[static_cast<std::size_t>(column)] = 0;
    open[static_cast<std::size_t>(height - 1) * width + column] = 0;
  }
  for (int row = 0; row < height; ++row) {
    open[static_cast<std::size_t>(row) * width] = 0;
    open[static_cast<std::size_t>(row) * width + width - 1] = 0;
  }
  // Wavefront from the robots over traversable cells (a scanline flood fill: the cells it
  // reaches are the same as a breadth-first wave's, and the frontiers do not depend on the
  // order); frontier cells are reached free cells next to unknown ones.
  std::vector<char> reached(states.size(), 0), frontier(states.size(), 0);
  std::vector<int> seeds, frontier_cells;
  const CellState* state = states.data();
  const char* passable = open.data();
  char* seen = reached.data();
  auto mark = [&](int i) {
    seen[i] = 1;
    if (state[i] == CellState::Free &&
        (state[i + 1] == CellState::Unknown || state[i - 1] == CellState::Unknown ||
         state[i + width] == CellState::Unknown || state[i - width] == CellState::Unknown)) {
      frontier[static_cast<std::size_t>(i)] = 1;
      frontier_cells.push_back(i);
    }
  };
  for (const Eigen::Vector2d& robot : robots) {
    int column = 0, row = 0;
    if (!grid.cellOf(robot, column, row)) continue;
    if (column == 0 || row == 0 || column == width - 1 || row == height - 1) continue;
    const int i = row * width + column;
    if (seen[i]) continue;
    mark(i);  // a robot's own cell seeds even when inflated
    for (const int next : {i + 1, i - 1, i + width, i - width}) seeds.push_back(next);
  }
  while (!seeds.empty()) {
    const int i = seeds.back();
    seeds.pop_back();
    if (seen[i] || !passable[i]) continue;
    // The run of open, unreached cells through i (the closed border ends every run).
    int left = i, right = i;
    while (passable[left - 1] && !seen[left - 1]) --left;
    while (passable[right + 1] && !seen[right + 1]) ++right;
    for (int k = left; k <= right; ++k) mark(k);
    // Seeds for the runs above and below.
    for (const int offset : {width, -width}) {
      bool in_run = false;
      for (int k = left; k <= right; ++k) {
        const int next = k + offset;
        const bool fresh = passable[next] && !seen[next];
        if (fresh && !in_run) seeds.push_back(next);
        in_run = fresh;
      }
    }
  }
  // A frontier cell must border an unknown region worth exploring (at least min_unknown_area)
  // and lie outside the closed cells.
  const double cell_area = grid.resolution() * grid.resolution();
  const auto min_cells =
      static_cast<std::size_t>(std::ceil(params.min_unknown_area / cell_area - 1e-9));
  UnknownRegions regions(states, width, height, min_cells);
  auto worth = [&](int i) {
    if (closed != nullptr && (*closed)[static_cast<std::size_t>(i)]) return false;
    for (const int next : {i + 1, i - 1, i + width, i - width}) {
      if (state[next] == CellState::Unknown && regions.large(next)) return true;
    }
    return false;
  };
  frontier_cells.erase(std::remove_if(frontier_cells.begin(), frontier_cells.end(),
                                      [&](int i) {
                                        if (worth(i)) return false;
                                        frontier[static_cast<std::size_t>(i)] = 0;
                                        return true;
                                      }),
                       frontier_cells.end());
  // Grouping seeded in row-major order: the same groups as groupCells(frontier, ...), without
  // scanning the whole grid.
  std::sort(frontier_cells.begin(), frontier_cells.end());
  std::vector<Frontier> groups = groupSeeded(frontier, frontier_cells, width, height, 1);
  // The size filter is on the opening, not on its reached part: a group of fewer than min_size
  // cells stays when the free cells that border the same unknown (its 8-connected run of free
  // cells next to a large unknown region, reached or not) number min_size or more, as where a
  // doorway or a gap narrower than the inflated footprint leaves only a few traversable cells
  // at its mouth. A speck's opening is as small as its reached part.
  const auto min_size = static_cast<std::size_t>(params.min_size);
  std::vector<char> in_opening;  // grid-sized once a small group needs it
  std::vector<int> opening;
  auto opening_cell = [&](int c, int r) {
    if (c <= 0 || r <= 0 || c >= width - 1 || r >= height - 1) return false;
    const int i = r * width + c;
    return state[i] == CellState::Free && worth(i);
  };
  auto wide_opening = [&](const Frontier& group) {
    if (in_opening.empty()) in_opening.assign(states.size(), 0);
    opening.clear();
    for (const Cell& cell : group.cells) {
      const int i = cell.row * width + cell.column;
      in_opening[static_cast<std::size_t>(i)] = 1;
      opening.push_back(i);
    }
    for (std::size_t head = 0; head < opening.size() && opening.size() < min_size; ++head) {
      const int column = opening[head] % width, row = opening[head] / width;
      for (const auto& n : kNeighbours8) {
        const int c = column + n[0], r = row + n[1];
        const std::size_t i = static_cast<std::size_t>(r) * width + c;
        if (!opening_cell(c, r) || in_opening[i]) continue;
        in_opening[i] = 1;
        opening.push_back(static_cast<int>(i));
      }
    }
    const bool wide = opening.size() >= min_size;
    for (const int i : opening) in_opening[static_cast<std::size_t>(i)] = 0;
    return wide;
  };
  groups.erase(std::remove_if(groups.begin(), groups.end(),
                              [&](const Frontier& group) {
                                return group.cells.size() < min_size && !wide_opening(group);
                              }),
               groups.end());
  return groups;
}

std::vector<Frontier> groupCells(const std::vector<char>& mask, int width, int height,
                                 int min_size) {
  std::vector<int> seeds;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i]) seeds.push_back(static_cast<int>(i));
  }
  return groupSeeded(mask, seeds, width, height, min_size);
}

std::vector<Candidate> ugvCandidates(const OccupancyGrid& grid,
                                     const std::vector<Frontier>& frontiers,
                                     const FrontierParams& params, GainCache* cache) {
  std::vector<Candidate> candidates;
  const std::size_t piece = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(params.cluster_length / grid.resolution())));
  auto centre = [&](const Cell& cell) -> Eigen::Vector2d {
    return grid.centre(cell.column, cell.row);
  };
  for (std::size_t f = 0; f < frontiers.size(); ++f) {
    const std::vector<Cell>& cells = frontiers[f].cells;  // in wavefront order along the frontier
    for (std::size_t first = 0; first < cells.size(); first += piece) {
      const std::size_t last = std::min(cells.size(), first + piece);
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      Eigen::Vector2d towards_unknown = Eigen::Vector2d::Zero();
      for (std::size_t i = first; i < last; ++i) {
        mean += centre(cells[i]);
        for (const auto& n : kNeighbours4) {
          const int column = cells[i].column + n[0], row = cells[i].row + n[1];
          if (inside(grid, column, row) && grid.state(column, row) == CellState::Unknown) {
            towards_unknown += Eigen::Vector2d(n[0], n[1]);
          }
        }
      }
      mean /= static_cast<double>(last - first);
      // The piece's cell nearest to its mean is the target (a reachable frontier cell).
      std::size_t best = first;
      for (std::size_t i = first; i < last; ++i) {
        if ((centre(cells[i]) - mean).squaredNorm() < (centre(cells[best]) - mean).squaredNorm())
          best = i;
      }
      Candidate candidate;
      candidate.position = centre(cells[best]);
      candidate.yaw = std::atan2(towards_unknown.y(), towards_unknown.x());
      candidate.gain = cache ? cache->gain(grid, candidate.position, candidate.yaw, params)
                             : visibilityGain(grid, candidate.position, candidate.yaw, params);
      candidate.frontier = static_cast<int>(f);
      candidates.push_back(candidate);
    }
  }
  return candidates;
}

double visibilityGain(const OccupancyGrid& grid, const Eigen::Vector2d& position, double yaw,
                      const FrontierParams& params) {
  // Cells already counted are stamped; the stamps are reused from call to call (per thread).
  thread_local std::vector<std::uint32_t> stamps;
  thread_local std::uint32_t stamp = 0;
  const std::size_t cells = static_cast<std::size_t>(grid.width()) * grid.height();
  if (stamps.size() != cells || stamp == std::numeric_limits<std::uint32_t>::max()) {
    stamps.assign(cells, 0);
    stamp = 0;
  }
  ++stamp;
  const std::vector<CellState>& states = grid.states();
  std::size_t unknown = 0;
  const int width = grid.width(), height = grid.height();
  const double range = params.sensor_range / grid.resolution();  // in cells
  const Eigen::Vector2d start = (position - grid.origin()) / grid.resolution();
  const int start_column = static_cast<int>(std::floor(start.x()));
  const int start_row = static_cast<int>(std::floor(start.y()));
  if (start_column < 0 || start_row < 0 || start_column >= width || start_row >= height) return 0.0;
  for (int ray = 0; ray < params.gain_rays; ++ray) {
    const double angle =
        yaw - 0.5 * params.sensor_fov + params.sensor_fov * ray / (params.gain_rays - 1);
    const double dx = std::cos(angle), dy = std::sin(angle);
    // Amanatides-Woo: every cell the ray passes, in order, out to the range.
    int column = start_column, row = start_row;
    const int step_x = dx > 0.0 ? 1 : -1, step_y = dy > 0.0 ? 1 : -1;
    const double delta_x = dx != 0.0 ? std::abs(1.0 / dx) : std::numeric_limits<double>::infinity();
    const double delta_y = dy != 0.0 ? std::abs(1.0 / dy) : std::numeric_limits<double>::infinity();
    double next_x = dx > 0.0   ? (column + 1 - start.x()) * delta_x
                    : dx < 0.0 ? (start.x() - column) * delta_x
                               : std::numeric_limits<double>::infinity();
    double next_y = dy > 0.0   ? (row + 1 - start.y()) * delta_y
                    : dy < 0.0 ? (start.y() - row) * delta_y
                               : std::numeric_limits<double>::infinity();
    double travelled = 0.0;
    while (travelled <= range) {
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      const CellState state = states[i];
      if (state == CellState::Occupied) break;
      if (state == CellState::Unknown && stamps[i] != stamp) {
        stamps[i] = stamp;
        ++unknown;
      }
      if (next_x < next_y) {
        travelled = next_x;
        next_x += delta_x;
        column += step_x;
        if (column < 0 || column >= width) break;
      } else {
        travelled = next_y;
        next_y += delta_y;
        row += step_y;
        if (row < 0 || row >= height) break;
      }
    }
  }
  return static_cast<double>(unknown) * grid.resolution() * grid.resolution();
}

double GainCache::gain(const OccupancyGrid& grid, const Eigen::Vector2d& position, double yaw,
                       const FrontierParams& params) {
  int column = 0, row = 0;
  grid.cellOf(position, column, row);
  const std::int64_t key = (static_cast<std::int64_t>(row) * grid.width() + column) * 8192 +
                           static_cast<std::int64_t>(std::lround((yaw + M_PI) * 1000.0));
  const std::uint64_t latest = grid.latestChangeNear(position, params.sensor_range);
  const auto found = entries_.find(key);
  if (found != entries_.end() && found->second.yaw == yaw && found->second.stamp >= latest) {
    ++hits_;
    return found->second.gain;
  }
  ++misses_;
  if (entries_.size() > 200000) entries_.clear();  // bounded; rebuilt as needed
  const double value = visibilityGain(grid, position, yaw, params);
  entries_[key] = Entry{yaw, value, grid.changeStamp()};
  return value;
}

std::vector<char> dilateCells(const std::vector<char>& mask, int width, int height, double radius,
                              double resolution) {
  const double limit = radius / resolution + 1e-9;  // in cells
  const int reach = static_cast<int>(std::floor(limit));
  if (reach <= 0) return mask;
  // A disc of cells is the union of the largest rectangles (2w+1) x (2h+1) inside it, and
  // dilating by a rectangle is separable (fast): dilate by each and combine.
  cv::Mat image(height, width, CV_8UC1);
  std::memcpy(image.data, mask.data(), mask.size());
  cv::Mat combined = cv::Mat::zeros(height, width, CV_8UC1), grown;
  int previous_h = -1;
  for (int w = reach; w >= 0; --w) {
    const int h = static_cast<int>(std::floor(std::sqrt(limit * limit - w * w)));
    if (h <= previous_h) continue;  // inside a rectangle already used
    previous_h = h;
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * w + 1, 2 * h + 1));
    cv::dilate(image, grown, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::bitwise_or(combined, grown, combined);
  }
  std::vector<char> result(mask.size());
  std::memcpy(result.data(), combined.data, result.size());
  return result;
}

}  // namespace ugvmav::planner
