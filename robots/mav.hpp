// A micro air vehicle (Parrot AR.Drone class) as a Bullet rigid body driven by a collective
// thrust and body torques, with linear drag and a cascaded controller.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "robots/cylinder_body.hpp"
#include "robots/safety.hpp"
#include "world/random.hpp"
#include "world/robot_dimensions.hpp"
#include "world/settings.hpp"
#include "world/world.hpp"

class btRigidBody;

namespace ugvmav::robots {

/// MAV limits and controller gains. SI units: m, s, kg, N, rad. (The body's dimensions are
/// world::kMavDimensions.)
struct MavParams {
  double flight_altitude = world::kDefaultFlightAltitude;  ///< body centre above the floor, m
  double max_speed = 1.0;                                  ///< horizontal, m/s
  double max_vertical_speed = 0.7;                         ///< m/s
  double max_tilt = 0.35;                                  ///< rad from level
  double max_thrust_ratio = 2.0;                           ///< largest thrust / weight
  double drag = 0.25;                                      ///< N per m/s of linear drag
  double position_gain = 1.2;        ///< 1/s: velocity wanted per m of position error
  double velocity_gain = 3.0;        ///< 1/s: acceleration wanted per m/s of velocity error
  double attitude_bandwidth = 12.0;  ///< rad/s of the attitude loop
  double thrust_noise = 0.0;         ///< relative stddev of the thrust each step (0 = off)
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  ///< constant wind force, N
  void validate() const;
};

/// The scene keys of a MAV (robots.mav; radius, height and flight altitude come from the scene
/// layer).
const world::KeyTable<MavParams>& mavKeys();

/// The MAV's body and its cascaded controller: position -> velocity -> attitude -> thrust.
class MavBody {
 public:
  /// Adds the body, landed on the floor at `position` (m) with `yaw` (rad).
  MavBody(world::World& world, const MavParams& params, const Eigen::Vector2d& position, double yaw,
          int robot_index, world::Rng rng);
  MavBody(const MavBody&) = delete;
  MavBody& operator=(const MavBody&) = delete;

  const MavParams& params() const { return params_; }
  /// The body's radius, height (m) and mass (kg): world::kMavDimensions.
  const world::RobotDimensions& dimensions() const { return world::kMavDimensions; }
  int robotIndex() const { return robot_index_; }
  /// Holds this position (world, m) and yaw (rad).
  void setTarget(const Eigen::Vector3d& position, double yaw);
  /// Stops where it is (after a collision): hovers at the current position.
  void stop();
  /// Puts the body at a pose (world, m; level, with the pose's yaw), at rest, and holds it there
  /// (a real MAV, placed where its odometry says).
  void place(const Eigen::Isometry3d& pose);
  /// Caps on the horizontal velocity its position controller may ask for (the safety layer's),
  /// kept until replaced; empty: none.
  void setVelocityLimits(std::vector<VelocityLimit> limits) { limits_ = std::move(limits); }
  /// Whether the caps held back more than half of the horizontal velocity wanted in the last
  /// control step (the safety layer stopped it short).
  bool heldBack() const { return held_back_; }
  /// Before each physics step of `dt` s: runs the controller and applies thrust, torques, drag.
  void applyControl(double dt);
  /// Body pose X_WB: the body centre.
  Eigen::Isometry3d pose() const;
  Eigen::Vector3d velocity() const;

 private:
  world::World& world_;
  MavParams params_;
  int robot_index_;
  world::Rng rng_;
  CylinderBody rigid_;
  btRigidBody* body_;  // rigid_'s
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  double target_yaw_ = 0.0;
  Eigen::Vector3d inertia_;  // principal moments, kg m²
  std::vector<VelocityLimit> limits_;
  bool held_back_ = false;
};

}  // namespace ugvmav::robots
