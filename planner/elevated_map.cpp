#include "planner/elevated_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace ugvmav::planner {

void ElevatedParams::validate() const {
  using world::checkRange;
  using world::Range;
  checkRange("planner.elevated.tolerance", tolerance, Range::open(0, 2));
  checkRange("planner.elevated.footprint", footprint, Range::open(0, 10));
  checkRange("planner.elevated.min_size", min_size, Range::closedOpen(1, 100000));
  checkRange("planner.elevated.look_min_size", look_min_size, Range::closedOpen(1, 100000));
  checkRange("planner.elevated.low_min_too_close", low_min_too_close, Range::closedOpen(1, 100000));
  checkRange("planner.elevated.low_max_top_fraction", low_max_top_fraction, Range::closed(0, 1));
  checkRange("planner.elevated.max_pocket_area", max_pocket_area, Range::open(0, 1e4));
  checkRange("planner.elevated.min_pass_weight", min_pass_weight, Range::open(0, 1e6));
  checkRange("planner.elevated.pass_ratio", pass_ratio, Range::closedOpen(0, 1e6));
  checkRange("planner.elevated.max_position_stddev", max_position_stddev, Range::open(0, 10));
  checkRange("planner.elevated.incidence_margin", incidence_margin, Range::closedOpen(0, M_PI / 2));
  checkRange("planner.elevated.robot_radius", robot_radius, Range::closedOpen(0, 10));
  checkRange("planner.elevated.max_leg_size", max_leg_size, Range::closedOpen(0, 1));
  checkRange("planner.elevated.max_table_span", max_table_span, Range::open(0, 20));
  checkRange("planner.elevated.min_table_width", min_table_width, Range::closedOpen(0, 20));
  checkRange("planner.elevated.max_table_area", max_table_area, Range::open(0, 400));
  checkRange("planner.elevated.max_corner_error", max_corner_error, Range::closedOpen(0, M_PI / 4));
  checkRange("planner.elevated.outline_fraction", outline_fraction, Range::openClosed(0, 1));
  checkRange("planner.elevated.max_heard_fraction", max_heard_fraction, Range::closed(0, 1));
}

ElevatedMap::ElevatedMap(const OccupancyGrid& grid, const ElevatedParams& params)
    : params_(params),
      width_(grid.width()),
      height_(grid.height()),
      passed_(static_cast<std::size_t>(grid.width()) * grid.height(), 0.0f),
      hit_(passed_.size(), 0.0f),
      pass_beam_(passed_.size(), -1),
      hit_beam_(passed_.size(), -1) {
  params_.validate();
}

namespace {

// What one traced ray found: the first occupied cell g along it (distance, m, and index; -1:
// none within range) and what the echo makes of it.
enum class RayEvidence { None, Pass, Hit };

// A face whose normal lies within asin(kAxisFaceSine) (30 deg) of an axis counts as an
// axis-aligned plane; a thin one (the spread of its cells across the line at most
// kStaircaseThinness of that along it, as variances) farther from both axes may be a staircase
// of axis-aligned facets. A thicker one is the end of a face turning a corner (an axis-aligned
// desk's corner seen along both sides), where the normal is the face's up to the corner.
constexpr double kAxisFaceSine = 0.5;
constexpr double kStaircaseThinness = 0.15;

// What the occupied cells within 3 cells of occupied cell (column, row) make of it: a small
// obstacle in open floor (fewer than 5 of them, at most 4 unknown cells within 2: a leg), which
// has no one face; a face (they form
// a line: a wall, thin or up to four cells thick, a desk's side), with its unit normal (cells'
// frame) across the line; or neither (a corner, a junction of walls, a thick block), where no
// one normal tells a grazing ray from a square one.
enum class Surroundings { Small, Face, Neither };

Surroundings surroundings(const OccupancyGrid& grid, int column, int row, Eigen::Vector2d& normal,
                          double& thinness) {
  constexpr int kReach = 3;
  Eigen::Vector2d occupied_sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d occupied_moment = Eigen::Matrix2d::Zero();
  int occupied = 0;
  for (int r = std::max(0, row - kReach); r <= std::min(grid.height() - 1, row + kReach); ++r) {
    for (int c = std::max(0, column - kReach); c <= std::min(grid.width() - 1, column + kReach);
         ++c) {
      if (grid.state(c, r) != CellState::Occupied) continue;
      const Eigen::Vector2d offset(c - column, r - row);
      ++occupied;
      occupied_sum += offset;
      occupied_moment += offset * offset.transpose();
    }
  }
  if (occupied < 5) {
    // Small only when little around it is unknown: at most 4 of the 25 cells within 2 cells
    // (a leg's own shadow from one side; a pillar seen from one side shows an arc of a few
    // cells with its inside and back unknown).
    int unknown = 0;
    for (int r = std::max(0, row - 2); r <= std::min(grid.height() - 1, row + 2); ++r)
      for (int c = std::max(0, column - 2); c <= std::min(grid.width() - 1, column + 2); ++c)
        unknown += grid.state(c, r) == CellState::Unknown;
    return unknown <= 4 ? Surroundings::Small : Surroundings::Neither;
  }
  const Eigen::Vector2d mean = occupied_sum / occupied;
  const Eigen::Matrix2d covariance = occupied_moment / occupied - mean * mean.transpose();
  // Eigenvalues of the symmetric 2x2 covariance, closed form.
  const double half_trace = 0.5 * covariance.trace();
  const double spread = std::hypot(0.5 * (covariance(0, 0) - covariance(1, 1)), covariance(0, 1));
  const double largest = half_trace + spread, smallest = half_trace - spread;
  if (!(largest > 0.0) || smallest > 0.35 * largest) return Surroundings::Neither;
  thinness = smallest / largest;
  const double axis =
      0.5 * std::atan2(2.0 * covariance(0, 1), covariance(0, 0) - covariance(1, 1));
  normal = Eigen::Vector2d(-std::sin(axis), std::cos(axis));
  return Surroundings::Face;
}

// A sample this far (m) inside a block's box, on each axis, surely lies in one of the block's
// cells: far above the rounding of a sample's position and of its cell, far below a sample step.
constexpr double kBlockMargin = 1e-6;

// The distance (m) along the ray from `origin` in the unit `direction` up to which its samples
// lie at least kBlockMargin inside the box of the block of cell (column, row) on the side the
// ray leaves by (the ray's current sample is in that block; later ones move away from the side
// it came in by).
double blockExit(const OccupancyGrid& grid, int column, int row, const Eigen::Vector2d& origin,
                 const Eigen::Vector2d& direction) {
  Eigen::Vector2d lower, upper;
  grid.blockBox(column, row, lower, upper);
  double exit = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 2; ++axis) {
    if (direction[axis] > 0.0) {
      exit = std::min(exit, (upper[axis] - kBlockMargin - origin[axis]) / direction[axis]);
    } else if (direction[axis] < 0.0) {
      exit = std::min(exit, (lower[axis] + kBlockMargin - origin[axis]) / direction[axis]);
    }
  }
  return exit;
}

}  // namespace

