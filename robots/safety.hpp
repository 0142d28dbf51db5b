// The robots' safety layer: what keeps each robot out of contact with what its own sensors see
// and with the team mates whose positions it is told, whatever the planner asks of it.
//
// UGV: a dynamic window reduced to the commanded arc (Fox, Burgard, Thrun 1997): the follower's
// turn rate is kept and the largest forward speed, out of a few fractions of the command, is
// taken whose stopping arc (reaction time plus braking) keeps the hull `ugv_margin` clear of the
// last LRF scan's points and of the other robots' hulls; when no forward speed is admissible the
// robot stops (and may still turn on the spot: its footprint is a disc).
//
// MAV: range-based velocity limiting, as in PX4's collision prevention: for each sonar beam (and
// each nearby MAV of the team, whose position it is told), the component of the velocity the
// position controller wants towards it is capped so that the MAV can brake within the gap left
// after its hull, its margin, and a margin for its own pose uncertainty. Motion along a wall or
// away from it stays free.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "world/settings.hpp"

namespace ugvmav::robots {

/// Safety-layer settings. Lengths in m, times in s, decelerations in m/s².
struct SafetyParams {
  bool enabled = true;             ///< false: robots go where they are told (the old behaviour)
  double ugv_margin = 0.06;        ///< clearance a UGV keeps beyond its hull to what it senses
  double mav_margin = 0.12;        ///< clearance a MAV keeps beyond its hull to what it senses
  double robot_margin = 0.20;      ///< extra clearance kept to other robots
  /// A MAV's margin grows by this many standard deviations of its own position uncertainty
  /// (position_walk x sqrt(metres flown since its last marker fix)).
  double uncertainty_sigmas = 1.0;
  double max_uncertainty_margin = 0.15;  ///< the growth is capped here
  double reaction_time = 0.15;     ///< sensor period and control delay covered before braking
  double ugv_deceleration = 0.8;   ///< braking a UGV's stopping arc assumes
  /// A MAV may approach an obstacle at most at this many 1/s times the gap left (its velocity
  /// loop brakes exponentially, with time constant 1 / velocity_gain).
  double mav_approach_rate = 1.2;
  /// A UGV its safety layer has held this long gives its path up (the planner re-routes it), s.
  double blocked_time = 2.0;
  void validate() const;
};

/// The scene keys of the safety layer (robots.safety).
const world::KeyTable<SafetyParams>& safetyKeys();

/// A disc the safety layer keeps clear of: a sensed point (radius 0) or another robot's hull.
struct Obstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< world, m
  double radius = 0.0;                                ///< m
};

/// What the UGV safety layer makes of a command.
struct SafeDrive {
  double speed = 0.0;      ///< m/s, the admissible forward speed (<= the command's)
  double turn_rate = 0.0;  ///< rad/s, the command's unless the window turned it aside
  bool stopped = false;    ///< the command asked to move and no motion was admissible
};

/// The UGV's safe command: `speed` (m/s, negative: reversing) and `turn_rate` (rad/s) wanted at
/// `position` (world, m) with heading `yaw` (rad), hull `radius` (m), against `obstacles`. A
/// dynamic window: the commanded arc at the fastest admissible speed, else (moving forward) the
/// nearest admissible arc within `max_turn_rate` (rad/s), else a stop.
SafeDrive safeUgvCommand(double speed, double turn_rate, const Eigen::Vector2d& position,
                         double yaw, double radius, const std::vector<Obstacle>& obstacles,
                         const SafetyParams& params, double max_turn_rate = 1.5);

/// The distance (m) from a UGV's centre within which an obstacle's disc bears on safeUgvCommand
/// at `speed` (m/s) with hull `radius` (m): one farther away never changes its result, so a
/// caller may leave it out.
double ugvSafetyReach(double speed, double radius, const SafetyParams& params);

/// Obstacles bucketed by square cells of their centres, for the many queries round a moving
/// robot between two scans (the safety layer asks 200 times a second, a scan comes 10 times).
class ObstacleIndex {
 public:
  /// Indexes `obstacles` (kept in the order given) in cells `cell` m wide.
  explicit ObstacleIndex(std::vector<Obstacle> obstacles = {}, double cell = 0.5);
  /// The obstacles, in the order given.
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  /// Calls visit(k, obstacle) with the position k in obstacles() and the obstacle itself of every
  /// obstacle whose disc may come within `reach` m of `centre` on either axis (every obstacle of
  /// the cells that box touches: a superset, in no particular order).
  template <class Visit>
  void forEachNear(const Eigen::Vector2d& centre, double reach, Visit&& visit) const {
    if (obstacles_.empty()) return;
    const double grown = reach + max_radius_ + 1e-6;  // a hair more: rounding of the box
    // Clamped into the grid both ways (centres are, clamped, in its border cells).
    const long first_column = std::clamp(columnOf(centre.x() - grown), 0L, columns_ - 1);
    const long last_column = std::clamp(columnOf(centre.x() + grown), 0L, columns_ - 1);
    const long first_row = std::clamp(rowOf(centre.y() - grown), 0L, rows_ - 1);
    const long last_row = std::clamp(rowOf(centre.y() + grown), 0L, rows_ - 1);
    // A row's cells from first_column to last_column are one run of the grouped list.
    for (long row = first_row; row <= last_row; ++row) {
      const std::size_t begin = starts_[static_cast<std::size_t>(row * columns_ + first_column)];
      const std::size_t end = starts_[static_cast<std::size_t>(row * columns_ + last_column) + 1];
      for (std::size_t k = begin; k < end; ++k) visit(order_[k], grouped_[k]);
    }
  }

