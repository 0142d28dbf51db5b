#include "robots/safety.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ugvmav::robots {

namespace {
// How far (m) in front of the line across a nearer mapped cell's bearing a farther one may lie
// and still count as behind it: half a 5 cm cell (a diagonal wall's cells are a staircase).
constexpr double kMappedLineTolerance = 0.025;
}  // namespace

const world::KeyTable<SafetyParams>& safetyKeys() {
  using K = world::KeyMaker<SafetyParams>;
  using world::Range;
  static const world::KeyTable<SafetyParams> keys = {
      K::flag("enabled",
              "every robot keeps clear of what its own sensors see and of its team mates "
              "(false: robots go where they are told and may touch)",
              [](auto& s) -> auto& { return s.enabled; }),
      K::number("ugv_margin", Range::closedOpen(0, 1), "m",
                "clearance a UGV keeps beyond its hull to the points of its LRF",
                [](auto& s) -> auto& { return s.ugv_margin; }),
      K::number("mav_margin", Range::closedOpen(0, 1), "m",
                "clearance a MAV keeps beyond its hull to its sonar echoes",
                [](auto& s) -> auto& { return s.mav_margin; }),
      K::number("robot_margin", Range::closedOpen(0, 2), "m",
                "extra clearance a robot keeps to another robot's hull",
                [](auto& s) -> auto& { return s.robot_margin; }),
      K::number("uncertainty_sigmas", Range::closedOpen(0, 10), "",
                "a MAV's margin grows by this many standard deviations of its position "
                "uncertainty since its last marker fix",
                [](auto& s) -> auto& { return s.uncertainty_sigmas; }),
      K::number("max_uncertainty_margin", Range::closedOpen(0, 1), "m",
                "the growth of a MAV's margin is capped here",
                [](auto& s) -> auto& { return s.max_uncertainty_margin; }),
      K::number("reaction_time", Range::closedOpen(0, 5), "s",
                "delay (sensor period and control) covered before braking starts",
                [](auto& s) -> auto& { return s.reaction_time; }),
      K::number("ugv_deceleration", Range::open(0, 20), "m/s^2",
                "braking a UGV's stopping distance assumes",
                [](auto& s) -> auto& { return s.ugv_deceleration; }),
      K::number("mav_approach_rate", Range::open(0, 20), "1/s",
                "a MAV approaches an obstacle at most at this rate times the gap left",
                [](auto& s) -> auto& { return s.mav_approach_rate; }),
      K::number("blocked_time", Range::open(0, 3600), "s",
                "a UGV its safety layer has held this long gives its path up and is re-routed",
                [](auto& s) -> auto& { return s.blocked_time; }),
  };
  return keys;
}

void SafetyParams::validate() const { world::checkKeyRanges(safetyKeys(), *this, "robots.safety"); }

ObstacleIndex::ObstacleIndex(std::vector<Obstacle> obstacles, double cell)
    : obstacles_(std::move(obstacles)), cell_(cell) {
  if (obstacles_.empty()) return;
  Eigen::Vector2d lower = obstacles_.front().centre, upper = lower;
  for (const Obstacle& obstacle : obstacles_) {
    lower = lower.cwiseMin(obstacle.centre);
    upper = upper.cwiseMax(obstacle.centre);
    max_radius_ = std::max(max_radius_, obstacle.radius);
  }
  origin_ = lower;
  if (obstacles_.size() <= 32) {  // a few obstacles (the other robots): one cell
    columns_ = rows_ = 1;
    starts_ = {0, obstacles_.size()};
    order_.resize(obstacles_.size());
    for (std::size_t k = 0; k < order_.size(); ++k) order_[k] = k;
    grouped_ = obstacles_;
    return;
  }
  // Obstacles far apart get coarser cells: never many more cells than obstacles.
  const double limit = 16.0 * static_cast<double>(obstacles_.size()) + 256.0;
  while ((std::floor((upper.x() - lower.x()) / cell_) + 1.0) *
             (std::floor((upper.y() - lower.y()) / cell_) + 1.0) >
         limit)
    cell_ *= 2.0;
  columns_ = static_cast<long>(std::floor((upper.x() - lower.x()) / cell_)) + 1;
  rows_ = static_cast<long>(std::floor((upper.y() - lower.y()) / cell_)) + 1;
  // A counting sort by cell.
  std::vector<std::size_t> bucket_of(obstacles_.size());
  starts_.assign(static_cast<std::size_t>(columns_ * rows_) + 1, 0);
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const long column = std::clamp(columnOf(obstacles_[k].centre.x()), 0L, columns_ - 1);
    const long row = std::clamp(rowOf(obstacles_[k].centre.y()), 0L, rows_ - 1);
    bucket_of[k] = static_cast<std::size_t>(row * columns_ + column);
    ++starts_[bucket_of[k] + 1];
  }
  for (std::size_t b = 1; b < starts_.size(); ++b) starts_[b] += starts_[b - 1];
  order_.resize(obstacles_.size());
  std::vector<std::size_t> fill(starts_.begin(), starts_.end() - 1);
  for (std::size_t k = 0; k < obstacles_.size(); ++k) order_[fill[bucket_of[k]]++] = k;
  grouped_.resize(order_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) grouped_[k] = obstacles_[order_[k]];
}