void ElevatedMap::integrateSonar(const OccupancyGrid& grid, const sensors::SonarReading& reading,
                                 const sensors::SonarParams& sonar, const Eigen::Vector2d& position,
                                 double position_stddev, double yaw_stddev,
                                 const std::vector<Eigen::Vector2d>& robots) {
  if (!(reading.range_max > 0.0) || reading.ranges.empty()) return;  // nothing to trace
  // A reading from an estimate too uncertain for the grid is held back; the others weigh less
  // the more uncertain their estimate.
  if (!(position_stddev >= 0.0) || position_stddev >= params_.max_position_stddev) return;
  const float weight = static_cast<float>(1.0 - position_stddev / params_.max_position_stddev);
  constexpr double kSigmas = 2.0;  // the uncertainty a margin allows for, standard deviations
  // The error of a point at `distance` from the estimated position, m.
  auto uncertainty = [&](double distance) {
    return kSigmas * std::hypot(position_stddev, yaw_stddev * distance);
  };
  const double step = 0.5 * grid.resolution();
  // Rays dense enough to meet every cell the beam covers (a table leg is one cell).
  const int rays = std::max(
      2, 1 + static_cast<int>(std::ceil(sonar.beam_width * reading.range_max / grid.resolution())));
  const double ray_pitch = sonar.beam_width / (rays - 1);
  // The sensor's own sampling of its beam: the angle between its fan's rays.
  const double fan_pitch =
      sonar.fan_horizontal > 1 ? sonar.beam_width / (sonar.fan_horizontal - 1) : sonar.beam_width;
  const double grazing = std::cos(std::max(0.0, sonar.incidence_limit - params_.incidence_margin));
  struct Ray {
    Eigen::Vector2d direction;
    double first = -1.0;  // distance to the first occupied cell, m; -1: none
    RayEvidence evidence = RayEvidence::None;
    bool face = false;  // the first occupied cell is part of a face (a wall, a desk's side)
  };
  std::vector<Ray> traced(static_cast<std::size_t>(rays));
  // The last cell whose surroundings were worked out, and what they gave (the grid does not
  // change during a reading: neighbouring rays mostly meet the same cell first).
  int last_column = -1, last_row = -1;
  Surroundings last_around = Surroundings::Neither;
  Eigen::Vector2d last_normal = Eigen::Vector2d::Zero();
  double last_thinness = 1.0;
  // The distances a ray is sampled at, as stepping from 0 by `step` to range_max gives them.
  std::vector<double> samples;
  for (double distance = 0.0; distance <= reading.range_max; distance += step)
    samples.push_back(distance);
  for (std::size_t k = 0; k < reading.ranges.size(); ++k) {
    const double range = reading.ranges[k];
    const int beam = beams_++;
    // Another MAV in the beam's sector, not beyond the echo: the echo may be that MAV's.
    bool robot_echo = false;
    for (const Eigen::Vector2d& robot : robots) {
      const Eigen::Vector2d towards = robot - position;
      const double distance = towards.norm();
      if (distance - params_.robot_radius > range + params_.tolerance) continue;
      const double off_axis =
          std::abs(std::remainder(std::atan2(towards.y(), towards.x()) - reading.angles[k],
                                  2.0 * M_PI));
      const double reach =
          distance <= params_.robot_radius ? M_PI : std::asin(params_.robot_radius / distance);
      robot_echo = robot_echo || off_axis <= 0.5 * sonar.beam_width + reach;
    }
    // Each ray: the first occupied cell g along it, a hit when the echo is there, one that the
    // echo lies beyond (by more than the tolerance and the uncertainty) otherwise.
    for (int index_of_ray = 0; index_of_ray < rays; ++index_of_ray) {
      Ray& ray = traced[static_cast<std::size_t>(index_of_ray)];
      const double offset = sensors::sonarFanOffset(index_of_ray, rays, sonar.beam_width);
      ray = Ray{Eigen::Vector2d(std::cos(reading.angles[k] + offset),
                                std::sin(reading.angles[k] + offset))};
      for (std::size_t sample = 0; sample < samples.size(); ++sample) {
        const double distance = samples[sample];
        int column = 0, row = 0;
        if (!grid.cellOf(position + distance * ray.direction, column, row)) break;
        if (grid.state(column, row) != CellState::Occupied) {
          // In a block with no occupied cell: the samples that surely lie in it (a margin far
          // above rounding inside its box) are not in an occupied cell either, and are stepped
          // over to the last of them.
          if (!grid.blockHasOccupied(column, row)) {
            const double exit = blockExit(grid, column, row, position, ray.direction);
            std::size_t last = std::clamp<std::size_t>(
                exit > 0.0 ? static_cast<std::size_t>(exit / step) : 0, sample, samples.size() - 1);
            while (last + 1 < samples.size() && samples[last + 1] < exit) ++last;
            while (last > sample && !(samples[last] < exit)) --last;
            sample = last;
          }
          continue;
        }
        ray.first = distance;
        if (std::abs(range - distance) <= params_.tolerance) {
          ray.evidence = RayEvidence::Hit;
          const std::size_t i = index(column, row);
          if (!robot_echo && hit_beam_[i] != beam) {
            hit_beam_[i] = beam;
            hit_[i] += weight;
          }
        } else if (range > distance + params_.tolerance + uncertainty(distance)) {
          if (column != last_column || row != last_row) {
            last_column = column;
            last_row = row;
            last_thinness = 1.0;
            last_around = surroundings(grid, column, row, last_normal, last_thinness);
          }
          const Eigen::Vector2d normal = last_normal;
          const double thinness = last_thinness;
          const Surroundings around = last_around;
          ray.face = around == Surroundings::Face;
          // A grazing ray says nothing: a full-height face there would have lost it too; at a
          // corner or junction no one face tells grazing from square, and nothing counts.
          // A face between the axes may be a staircase of axis-aligned facets (a map image's
          // diagonal wall is one of pixel boxes): the echo is lost on whichever kind of facet the
          // ray meets at more than the limit, so the ray must be steep enough to both kinds.
          const bool between_axes =
              ray.face && thinness <= kStaircaseThinness &&
              std::min(std::abs(normal.x()), std::abs(normal.y())) > kAxisFaceSine;
          const bool steep_to_facets =
              !between_axes ||
              std::min(std::abs(ray.direction.x()), std::abs(ray.direction.y())) >= grazing;
          if (around == Surroundings::Small ||
              (ray.face && std::abs(normal.dot(ray.direction)) >= grazing && steep_to_facets))
            ray.evidence = RayEvidence::Pass;
        }
        break;
      }
    }
    // The passes, each over the occupied run it meets. Over a face, only where the rays within
    // the margin on both sides (the estimate's lateral uncertainty and half the sensor's fan
    // pitch: the beam's own footprint) passed over something too: a ray near the edge of a
    // wall (a door frame) may have gone past it.
    for (int index_of_ray = 0; index_of_ray < rays; ++index_of_ray) {
      const Ray& ray = traced[static_cast<std::size_t>(index_of_ray)];
      if (ray.evidence != RayEvidence::Pass) continue;
      if (ray.face) {
        const double margin = uncertainty(ray.first) + 0.5 * fan_pitch * ray.first;
        const int reach = static_cast<int>(
            std::ceil(std::atan2(margin, std::max(ray.first, step)) / ray_pitch));
        bool inside = true;
        for (int other = index_of_ray - reach; other <= index_of_ray + reach && inside; ++other) {
          inside = other >= 0 && other < rays &&
                   traced[static_cast<std::size_t>(other)].evidence == RayEvidence::Pass;
        }
        if (!inside) continue;
      }
      // Up to the echo, less its tolerance and the uncertainty.
      for (double d = ray.first; d < range - params_.tolerance - uncertainty(d); d += step) {
        int c = 0, r = 0;
        if (!grid.cellOf(position + d * ray.direction, c, r) ||
            grid.state(c, r) != CellState::Occupied)
          break;
        const std::size_t i = index(c, r);
        if (pass_beam_[i] == beam) continue;
        pass_beam_[i] = beam;
        passed_[i] += weight;
      }
    }
  }
}

