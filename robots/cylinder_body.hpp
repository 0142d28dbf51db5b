// A robot's rigid body in the Bullet world: a vertical cylinder standing on the floor, tagged as
// robot `robot_index` (contacts and rays say which robot they touched). Both UGV and MAV use it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

#include "world/ray_caster.hpp"
#include "world/world.hpp"

class btRigidBody;
class btCollisionShape;
class btDefaultMotionState;

namespace ugvmav::robots {

/// Adds itself to the world on construction and removes itself on destruction.
class CylinderBody {
 public:
  /// Radius, height (m), mass (kg), friction coefficient; standing at a floor position (m) with
  /// a yaw (rad). Deactivation is disabled: sleeping bodies would ignore their controllers.
  CylinderBody(world::World& world, double radius, double height, double mass, double friction,
               const Eigen::Vector2d& position, double yaw, int robot_index);
  ~CylinderBody();
  CylinderBody(const CylinderBody&) = delete;
  CylinderBody& operator=(const CylinderBody&) = delete;

  btRigidBody* body() const { return body_.get(); }
  /// Principal moments of inertia, kg m².
  const Eigen::Vector3d& inertia() const { return inertia_; }

 private:
  world::World& world_;
  std::unique_ptr<btCollisionShape> shape_;
  std::unique_ptr<btDefaultMotionState> motion_state_;
  std::unique_ptr<btRigidBody> body_;
  Eigen::Vector3d inertia_ = Eigen::Vector3d::Zero();
};

/// The ray-casting body of a robot of `type` at body pose X_WB (a UGV's reference point is on
/// the floor under it, a MAV's is its body centre), with its radius and height, m.
world::RobotBody rayBody(world::RobotType type, const Eigen::Isometry3d& X_WB, double radius,
                         double height);

}  // namespace ugvmav::robots