// A coordinate's cell (monotonic in it, so that a query's box holds the cell of every centre in
// it).
long ObstacleIndex::columnOf(double x) const {
  return static_cast<long>(std::floor((x - origin_.x()) / cell_));
}

long ObstacleIndex::rowOf(double y) const {
  return static_cast<long>(std::floor((y - origin_.y()) / cell_));
}

namespace {
// The length (m) of the stopping arc the dynamic window checks at speed `speed` (m/s): the
// reaction time's travel, the braking distance, and 2 cm.
double stoppingArc(double speed, const SafetyParams& params) {
  const double v = std::abs(speed);
  return v * params.reaction_time + v * v / (2.0 * params.ugv_deceleration) + 0.02;
}
}  // namespace

double ugvSafetyReach(double speed, double radius, const SafetyParams& params) {
  // Only an obstacle within the full-speed stopping arc's length plus the hull and the margin
  // (a micrometre more for rounding) can fail an arc of safeUgvCommand; one farther away cannot
  // be the nearest of those that do, nor lower the clearance now below the margin.
  return stoppingArc(speed, params) + radius + params.ugv_margin + 1e-6;
}

SafeDrive safeUgvCommand(double speed, double turn_rate, const Eigen::Vector2d& position,
                         double yaw, double radius, const std::vector<Obstacle>& obstacles,
                         const SafetyParams& params, double max_turn_rate) {
  const ObstacleIndex index(obstacles);
  return safeUgvCommand(speed, turn_rate, position, yaw, radius,
                        std::vector<const ObstacleIndex*>{&index}, params, max_turn_rate);
}