void ElevatedMap::mergeFrom(const ElevatedMap& other) {
  if (other.width_ != width_ || other.height_ != height_)
    throw std::invalid_argument("ElevatedMap::mergeFrom: maps of another size");
  for (std::size_t i = 0; i < passed_.size(); ++i) {
    passed_[i] = std::max(passed_[i], other.passed_[i]);
    hit_[i] = std::max(hit_[i], other.hit_[i]);
  }
}

std::size_t ElevatedMap::elevatedCount() const {
  std::size_t count = 0;
  for (std::size_t i = 0; i < passed_.size(); ++i) count += elevatedAt(i);
  return count;
}

std::vector<char> ElevatedMap::region(const OccupancyGrid& grid,
                                      std::vector<char>* suspected) const {
  const ElevatedParams& params = params_;
  std::vector<char> result(passed_.size(), 0);
  for (std::size_t i = 0; i < passed_.size(); ++i) result[i] = elevatedAt(i);
  completeOutlines(grid, result);
  const std::vector<char> marks = result;  // the marks and completed outlines
  auto marked = [&marks](std::size_t i) { return marks[i] != 0; };
  // Unknown pockets next to elevated marks, each 4-connected unknown component flooded once;
  // a flood that grows past max_pocket_area is no pocket (and marks its cells open, so that a
  // later flood into the same component knows at once).
  const std::size_t cap = static_cast<std::size_t>(
      std::ceil(params.max_pocket_area / (grid.resolution() * grid.resolution())));
  std::vector<int> flood(passed_.size(), 0);  // which flood reached a cell (0: none)
  int current = 0;
  const std::vector<CellState>& states = grid.states();
  std::vector<int> component, stack, border, outline_seeds;
  constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  // Full-height faces: occupied cells the sonar heard (hit weight of a reading or more) and did
  // not mark elevated.
  auto heardFace = [&](std::size_t i) {
    return states[i] == CellState::Occupied && !marked(i) && hit_[i] >= params.min_pass_weight;
  };
  // The hidden inside of a full-height face (a wall's half, or its stretch, that the LRF never
  // saw because a desk stands against it, its other face seen from the next room): the unknown
  // cells beside a heard face, and the unknown runs along a row or column of at most
  // max_table_span between two heard faces that go on along that line (a wall's run on both
  // sides of the desk; a cabinet's side face across the line does not go on). No pocket reaches
  // them, and they count for neither side of a pocket's border.
  std::vector<char> tall(passed_.size(), 0);
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      const std::size_t i = index(column, row);
      if (states[i] != CellState::Unknown || marked(i)) continue;
      for (const auto& step : kSteps) {
        const int c = column + step[0], r = row + step[1];
        if (c >= 0 && r >= 0 && c < width_ && r < height_ && heardFace(index(c, r))) tall[i] = 1;
      }
    }
  }
  const int max_run = static_cast<int>(std::floor(params.max_table_span / grid.resolution()));
  for (const bool along_rows : {true, false}) {
    const int lines = along_rows ? height_ : width_, length = along_rows ? width_ : height_;
    auto at = [&](int line, int k) { return along_rows ? index(k, line) : index(line, k); };
    for (int line = 0; line < lines; ++line) {
      for (int k = 1; k + 1 < length; ++k) {
        // A heard face at k that goes on at k - 1, then unknown cells (and heard faces among
        // them) up to the last heard face `last`, which goes on at last + 1.
        if (!heardFace(at(line, k)) || states[at(line, k - 1)] != CellState::Occupied) continue;
        int last = k;
        for (int end = k + 1; end < length && end - k <= max_run + 1; ++end) {
          const std::size_t i = at(line, end);
          if (heardFace(i))
            last = end;
          else if (states[i] != CellState::Unknown || marked(i))
            break;
        }
        if (last == k || last + 1 >= length ||
            states[at(line, last + 1)] != CellState::Occupied)
          continue;
        for (int m = k + 1; m < last; ++m) {
          const std::size_t i = at(line, m);
          if (states[i] == CellState::Unknown) tall[i] = 1;
        }
        k = last - 1;
      }
    }
  }
  auto unknownCell = [&](std::size_t i) {
    return states[i] == CellState::Unknown && !marked(i) && !tall[i];
  };
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      if (!marks[index(column, row)]) continue;
      for (const auto& seed_step : kSteps) {
        const int seed_column = column + seed_step[0], seed_row = row + seed_step[1];
        if (seed_column < 0 || seed_row < 0 || seed_column >= width_ || seed_row >= height_)
          continue;
        const std::size_t seed = index(seed_column, seed_row);
        if (flood[seed] != 0 || !unknownCell(seed)) continue;
        ++current;
        component.clear();
        stack.assign(1, static_cast<int>(seed));
        flood[seed] = current;
        // Open: touches the border or a cell an earlier (open) flood reached, or grows too big.
        // An earlier flood that closed a pocket labelled its whole component.
        bool open = false;
        std::size_t bordering = 0, bordering_elevated = 0, bordering_tall = 0;
        border.clear();
        while (!stack.empty() && !open) {
          const int cell = stack.back();
          stack.pop_back();
          component.push_back(cell);
          if (component.size() > cap) open = true;
          const int cell_column = cell % width_, cell_row = cell / width_;
          for (const auto& step : kSteps) {
            const int c = cell_column + step[0], r = cell_row + step[1];
            if (c < 0 || r < 0 || c >= width_ || r >= height_) {
              open = true;
              continue;
            }
            const std::size_t i = index(c, r);
            if (unknownCell(i)) {
              if (flood[i] == 0) {
                flood[i] = current;
                stack.push_back(static_cast<int>(i));
              } else if (flood[i] != current) {
                open = true;
              }
              continue;
            }
            ++bordering;
            bordering_elevated += marked(i);
            bordering_tall += tall[i] || heardFace(i);
            if (states[i] == CellState::Occupied && !marked(i))
              border.push_back(static_cast<int>(i));
          }
        }
        // Enclosed: at least half of what borders it, full-height faces aside, is elevated marks
        // (the rest: the LRF's gaps in a desk's outline, where beams grazing a face freed its
        // cells, and corners), and at least a quarter of all of it (a desk against a wall or in a
        // corner is a pocket; a cabinet's inside with a stray mark is none).
        if (open || bordering_elevated == 0 ||
            2 * bordering_elevated < bordering - bordering_tall || 4 * bordering_elevated < bordering)
          continue;
        for (const int cell : component) result[static_cast<std::size_t>(cell)] = 1;
        outline_seeds.insert(outline_seeds.end(), border.begin(), border.end());
      }
    }
  }
  joinPocketOutlines(grid, outline_seeds, result);
  addTables(grid, result, suspected);
  return result;
}