 private:
  long columnOf(double x) const;
  long rowOf(double y) const;

  std::vector<Obstacle> obstacles_;
  double cell_ = 0.5;
  double max_radius_ = 0.0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  long columns_ = 0, rows_ = 0;
  std::vector<std::size_t> starts_;  ///< per cell, row-major, its first entry in order_; + end
  std::vector<std::size_t> order_;   ///< positions in obstacles_, grouped by cell
  std::vector<Obstacle> grouped_;    ///< the obstacles in order_'s order (read in one sweep)
};

/// The same, against the obstacles of several indexes taken in order as one list (the fleet
/// keeps its robots' hulls and each UGV's recent LRF points apart, so that none is rebuilt or
/// copied per step). Gives exactly the result of the list version on the concatenation.
SafeDrive safeUgvCommand(double speed, double turn_rate, const Eigen::Vector2d& position,
                         double yaw, double radius,
                         const std::vector<const ObstacleIndex*>& obstacle_sets,
                         const SafetyParams& params, double max_turn_rate = 1.5);

/// A cap on a MAV's velocity: its component along `direction` (unit, horizontal, world) at most
/// `max_speed` m/s (may be 0: no approach at all).
struct VelocityLimit {
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
  double max_speed = 0.0;
};

/// The MAV's velocity caps from its obstacles: `ranges` (m) along horizontal `bearings` (rad,
/// world yaw) from its centre (a sonar reading; ranges at or beyond `range_max` are no echo;
/// each echo may come from anywhere in its beam, `beam_width` rad wide, so it caps the velocity
/// along its axis and along four more directions across the beam, out to its edges, as PX4's
/// collision prevention fills every distance bin a sensor's field of view covers), and other
/// robots' hulls, for a MAV at `position` (world, m) with hull `radius` (m), moving at
/// `velocity` (m/s) with position uncertainty `uncertainty` (m, one standard deviation). A MAV
/// already inside its margin of an echo is asked to back away; of a robot, only not to close in.
std::vector<VelocityLimit> mavVelocityLimits(const std::vector<double>& ranges,
                                             const std::vector<double>& bearings, double range_max,
                                             double beam_width,
                                             const std::vector<Obstacle>& robots,
                                             const Eigen::Vector2d& position,
                                             const Eigen::Vector2d& velocity, double radius,
                                             double uncertainty, const SafetyParams& params);

/// Directions a sonar echo caps per beam: its axis, then across it at -1/2, +1/2, -1/4 and +1/4
/// of `beam_width` (rad) from `bearings` (rad, world yaw); kCapsPerBeam per beam, in beam order.
constexpr std::size_t kCapsPerBeam = 5;
std::vector<Eigen::Vector2d> sonarCapDirections(const std::vector<double>& bearings,
                                                double beam_width);

/// The same caps from the directions of sonarCapDirections (computed once per reading: the
/// safety layer asks 200 times a second, the sonar reads 10 times), and from `mapped`: points
/// (world, m, relative to `position` as the MAV's estimate has them) its team mapped in the
/// ring's blind sectors (between two beams), which only keep it from closing in (they never
/// push it away). Of those, a point caps only when it lies in front of the line across the
/// bearing of every nearer point that caps and that the MAV is already inside its margin of (by
/// more than half a 5 cm cell): the cells of a wall or a desk further along it than its nearest
/// would otherwise hold the MAV back from sliding along it out of its margin (in a corner,
/// inside its margin of both walls, from moving at all).
std::vector<VelocityLimit> mavVelocityLimits(const std::vector<double>& ranges,
                                             const std::vector<Eigen::Vector2d>& cap_directions,
                                             double range_max, const std::vector<Obstacle>& robots,
                                             const Eigen::Vector2d& position,
                                             const Eigen::Vector2d& velocity, double radius,
                                             double uncertainty, const SafetyParams& params,
                                             const std::vector<Eigen::Vector2d>& mapped = {});

/// Whether direction `offset` (world) lies between the beams of a ring whose cap directions are
/// `cap_directions` (sonarCapDirections) and beams `beam_width` (rad) wide: in no beam.
bool inBlindSector(const Eigen::Vector2d& offset,
                   const std::vector<Eigen::Vector2d>& cap_directions, double beam_width);

/// `velocity` (m/s) with every cap of `limits` applied (each removes the excess along its
/// direction).
Eigen::Vector2d applyVelocityLimits(Eigen::Vector2d velocity,
                                    const std::vector<VelocityLimit>& limits);

}  // namespace ugvmav::robots