SafeDrive safeUgvCommand(double speed, double turn_rate, const Eigen::Vector2d& position,
                         double yaw, double radius,
                         const std::vector<const ObstacleIndex*>& obstacle_sets,
                         const SafetyParams& params, double max_turn_rate) {
  SafeDrive drive{speed, turn_rate, false};
  if (!params.enabled || speed == 0.0) return drive;
  const double full = std::abs(speed);
  const double reach = full * params.reaction_time +
                       full * full / (2.0 * params.ugv_deceleration) + radius +
                       params.ugv_margin + 0.1;
  // Bounds below use the triangle inequality; this slack (m) covers their rounding, so that
  // what they leave out could never have decided anything.
  constexpr double kSlack = 1e-9;
  const double gather = ugvSafetyReach(speed, radius, params);
  // The obstacles within `gather`, with their distances from the robot's centre to their discs
  // (m) and their places in the concatenated list (which one is the nearest, of equals, is the
  // first there).
  // (Scratch lists kept per thread between calls: a UGV's safety layer runs every physics step.)
  thread_local std::vector<const Obstacle*> near;
  thread_local std::vector<double> near_distance;
  thread_local std::vector<std::size_t> near_place;
  near.clear();
  near_distance.clear();
  near_place.clear();
  std::size_t offset_of_set = 0;
  for (const ObstacleIndex* set : obstacle_sets) {
    set->forEachNear(position, gather + kSlack, [&](std::size_t k, const Obstacle& obstacle) {
      const Eigen::Vector2d offset = obstacle.centre - position;
      if (std::abs(offset.x()) - obstacle.radius > gather + kSlack ||
          std::abs(offset.y()) - obstacle.radius > gather + kSlack)
        return;
      const double distance = offset.norm() - obstacle.radius;
      if (distance > gather) return;
      near.push_back(&obstacle);
      near_distance.push_back(distance);
      near_place.push_back(offset_of_set + k);
    });
    offset_of_set += set->obstacles().size();
  }
  if (near.empty()) return drive;
  double now = std::numeric_limits<double>::infinity();  // the hull's clearance now, m
  for (const double distance : near_distance) now = std::min(now, distance - radius);
  const double threshold = std::min(params.ugv_margin, now - 1e-3);  // see admissible below
  // The near obstacles in 1 cm bands of distance, nearest band first (a counting sort): a point
  // of the stopping arc at most `travelled` from the robot is at least (distance - travelled -
  // radius) clear of each, so the search ends at the first band that bound clears.
  constexpr double kBand = 0.01;
  const double lowest = now + radius;
  const std::size_t bands = static_cast<std::size_t>((reach - lowest) / kBand) + 2;
  thread_local std::vector<std::size_t> band_start, band_of;
  band_start.assign(bands + 1, 0);
  band_of.resize(near.size());
  for (std::size_t k = 0; k < near.size(); ++k) {
    band_of[k] = std::min(
        bands - 1, static_cast<std::size_t>(std::max(0.0, (near_distance[k] - lowest) / kBand)));
    ++band_start[band_of[k] + 1];
  }
  for (std::size_t b = 1; b <= bands; ++b) band_start[b] += band_start[b - 1];
  // The near obstacles copied in band order, each with the square of the distance from its
  // centre below which its clearance may fall under the threshold (a test without a square root
  // first; only what it cannot rule out is measured exactly).
  struct Banded {
    Eigen::Vector2d centre;
    double radius;
    double squared_reach;
  };
  thread_local std::vector<Banded> by_band;
  by_band.resize(near.size());
  {
    thread_local std::vector<std::size_t> fill;
    fill.assign(band_start.begin(), band_start.end() - 1);
    for (std::size_t k = 0; k < near.size(); ++k) {
      const double reach_of = threshold + near[k]->radius + radius;
      const double squared_reach =
          reach_of > 0.0 ? reach_of * reach_of * (1.0 + 1e-9) + 1e-12
                         : std::numeric_limits<double>::infinity();  // always measured
      by_band[fill[band_of[k]]++] = Banded{near[k]->centre, near[k]->radius, squared_reach};
    }
  }
  // Whether the stopping arc of speed v and turn rate w keeps the margin, or, for a robot
  // already inside it (a door frame passed closely), does not get any closer: no point of the
  // arc has a clearance below both the margin and the clearance now (less 1 mm).
  auto admissible = [&](double v, double w) {
    const double stop = stoppingArc(v, params);
    const double step_length = 0.025;
    const int steps = std::max(1, static_cast<int>(std::ceil(stop / step_length)));
    const double dt = stop / steps / std::abs(v);
    const double advance = std::abs(v) * dt;  // m per step along the arc
    Eigen::Vector2d point = position;
    double heading = yaw;
    for (int k = 0; k < steps; ++k) {
      point += v * dt * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      heading += w * dt;
      const double travelled = (k + 1) * advance * (1.0 + 1e-12) + kSlack;
      for (std::size_t band = 0; band < bands; ++band) {
        const double band_low = lowest + static_cast<double>(band) * kBand - kSlack;
        if (band_low - travelled - radius > threshold + kSlack) break;
        for (std::size_t e = band_start[band]; e < band_start[band + 1]; ++e) {
          const Banded& obstacle = by_band[e];
          const Eigen::Vector2d offset = point - obstacle.centre;
          if (offset.squaredNorm() > obstacle.squared_reach) continue;
          if (offset.norm() - obstacle.radius - radius < threshold) return false;
        }
      }
    }
    return true;
  };
  // The dynamic window, searched in order of preference: the commanded arc at falling speeds;
  // then (moving forward) arcs turning up to 0.9 rad/s more than commanded away from the nearest
  // obstacle, nearest first, at reduced speeds (round a door frame or a wall's end the
  // pure-pursuit arc cuts); then the commanded arc at a crawl. None admissible: stop (and turn
  // away, below).
  for (const double fraction : {1.0, 0.7, 0.45, 0.25}) {
    if (admissible(speed * fraction, turn_rate)) {
      drive.speed = speed * fraction;
      return drive;
    }
  }
  // Only arcs turning away from the nearest obstacle (by the side of the heading it lies on).
  std::size_t nearest_index = 0;
  for (std::size_t k = 1; k < near.size(); ++k) {
    if (near_distance[k] < near_distance[nearest_index] ||
        (near_distance[k] == near_distance[nearest_index] &&
         near_place[k] < near_place[nearest_index]))
      nearest_index = k;
  }
  const Obstacle* nearest = near[nearest_index];
  const Eigen::Vector2d offset_to = nearest->centre - position;
  const double side = std::cos(yaw) * offset_to.y() - std::sin(yaw) * offset_to.x();
  const double away = side > 0.0 ? -1.0 : 1.0;  // obstacle on the left: turn right
  if (speed > 0.0) {
    for (const double magnitude : {0.3, 0.6, 0.9}) {
      const double w = std::clamp(turn_rate + away * magnitude, -max_turn_rate, max_turn_rate);
      if (w == turn_rate) continue;
      for (const double fraction : {0.7, 0.45, 0.25}) {
        if (admissible(speed * fraction, w)) {
          drive.speed = speed * fraction;
          drive.turn_rate = w;
          return drive;
        }
      }
    }
  }
  if (admissible(speed * 0.12, turn_rate)) {
    drive.speed = speed * 0.12;
    return drive;
  }
  // Held: moving forward, it turns on the spot away from the obstacle (safe for a round hull),
  // so that a heading the window cannot leave along any arc (too close to a door frame, its
  // nose at it) opens up again.
  drive.speed = 0.0;
  drive.turn_rate = speed > 0.0 ? away * 0.5 * max_turn_rate : 0.0;
  drive.stopped = true;
  return drive;
}