namespace {

// Floods from cell `seed` (row-major index) the 8-connected occupied cells not yet set in `seen`
// and not set in `outside` (when given) into `group`, setting them in `seen`.
void occupiedGroup(const std::vector<CellState>& states, int width, int height, int seed,
                   const std::vector<char>* outside, std::vector<char>& seen,
                   std::vector<int>& group) {
  group.clear();
  std::vector<int> stack{seed};
  seen[static_cast<std::size_t>(seed)] = 1;
  while (!stack.empty()) {
    const int cell = stack.back();
    stack.pop_back();
    group.push_back(cell);
    const int column = cell % width, row = cell / width;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int c = column + dc, r = row + dr;
        if (c < 0 || r < 0 || c >= width || r >= height) continue;
        const std::size_t i = static_cast<std::size_t>(r) * width + c;
        if (seen[i] || states[i] != CellState::Occupied || (outside != nullptr && (*outside)[i]))
          continue;
        seen[i] = 1;
        stack.push_back(static_cast<int>(i));
      }
    }
  }
}

}  // namespace

void ElevatedMap::joinPocketOutlines(const OccupancyGrid& grid, const std::vector<int>& seeds,
                                     std::vector<char>& region) const {
  const std::vector<CellState>& states = grid.states();
  const int max_span = static_cast<int>(std::floor(params_.max_table_span / grid.resolution()));
  std::vector<char> seen(region.size(), 0);
  std::vector<int> group;
  for (const int seed : seeds) {
    if (seen[static_cast<std::size_t>(seed)] || region[static_cast<std::size_t>(seed)]) continue;
    // The 8-connected group of occupied cells outside the region around the seed.
    occupiedGroup(states, width_, height_, seed, &region, seen, group);
    std::size_t heard = 0;
    int min_column = width_, max_column = -1, min_row = height_, max_row = -1;
    for (const int cell : group) {
      heard += hit_[static_cast<std::size_t>(cell)] >= params_.min_pass_weight;
      const int column = cell % width_, row = cell / width_;
      min_column = std::min(min_column, column);
      max_column = std::max(max_column, column);
      min_row = std::min(min_row, row);
      max_row = std::max(max_row, row);
    }
    const double size = static_cast<double>(group.size());
    if (max_column - min_column > max_span || max_row - min_row > max_span ||
        static_cast<double>(heard) > params_.max_heard_fraction * size)
      continue;
    for (const int cell : group) region[static_cast<std::size_t>(cell)] = 1;
  }
}

void ElevatedMap::completeOutlines(const OccupancyGrid& grid, std::vector<char>& marks) const {
  const std::vector<CellState>& states = grid.states();
  std::vector<char> seen(marks.size(), 0);
  std::vector<int> group;
  for (std::size_t seed = 0; seed < marks.size(); ++seed) {
    if (seen[seed] || !marks[seed] || states[seed] != CellState::Occupied) continue;
    // The 8-connected group of occupied cells around a mark.
    occupiedGroup(states, width_, height_, static_cast<int>(seed), nullptr, seen, group);
    std::size_t marked = 0, heard = 0;
    for (const int cell : group) {
      marked += marks[static_cast<std::size_t>(cell)] != 0;
      heard += hit_[static_cast<std::size_t>(cell)] >= params_.min_pass_weight;
    }
    const double size = static_cast<double>(group.size());
    if (static_cast<double>(marked) < params_.outline_fraction * size ||
        static_cast<double>(heard) > params_.max_heard_fraction * size)
      continue;
    for (const int cell : group) marks[static_cast<std::size_t>(cell)] = 1;
  }
}

