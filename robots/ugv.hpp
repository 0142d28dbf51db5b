// A ground robot (Pioneer P3-DX / TurtleBot class) as a Bullet rigid body with differential-drive
// kinematics and real contacts.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "robots/cylinder_body.hpp"
#include "world/robot_dimensions.hpp"
#include "world/settings.hpp"
#include "world/world.hpp"

class btRigidBody;

namespace ugvmav::robots {

/// UGV drive limits: speeds in m/s and rad/s, accelerations in m/s² and rad/s². (The body's
/// dimensions are world::kUgvDimensions.)
struct UgvParams {
  double max_speed = 0.6;
  double max_turn_rate = 1.5;
  double max_acceleration = 1.0;
  double max_angular_acceleration = 3.0;
  /// Throws std::invalid_argument naming the offending value.
  void validate() const;
};

/// The scene keys of a UGV (robots.ugv; its dimensions are world::kUgvDimensions).
const world::KeyTable<UgvParams>& ugvKeys();

/// The UGV's body. The chassis is one cylinder driven through its velocities (the wheels'
/// effect) rather than simulated wheels and a caster: a differential drive only ever sets a
/// forward speed and a turn rate, Bullet then resolves the contacts, so the robot cannot pass
/// through walls, and there is no wheel slip or caster chatter to tune away at 200 Hz.
class UgvBody {
 public:
  /// Adds the body to the world at a floor position (m) and yaw (rad). `robot_index` tags it
  /// (Bullet user index 2) so contacts and rays can say which robot they touched.
  UgvBody(world::World& world, const UgvParams& params, const Eigen::Vector2d& position, double yaw,
          int robot_index);
  UgvBody(const UgvBody&) = delete;
  UgvBody& operator=(const UgvBody&) = delete;

  const UgvParams& params() const { return params_; }
  /// The body's radius, height (m) and mass (kg): world::kUgvDimensions.
  const world::RobotDimensions& dimensions() const { return world::kUgvDimensions; }
  int robotIndex() const { return robot_index_; }
  /// Desired forward speed (m/s) and turn rate (rad/s); clamped to the limits.
  void command(double speed, double turn_rate);
  /// Stops at once (after a collision): desired and current speeds become zero.
  void stop();
  /// Puts the body at a floor position (world, m) with a yaw (rad), at rest (a real robot's
  /// reported pose, hardware in the loop).
  void place(const Eigen::Vector2d& position, double yaw);
  /// Before each physics step of `dt` s: moves the current speeds towards the desired ones
  /// within the acceleration limits and hands them to the body.
  void applyControl(double dt);
  /// Body pose X_WB: the reference point on the floor under the centre, heading along x.
  Eigen::Isometry3d pose() const;
  Eigen::Vector2d position() const;
  double yaw() const;
  double speed() const { return speed_; }         ///< current forward speed, m/s

 private:
  UgvParams params_;
  int robot_index_;
  CylinderBody rigid_;
  btRigidBody* body_;  // rigid_'s
  double desired_speed_ = 0.0, desired_turn_rate_ = 0.0;
  double speed_ = 0.0, turn_rate_ = 0.0;
};

/// Robots touching anything but the floor during the last step: (robot index, what it touched
/// as "wall/object" or "robot N"), one entry per touching pair.
struct Contact {
  int robot = -1;
  int other_robot = -1;  ///< -1 when the other side is static geometry
  int solid = -1;        ///< the solid's index when static geometry
};
std::vector<Contact> robotContacts(world::World& world);

}  // namespace ugvmav::robots