std::vector<Eigen::Vector2d> sonarCapDirections(const std::vector<double>& bearings,
                                                double beam_width) {
  std::vector<Eigen::Vector2d> directions;
  directions.reserve(bearings.size() * kCapsPerBeam);
  for (const double axis : bearings) {
    for (const double across : {0.0, -0.5, 0.5, -0.25, 0.25}) {
      const double bearing = axis + across * beam_width;
      directions.emplace_back(std::cos(bearing), std::sin(bearing));
    }
  }
  return directions;
}

std::vector<VelocityLimit> mavVelocityLimits(const std::vector<double>& ranges,
                                             const std::vector<double>& bearings, double range_max,
                                             double beam_width,
                                             const std::vector<Obstacle>& robots,
                                             const Eigen::Vector2d& position,
                                             const Eigen::Vector2d& velocity, double radius,
                                             double uncertainty, const SafetyParams& params) {
  return mavVelocityLimits(ranges, sonarCapDirections(bearings, beam_width), range_max, robots,
                           position, velocity, radius, uncertainty, params);
}

std::vector<VelocityLimit> mavVelocityLimits(const std::vector<double>& ranges,
                                             const std::vector<Eigen::Vector2d>& cap_directions,
                                             double range_max, const std::vector<Obstacle>& robots,
                                             const Eigen::Vector2d& position,
                                             const Eigen::Vector2d& velocity, double radius,
                                             double uncertainty, const SafetyParams& params,
                                             const std::vector<Eigen::Vector2d>& mapped) {
  std::vector<VelocityLimit> limits;
  if (!params.enabled) return limits;
  const double margin =
      params.mav_margin +
      std::min(params.max_uncertainty_margin, params.uncertainty_sigmas * uncertainty);
  // A gap (m) along a direction: the cap lets the MAV brake within what is left after the
  // reaction time; a negative gap asks it to back away at the same rate.
  // (Only static geometry pushes: two MAVs too close just may not close in, so that one pushed
  // by a team mate passing over it is never pushed into a wall.)
  auto add = [&](const Eigen::Vector2d& direction, double gap, bool may_push) {
    const double approach = std::max(0.0, velocity.dot(direction));
    double left = gap > 0.0 ? std::max(0.0, gap - approach * params.reaction_time) : gap;
    if (!may_push) left = std::max(0.0, left);
    limits.push_back({direction, params.mav_approach_rate * left});
  };
  const std::size_t beams = std::min(ranges.size(), cap_directions.size() / kCapsPerBeam);
  for (std::size_t k = 0; k < beams; ++k) {
    if (!(ranges[k] < range_max)) continue;  // no echo
    // The echo's obstacle lies somewhere in the beam: every direction across it is capped.
    for (std::size_t d = 0; d < kCapsPerBeam; ++d)
      add(cap_directions[k * kCapsPerBeam + d], ranges[k] - radius - margin, true);
  }
  for (const Obstacle& robot : robots) {
    const Eigen::Vector2d offset = robot.centre - position;
    const double distance = offset.norm();
    if (distance < 1e-6) continue;
    const double gap = distance - robot.radius - radius - margin - params.robot_margin;
    if (gap > 3.0) continue;
    add(offset / distance, gap, false);
  }
  // The mapped points nearest first (ties in their order). Each caps unless it lies on or
  // behind the line across the bearing of a nearer one that caps and that the MAV is already
  // inside its margin of (within half a cell): held from that one along its bearing, the MAV
  // cannot reach it without crossing that line, and left in, a wall's cells further along it
  // than its nearest hold the MAV back from sliding along the wall out of its margin (in a
  // corner, from moving at all). A door frame's other end, in front of that line, still caps;
  // outside every margin, every point caps (leaving them out there too put drifted MAVs into
  // walls: 15 contacts in 102 fidelity runs, 12 of them on 77 runs that had none before).
  struct Near {
    double distance;
    std::size_t order;
    Eigen::Vector2d point, direction;
  };
  std::vector<Near> near;
  near.reserve(mapped.size());
  for (std::size_t k = 0; k < mapped.size(); ++k) {
    const Eigen::Vector2d offset = mapped[k] - position;
    const double distance = offset.norm();
    if (distance < 1e-6) continue;
    near.push_back({distance, k, mapped[k], offset / distance});
  }
  std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.order < b.order;
  });
  std::vector<const Near*> capping_inside;  // the capping points the MAV is inside its margin of
  for (const Near& candidate : near) {
    const bool behind =
        std::any_of(capping_inside.begin(), capping_inside.end(), [&](const Near* nearer) {
          return nearer->distance < candidate.distance &&
                 (candidate.point - nearer->point).dot(nearer->direction) >= -kMappedLineTolerance;
        });
    if (behind) continue;
    if (candidate.distance <= radius + margin) capping_inside.push_back(&candidate);
    add(candidate.direction, candidate.distance - radius - margin, false);
  }
  return limits;
}

bool inBlindSector(const Eigen::Vector2d& offset,
                   const std::vector<Eigen::Vector2d>& cap_directions, double beam_width) {
  const double length = offset.norm();
  if (length < 1e-9) return false;
  const double cos_half = std::cos(0.5 * beam_width);
  for (std::size_t k = 0; k < cap_directions.size(); k += kCapsPerBeam) {
    if (cap_directions[k].dot(offset) >= cos_half * length) return false;  // in beam k
  }
  return !cap_directions.empty();
}

Eigen::Vector2d applyVelocityLimits(Eigen::Vector2d velocity,
                                    const std::vector<VelocityLimit>& limits) {
  // The caps that push away (negative) go last: backing out of a too-close spot wins.
  for (const bool pushing : {false, true}) {
    for (const VelocityLimit& limit : limits) {
      if ((limit.max_speed < 0.0) != pushing) continue;
      const double along = velocity.dot(limit.direction);
      if (along > limit.max_speed) velocity -= (along - limit.max_speed) * limit.direction;
    }
  }
  return velocity;
}

}  // namespace ugvmav::robots