void ElevatedMap::addTables(const OccupancyGrid& grid, std::vector<char>& region,
                            std::vector<char>* suspected) const {
  const ElevatedParams& params = params_;
  if (suspected != nullptr) suspected->assign(passed_.size(), 0);
  const double resolution = grid.resolution();
  // Leg candidates: 8-connected groups of occupied or elevated cells at most max_leg_size
  // across (plus a cell for the rasterisation), standing in open floor: at least three quarters
  // of the cells around them known free (a stray mark on a wall or in clutter touches more).
  const int max_leg_cells = std::max(1, static_cast<int>(std::floor(params.max_leg_size /
                                                                     resolution + 1e-9)) + 1);
  struct Leg {
    Eigen::Vector2d centre;  // world, m
    bool marked = false;     // one of its cells is elevated: the sonar passed over it
    bool occupied = false;   // one of its cells is occupied: the LRF saw an obstacle
    std::vector<int> cells;
  };
  std::vector<Leg> legs;
  std::vector<char> visited(passed_.size(), 0);
  std::vector<char> in_leg(passed_.size(), 0);
  auto solid = [&](int c, int r) {
    return grid.state(c, r) == CellState::Occupied || elevated(c, r);
  };
  std::vector<int> stack;
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      const std::size_t start = index(column, row);
      if (visited[start] || !solid(column, row)) continue;
      visited[start] = 1;
      stack.assign(1, static_cast<int>(start));
      Leg leg;
      int low_c = column, high_c = column, low_r = row, high_r = row;
      bool small = true;
      while (!stack.empty()) {
        const int cell = stack.back();
        stack.pop_back();
        const int cell_column = cell % width_, cell_row = cell / width_;
        leg.cells.push_back(cell);
        leg.marked = leg.marked || elevated(cell_column, cell_row);
        leg.occupied = leg.occupied || grid.state(cell_column, cell_row) == CellState::Occupied;
        low_c = std::min(low_c, cell_column);
        high_c = std::max(high_c, cell_column);
        low_r = std::min(low_r, cell_row);
        high_r = std::max(high_r, cell_row);
        small = small && high_c - low_c < max_leg_cells && high_r - low_r < max_leg_cells;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int c = cell_column + dx, r = cell_row + dy;
            if (c < 0 || r < 0 || c >= width_ || r >= height_) continue;
            const std::size_t i = index(c, r);
            if (visited[i] || !solid(c, r)) continue;
            visited[i] = 1;
            stack.push_back(static_cast<int>(i));
          }
        }
      }
      if (!small) continue;
      // The ring around the group: the cells next to it that are not in it.
      int ring = 0, ring_free = 0;
      bool inside_grid = true;
      for (const int cell : leg.cells) in_leg[static_cast<std::size_t>(cell)] = 1;
      for (int r = low_r - 1; r <= high_r + 1; ++r) {
        for (int c = low_c - 1; c <= high_c + 1; ++c) {
          if (c < 0 || r < 0 || c >= width_ || r >= height_) {
            inside_grid = false;
            continue;
          }
          if (in_leg[index(c, r)]) continue;
          ++ring;
          ring_free += grid.state(c, r) == CellState::Free;
        }
      }
      for (const int cell : leg.cells) in_leg[static_cast<std::size_t>(cell)] = 0;
      if (!inside_grid || 4 * ring_free < 3 * ring) continue;
      leg.centre = Eigen::Vector2d::Zero();
      for (const int cell : leg.cells) leg.centre += grid.centre(cell % width_, cell / width_);
      leg.centre /= static_cast<double>(leg.cells.size());
      legs.push_back(std::move(leg));
    }
  }
  if (legs.size() < 3) return;
  // Candidate tops: rectangles with a leg at three corners or four (a right angle within
  // max_corner_error at the corner leg, sides min_table_width to max_table_span, area at most
  // max_table_area), at least two of the legs marked, the fourth corner a leg when one stands
  // within a leg's size of it.
  struct Top {
    Eigen::Vector2d corner, first, second;  // the corner leg and the sides from it, m
    std::vector<std::size_t> legs;
    int conflicts = 0;
  };
  std::vector<Top> tops, weak;  // weak: fewer than two legs marked (suspected tables)
  const double corner_tolerance = std::max(params.max_leg_size, 2.0 * resolution);
  auto legNear = [&](const Eigen::Vector2d& point) -> int {
    for (std::size_t k = 0; k < legs.size(); ++k)
      if ((legs[k].centre - point).norm() <= corner_tolerance) return static_cast<int>(k);
    return -1;
  };
  const double max_cosine = std::sin(params.max_corner_error);
  for (std::size_t a = 0; a < legs.size(); ++a) {
    for (std::size_t b = 0; b < legs.size(); ++b) {
      if (b == a) continue;
      const Eigen::Vector2d ab = legs[b].centre - legs[a].centre;
      if (ab.norm() < params.min_table_width || ab.norm() > params.max_table_span) continue;
      for (std::size_t c = b + 1; c < legs.size(); ++c) {
        if (c == a) continue;
        const Eigen::Vector2d ac = legs[c].centre - legs[a].centre;
        if (ac.norm() < params.min_table_width || ac.norm() > params.max_table_span) continue;
        if (std::abs(ab.dot(ac)) > max_cosine * ab.norm() * ac.norm()) continue;  // no right angle
        if (std::abs(ab.x() * ac.y() - ab.y() * ac.x()) > params.max_table_area) continue;
        const int fourth = legNear(legs[a].centre + ab + ac);
        Top top{legs[a].centre, ab, ac, {a, b, c}};
        if (fourth >= 0) {
          // A four-legged top is found from each of its corners: keep it once, from its lowest.
          if (static_cast<std::size_t>(fourth) < a || b < a || c < a) continue;
          top.legs.push_back(static_cast<std::size_t>(fourth));
        }
        int marked = 0;
        for (const std::size_t k : top.legs) marked += legs[k].marked;
        if (marked < 2 && suspected == nullptr) continue;
        // Under a top lies open floor: no obstacle but its legs inside the rectangle.
        bool open = true;
        const Eigen::Vector2d centre = top.corner + 0.5 * (ab + ac);
        const Eigen::Vector2d u = ab.normalized(), v = ac.normalized();
        const double half_u = 0.5 * ab.norm() - corner_tolerance;
        const double half_v = 0.5 * ac.norm() - corner_tolerance;
        for (double x = -half_u; x <= half_u && open; x += 0.5 * resolution) {
          for (double y = -half_v; y <= half_v && open; y += 0.5 * resolution) {
            int column = 0, row = 0;
            if (grid.cellOf(centre + x * u + y * v, column, row) &&
                grid.state(column, row) == CellState::Occupied)
              open = false;
          }
        }
        // Nor another leg inside or on its sides (two tables in a row make the rectangle around
        // both, whose sides pass through their inner legs).
        for (std::size_t k = 0; k < legs.size() && open; ++k) {
          if (std::find(top.legs.begin(), top.legs.end(), k) != top.legs.end()) continue;
          if (!legs[k].occupied) continue;  // depth marks on a top, no obstacle
          // The leg's place in the rectangle's own (oblique) coordinates, m along each side.
          const Eigen::Vector2d offset = legs[k].centre - top.corner;
          const double area = ab.x() * ac.y() - ab.y() * ac.x();
          const double along = (offset.x() * ac.y() - offset.y() * ac.x()) / area * ab.norm();
          const double across = (ab.x() * offset.y() - ab.y() * offset.x()) / area * ac.norm();
          open = along < -resolution || along > ab.norm() + resolution || across < -resolution ||
                 across > ac.norm() + resolution;
        }
        if (open) (marked >= 2 ? tops : weak).push_back(std::move(top));
      }
    }
  }
  // Each leg carries one top. Tops that share legs conflict (two tables side by side also make
  // the rectangle of the gap between them, or one around both): four-legged tops first, then
  // the ones with the fewest conflicts, then the smallest.
  auto order = [](std::vector<Top>& list) {
    for (Top& top : list) {
      for (const Top& other : list) {
        if (&other == &top) continue;
        bool shared = false;
        for (const std::size_t k : top.legs)
          shared = shared || std::find(other.legs.begin(), other.legs.end(), k) != other.legs.end();
        top.conflicts += shared;
      }
    }
    std::stable_sort(list.begin(), list.end(), [](const Top& x, const Top& y) {
      if (x.legs.size() != y.legs.size()) return x.legs.size() > y.legs.size();
      if (x.conflicts != y.conflicts) return x.conflicts < y.conflicts;
      return std::abs(x.first.x() * x.second.y() - x.first.y() * x.second.x()) <
             std::abs(y.first.x() * y.second.y() - y.first.y() * y.second.x());
    });
  };
  order(tops);
  std::vector<char> claimed(legs.size(), 0);
  auto claim = [&](const std::vector<Top>& list, std::vector<char>& out) {
    for (const Top& top : list) {
      bool free_legs = true;
      for (const std::size_t k : top.legs) free_legs = free_legs && !claimed[k];
      if (!free_legs) continue;
      for (const std::size_t k : top.legs) claimed[k] = 1;
      // The rectangle's cells (centres inside it, the legs' centres its corners).
      std::vector<cv::Point> corners;
      for (const Eigen::Vector2d& point :
           {top.corner, Eigen::Vector2d(top.corner + top.first),
            Eigen::Vector2d(top.corner + top.first + top.second),
            Eigen::Vector2d(top.corner + top.second)}) {
        const Eigen::Vector2d local = (point - grid.origin()) / resolution;
        corners.emplace_back(static_cast<int>(std::lround(local.x() - 0.5)),
                             static_cast<int>(std::lround(local.y() - 0.5)));
      }
      cv::Mat mask = cv::Mat::zeros(height_, width_, CV_8U);
      cv::fillConvexPoly(mask, corners, cv::Scalar(1));
      for (int row = 0; row < height_; ++row) {
        const uchar* line = mask.ptr<uchar>(row);
        for (int column = 0; column < width_; ++column) {
          if (line[column] && grid.state(column, row) != CellState::Occupied)
            out[index(column, row)] = 1;
        }
      }
    }
  };
  claim(tops, region);  // the tables join the region
  if (suspected != nullptr) {
    // The suspected tables whose legs no table took: only their tops, for a look from above.
    order(weak);
    claim(weak, *suspected);
  }
}

