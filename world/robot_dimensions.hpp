// The kinds of robots and their bodies' dimensions, defined once: the scene checks start poses
// with them, the robots layer builds its bodies from them, the planner inflates by them.
#pragma once

namespace ugvmav::world {

/// Kinds of robots.
enum class RobotType { Ugv, Mav };

/// A robot body's dimensions: an upright cylinder. Lengths in m, mass in kg.
struct RobotDimensions {
  double radius = 0.0;  ///< footprint (hull) radius, m
  /// Body height, m: a UGV's from the floor up; a MAV's, centred on its body centre (its flight
  /// altitude in the air, half of it above the floor when landed).
  double height = 0.0;
  double mass = 0.0;  ///< kg
};

/// A TurtleBot / Pioneer P3-DX class UGV.
inline constexpr RobotDimensions kUgvDimensions{0.25, 0.40, 9.0};
/// An AR.Drone class MAV with its indoor hull.
inline constexpr RobotDimensions kMavDimensions{0.26, 0.10, 0.42};

/// Default MAV flight altitude of the body centre above the floor, m.
inline constexpr double kDefaultFlightAltitude = 1.5;

/// The body dimensions of a robot of this kind.
constexpr RobotDimensions robotDimensions(RobotType type) {
  return type == RobotType::Ugv ? kUgvDimensions : kMavDimensions;
}

/// Footprint radius of a robot of this kind, m (what start poses are checked with).
constexpr double defaultFootprintRadius(RobotType type) { return robotDimensions(type).radius; }

/// Body height of a robot of this kind, m (see RobotDimensions::height).
constexpr double defaultBodyHeight(RobotType type) { return robotDimensions(type).height; }

}  // namespace ugvmav::world
