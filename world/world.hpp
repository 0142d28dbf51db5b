// The simulated world: a Bullet dynamics world holding the scene's static geometry (floor, walls,
// objects, map-image walls). Robots add their own bodies to it (robots/ layer).
#pragma once

#include <memory>
#include <vector>

#include "world/geometry.hpp"
#include "world/scene.hpp"

class btDiscreteDynamicsWorld;

namespace ugvmav::world {

/// Physics settings.
struct WorldParams {
  double physics_rate = 200.0;  ///< fixed physics steps per second, Hz
  double gravity = 9.81;        ///< m/s², acting along -z
  /// Throws std::invalid_argument naming the offending value.
  void validate() const;
};

/// Tag kept in each static Bullet collision object's user index: what it is.
enum class BodyKind : int { Floor = 1, StaticSolid = 2, Robot = 3 };

/// Bullet world built from a validated Scene. Owns the scene copy and all static bodies.
class World {
 public:
  explicit World(const Scene& scene, const WorldParams& params = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scene& scene() const { return scene_; }
  const WorldParams& params() const { return params_; }
  /// The static solids the world was built from (index = Bullet user index 2 of its body).
  const std::vector<Solid>& solids() const { return solids_; }
  /// The Bullet world, for adding robot bodies and ray queries.
  btDiscreteDynamicsWorld& dynamics();
  /// Number of static collision objects (floor included).
  int staticObjectCount() const;

  /// Advances the simulation by `steps` fixed steps of 1 / physics_rate s.
  void step(int steps = 1);
  /// Simulated time since construction, s (steps taken / physics_rate, exact in steps).
  double simTime() const;
  long stepCount() const { return step_count_; }

 private:
  struct Bullet;
  Scene scene_;
  WorldParams params_;
  std::vector<Solid> solids_;
  std::unique_ptr<Bullet> bullet_;
  long step_count_ = 0;
};

}  // namespace ugvmav::world