std::vector<char> unmappedElevated(const std::vector<char>& region, const std::vector<char>& seen) {
  std::vector<char> result = region;
  if (!seen.empty()) {
    for (std::size_t i = 0; i < result.size(); ++i) result[i] = result[i] && !seen[i];
  }
  return result;
}

std::vector<char> mappedFromAbove(const OccupancyGrid& grid, const std::vector<char>& area,
                                  const AerialMap& aerial) {
  const int width = grid.width(), height = grid.height();
  // The cells of `area` with all of it within kToplessInset cells (square; off the grid: not A).
  const cv::Mat area_mask(height, width, CV_8U, const_cast<char*>(area.data()));
  cv::Mat inner;
  cv::erode(area_mask, inner,
            cv::getStructuringElement(cv::MORPH_RECT,
                                      cv::Size(2 * kToplessInset + 1, 2 * kToplessInset + 1)),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<char> mapped = aerial.seenMask();
  for (int row = 0; row < height; ++row) {
    const uchar* line = inner.ptr<uchar>(row);
    for (int column = 0; column < width; ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      if (mapped[i] && line[column] && !aerial.hasTop(column, row) && !aerial.tooClose(column, row))
        mapped[i] = 0;
    }
  }
  return mapped;
}

std::vector<char> lowObstacleCells(const OccupancyGrid& grid, const std::vector<char>& region,
                                   const AerialMap& aerial, const ElevatedParams& params) {
  std::vector<char> low(region.size(), 0);
  for (const Frontier& group : groupCells(region, grid.width(), grid.height(), 1)) {
    std::size_t too_close = 0, tops = 0;
    for (const Cell& cell : group.cells) {
      too_close += aerial.tooClose(cell.column, cell.row);
      tops += aerial.hasTop(cell.column, cell.row);
    }
    if (too_close < static_cast<std::size_t>(params.low_min_too_close) ||
        static_cast<double>(tops) > params.low_max_top_fraction * group.cells.size())
      continue;
    for (const Cell& cell : group.cells)
      low[static_cast<std::size_t>(cell.row) * grid.width() + cell.column] = 1;
  }
  return low;
}

std::vector<char> unexploredFromAbove(const OccupancyGrid& grid, const std::vector<char>& region,
                                      const std::vector<char>& seen) {
  std::vector<char> result = region;
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      result[i] = (result[i] || grid.state(column, row) == CellState::Unknown) &&
                  (seen.empty() || !seen[i]);
    }
  }
  return result;
}

namespace {

// Calls visit(offset) for each cell set in `cells` whose centre lies within `radius` m of
// `point`, with offset = centre - point.
template <typename Visit>
void forCellsWithin(const OccupancyGrid& grid, const std::vector<char>& cells,
                    const Eigen::Vector2d& point, double radius, Visit visit) {
  const Eigen::Vector2d cell = (point - grid.origin()) / grid.resolution();
  const int reach = static_cast<int>(std::ceil(radius / grid.resolution())) + 1;
  const int centre_column = static_cast<int>(std::floor(cell.x()));
  const int centre_row = static_cast<int>(std::floor(cell.y()));
  for (int row = std::max(0, centre_row - reach);
       row <= std::min(grid.height() - 1, centre_row + reach); ++row) {
    for (int column = std::max(0, centre_column - reach);
         column <= std::min(grid.width() - 1, centre_column + reach); ++column) {
      if (!cells[static_cast<std::size_t>(row) * grid.width() + column]) continue;
      const Eigen::Vector2d offset = grid.centre(column, row) - point;
      if (offset.norm() <= radius) visit(offset);
    }
  }
}

}  // namespace

double unmappedArea(const OccupancyGrid& grid, const std::vector<char>& unmapped,
                    const Eigen::Vector2d& point, double radius) {
  int count = 0;
  forCellsWithin(grid, unmapped, point, radius, [&](const Eigen::Vector2d&) { ++count; });
  return count * grid.resolution() * grid.resolution();
}

double directionTo(const OccupancyGrid& grid, const std::vector<char>& cells,
                   const Eigen::Vector2d& point, double radius) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  forCellsWithin(grid, cells, point, radius, [&](const Eigen::Vector2d& offset) { sum += offset; });
  return sum.norm() > 1e-12 ? std::atan2(sum.y(), sum.x()) : 0.0;
}

std::vector<Candidate> ElevatedMap::lookCandidates(const OccupancyGrid& grid,
                                                   const std::vector<char>& region,
                                                   const std::vector<char>& suspected,
                                                   const std::vector<char>& seen,
                                                   const FrontierParams& frontier_params,
                                                   std::vector<char>& look) const {
  const ElevatedParams& params = params_;
  const std::vector<CellState>& states = grid.states();
  const std::size_t cells = states.size();
  auto seenAt = [&](std::size_t i) { return !seen.empty() && seen[i] != 0; };
  auto occupied = [&](std::size_t i) { return states[i] == CellState::Occupied; };
  // A wall's stretch the LRF never saw because something stands against it: unknown runs along
  // a row or column, at most max_table_span long, between two occupied cells that go on along
  // that line. They close a pocket against the wall (an outer wall's far side is unknown too).
  std::vector<char> hidden_wall(cells, 0);
  const int max_run = static_cast<int>(std::floor(params.max_table_span / grid.resolution()));
  for (const bool along_rows : {true, false}) {
    const int lines = along_rows ? height_ : width_, length = along_rows ? width_ : height_;
    auto at = [&](int line, int k) { return along_rows ? index(k, line) : index(line, k); };
    for (int line = 0; line < lines; ++line) {
      for (int k = 1; k + 2 < length; ++k) {
        // An occupied cell at k that goes on at k - 1, then unknown cells (occupied ones among
        // them) up to the last occupied cell `last`, which goes on at last + 1.
        if (!occupied(at(line, k)) || !occupied(at(line, k - 1)) ||
            states[at(line, k + 1)] != CellState::Unknown)
          continue;
        int last = k;
        for (int end = k + 1; end + 1 < length && end - k <= max_run + 1; ++end) {
          const std::size_t i = at(line, end);
          if (occupied(i)) {
            if (!occupied(at(line, end + 1))) continue;  // a stray hit within the stretch
            last = end;
            break;
          }
          if (states[i] != CellState::Unknown) break;
        }
        if (last == k) continue;
        for (int m = k + 1; m < last; ++m) {
          if (states[at(line, m)] == CellState::Unknown) hidden_wall[at(line, m)] = 1;
        }
        k = last - 1;
      }
    }
  }
  // Unknown pockets: 4-connected components of unknown cells outside the region, not seen from
  // above and not a wall's hidden stretch, of at least min_unknown_area, not touching the grid's
  // border (the outside of the building), and as wide as a table somewhere (a 7 x 7 block of
  // 0.05 m cells at min_table_width 0.4 m: no wall's inside).
  auto hidden = [&](std::size_t i) {
    return states[i] == CellState::Unknown && !region[i] && !seenAt(i) && !hidden_wall[i];
  };
  cv::Mat hidden_mask(height_, width_, CV_8U);
  for (int row = 0; row < height_; ++row) {
    uchar* line = hidden_mask.ptr<uchar>(row);
    for (int column = 0; column < width_; ++column) line[column] = hidden(index(column, row));
  }
  const int half_width = std::max(
      0, static_cast<int>(std::floor(0.5 * params.min_table_width / grid.resolution() + 1e-9)) - 1);
  cv::Mat wide;
  cv::erode(hidden_mask, wide,
            cv::getStructuringElement(cv::MORPH_RECT,
                                      cv::Size(2 * half_width + 1, 2 * half_width + 1)),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  const std::size_t min_cells = static_cast<std::size_t>(std::ceil(
      frontier_params.min_unknown_area / (grid.resolution() * grid.resolution()) - 1e-9));
  cv::Mat labels, stats, centroids;
  const int count =
      cv::connectedComponentsWithStats(hidden_mask, labels, stats, centroids, 4, CV_32S);
  std::vector<char> pocket(static_cast<std::size_t>(count), 0);  // per label: a pocket
  for (int label = 1; label < count; ++label) {
    const int left = stats.at<int>(label, cv::CC_STAT_LEFT);
    const int top = stats.at<int>(label, cv::CC_STAT_TOP);
    const bool border = left == 0 || top == 0 ||
                        left + stats.at<int>(label, cv::CC_STAT_WIDTH) == width_ ||
                        top + stats.at<int>(label, cv::CC_STAT_HEIGHT) == height_;
    const auto area = static_cast<std::size_t>(stats.at<int>(label, cv::CC_STAT_AREA));
    pocket[static_cast<std::size_t>(label)] =
        !border && area >= std::max<std::size_t>(1, min_cells);
  }
  std::vector<char> is_wide(static_cast<std::size_t>(count), 0);
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      if (wide.at<uchar>(row, column))
        is_wide[static_cast<std::size_t>(labels.at<int>(row, column))] = 1;
    }
  }
  look.assign(cells, 0);
  cv::Mat pockets = cv::Mat::zeros(height_, width_, CV_8U);
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      const auto label = static_cast<std::size_t>(labels.at<int>(row, column));
      if (label == 0 || !pocket[label] || !is_wide[label]) continue;
      look[index(column, row)] = 1;
      pockets.at<uchar>(row, column) = 1;
    }
  }
  // Their rim: free cells outside the region with a pocket cell within two cells (through its
  // outline, or beside it where the LRF only grazed its face).
  cv::Mat near_pocket;
  cv::dilate(pockets, near_pocket, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)),
             cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<char> edge(cells, 0);
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      const std::size_t i = index(column, row);
      edge[i] = states[i] == CellState::Free && !region[i] && near_pocket.at<uchar>(row, column);
    }
  }
  // The suspected tops not seen from above yet.
  std::vector<char> top(cells, 0);
  for (std::size_t i = 0; i < cells; ++i) {
    top[i] = !suspected.empty() && suspected[i] && !region[i] && !seenAt(i);
    if (top[i]) look[i] = 1;
  }
  // A full-height face the sonar heard within the footprint, and no elevated mark there: a
  // cabinet or a wall looked at already.
  const int reach = static_cast<int>(std::ceil(params.footprint / grid.resolution()));
  auto heardOnly = [&](const Eigen::Vector2d& point) {
    int column = 0, row = 0;
    grid.cellOf(point, column, row);
    bool heard = false;
    for (int r = std::max(0, row - reach); r <= std::min(height_ - 1, row + reach); ++r) {
      for (int c = std::max(0, column - reach); c <= std::min(width_ - 1, column + reach); ++c) {
        const std::size_t i = index(c, r);
        if (elevatedAt(i) || region[i]) return false;
        heard = heard || (states[i] == CellState::Occupied && hit_[i] >= params.min_pass_weight);
      }
    }
    return heard;
  };
  std::vector<Candidate> candidates;
  auto add = [&](const Eigen::Vector2d& position) {
    if (heardOnly(position)) return;
    Candidate candidate;
    candidate.kind = CandidateKind::PassiveMav;
    candidate.position = position;
    candidate.gain = unmappedArea(grid, look, position, params.footprint);
    candidate.yaw = directionTo(grid, look, position, params.footprint);
    candidate.look = true;
    candidates.push_back(candidate);
  };
  const std::size_t piece = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(frontier_params.cluster_length / grid.resolution())));
  for (const Frontier& group : groupCells(edge, width_, height_, params.look_min_size)) {
    for (std::size_t first = 0; first < group.cells.size(); first += piece) {
      const Cell middle = group.cells[std::min(group.cells.size() - 1, first + piece / 2)];
      add(grid.centre(middle.column, middle.row));
    }
  }
  // One look at the centre of each suspected top not seen yet.
  for (const Frontier& group : groupCells(top, width_, height_, 1)) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const Cell& cell : group.cells) centre += grid.centre(cell.column, cell.row);
    add(centre / static_cast<double>(group.cells.size()));
  }
  return candidates;
}

namespace {

// True when all four neighbours of cell (column, row) lie in `region` (row by row, width x
// height; outside the grid is outside the region).
bool neighboursInRegion(const std::vector<char>& region, int width, int height, int column,
                        int row) {
  auto in = [&](int c, int r) {
    return c >= 0 && r >= 0 && c < width && r < height &&
           region[static_cast<std::size_t>(r) * width + c];
  };
  return in(column + 1, row) && in(column - 1, row) && in(column, row + 1) && in(column, row - 1);
}

}  // namespace

std::vector<Candidate> passiveMavCandidates(const OccupancyGrid& grid,
                                            const std::vector<char>& region,
                                            const std::vector<char>& seen,
                                            const ElevatedParams& params,
                                            const FrontierParams& frontier_params) {
  params.validate();
  const int width = grid.width(), height = grid.height();
  const std::vector<char> unmapped = unmappedElevated(region, seen);
  const std::vector<char> unexplored = unexploredFromAbove(grid, region, seen);
  // Boundary cells: unmapped region cells with a 4-neighbour outside the region.
  std::vector<char> boundary(region.size(), 0);
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      if (unmapped[i] && !neighboursInRegion(region, width, height, column, row)) boundary[i] = 1;
    }
  }
  const std::vector<Frontier> groups = groupCells(boundary, width, height, params.min_size);
  // One candidate per piece of cluster_length, at its middle cell.
  std::vector<Candidate> candidates;
  const std::size_t piece = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(frontier_params.cluster_length / grid.resolution())));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& cells = groups[g].cells;
    for (std::size_t first = 0; first < cells.size(); first += piece) {
      const Cell middle = cells[std::min(cells.size() - 1, first + piece / 2)];
      Candidate candidate;
      candidate.kind = CandidateKind::PassiveMav;
      candidate.position = grid.centre(middle.column, middle.row);
      candidate.frontier = static_cast<int>(g);
      candidate.gain = unmappedArea(grid, unexplored, candidate.position, params.footprint);
      candidate.yaw = directionTo(grid, unexplored, candidate.position, params.footprint);
      candidates.push_back(candidate);
    }
  }
  return candidates;
}

std::vector<Candidate> holeCandidates(const OccupancyGrid& grid, const std::vector<char>& region,
                                      const std::vector<char>& seen, const ElevatedParams& params) {
  params.validate();
  const int width = grid.width(), height = grid.height();
  const std::vector<char> unmapped = unmappedElevated(region, seen);
  const std::vector<char> unexplored = unexploredFromAbove(grid, region, seen);
  std::vector<Candidate> candidates;
  const std::vector<Frontier> groups = groupCells(unmapped, width, height, 1);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::vector<Cell>& cells = groups[g].cells;
    const bool enclosed = std::all_of(cells.begin(), cells.end(), [&](const Cell& cell) {
      return neighboursInRegion(region, width, height, cell.column, cell.row);
    });
    if (!enclosed) continue;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const Cell& cell : cells) centroid += grid.centre(cell.column, cell.row);
    centroid /= static_cast<double>(cells.size());
    Candidate candidate;
    candidate.kind = CandidateKind::Mav;
    candidate.hole = true;
    candidate.frontier = static_cast<int>(g);
    double best = std::numeric_limits<double>::infinity();
    for (const Cell& cell : cells) {
      const double distance = (grid.centre(cell.column, cell.row) - centroid).norm();
      if (distance < best) {
        best = distance;
        candidate.position = grid.centre(cell.column, cell.row);
      }
    }
    candidate.gain = unmappedArea(grid, unexplored, candidate.position, params.footprint);
    candidate.yaw = directionTo(grid, unexplored, candidate.position, params.footprint);
    candidates.push_back(candidate);
  }
  return candidates;
}

}  // namespace ugvmav::planner
