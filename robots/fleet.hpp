// The fleet: every robot of a scene as an agent (body + mounted sensors + role + partner),
// stepped together at the physics rate, each sensor fired at its own rate on simulation time.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_set>
#include <utility>
#include <variant>
#include <vector>

#include "robots/drive.hpp"
#include "robots/mav.hpp"
#include "robots/path_follower.hpp"
#include "robots/pose_estimate.hpp"
#include "robots/safety.hpp"
#include "robots/ugv.hpp"
#include "sensors/sensor_config.hpp"
#include "world/ray_caster.hpp"
#include "world/renderer.hpp"
#include "world/robot_dimensions.hpp"
#include "world/thread_pool.hpp"
#include "world/world.hpp"

namespace ugvmav::sensors {
class VisionMarkerTracker;
}  // namespace ugvmav::sensors

namespace ugvmav::robots {

/// A MAV's role (the paper's): passive follows its partner UGV, active flies to its own targets.
enum class MavRole { Passive, Active };

/// A role change, when it happened (s) and the MAV's partner after it ("" while active).
struct RoleTransition {
  double time = 0.0;
  std::string mav;
  MavRole from = MavRole::Passive, to = MavRole::Passive;
  std::string partner;
};

/// One measurement of one sensor, stamped with the simulation time it was taken at (s).
struct Measurement {
  double stamp = 0.0;
  int agent = -1;  ///< index into Fleet::agents()
  std::variant<sensors::LaserScan, sensors::MarkerDetection, sensors::SonarReading,
               sensors::DepthCloud>
      data;
  /// The robot's body pose X_WB the data were taken from, when it is not the body's pose as the
  /// measurement is published (a real robot's data, placed with its odometry at the stamp).
  std::optional<Eigen::Isometry3d> body_pose;
};

/// Wall-clock time the fleet's steps spent by phase, s (for `bench run`; not part of any result).
struct FleetTiming {
  double control = 0.0;  ///< traffic, followers, safety layers, controllers
  double physics = 0.0;  ///< Bullet's steps, contacts, the ray caster's robot bodies
  double sensing = 0.0;  ///< the sensors' measurements (ray casting and noise)
  /// The measurements' observers (the maps' integration), per sensor: LRF, marker tracker,
  /// sonar, depth camera (the order of Measurement::data).
  double observers[4] = {0.0, 0.0, 0.0, 0.0};
};

/// What a MAV driven from outside is asked: a velocity in its body frame (x forward, y left,
/// z up; m/s) and a turn rate about the vertical (rad/s, counter-clockwise).
struct FlightCommand {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw_rate = 0.0;
};

/// The turn rate a MAV driven from outside may be asked, rad/s.
inline constexpr double kMaxMavYawRate = 2.0;

/// Fleet settings.
struct FleetParams {
  UgvParams ugv;
  MavParams mav;
  FollowerParams follower;
  DriftParams drift;            ///< MAV pose-estimate drift (drift.enabled = false: perfect poses)
  double trail_distance = 0.8;  ///< m a passive MAV stays behind its UGV, along the UGV's own path
  /// A MAV flying waypoints turns to the next one within this of the current one, m (small: it
  /// cuts the corners of its path by about this much).
  double waypoint_radius = 0.15;
  /// Traffic, by fixed priority (the scene's robot order: earlier goes first). A UGV waits while
  /// a moving UGV of higher priority is closer than this, m, and in front of it.
  double yield_distance = 2.0;
  /// A MAV holds its position while a MAV of higher priority is closer than this, m.
  double mav_separation = 1.0;
  /// A robot that has yielded this long, s, gives up and reports stuck.
  double wait_limit = 15.0;
  SafetyParams safety;  ///< every robot's safety layer
  /// Throws std::invalid_argument (also when a sensor rate does not divide the physics rate:
  /// sample times must be exact multiples of their periods).
  void validate(double physics_rate, const sensors::SensorConfig& sensors,
                const world::Scene& scene) const;
};

/// The kinds of robots (the scene's).
using RobotKind = world::RobotType;

/// What the scene says about one robot: fixed for the whole run.
struct AgentSpec {
  std::string name;
  RobotKind kind = RobotKind::Ugv;
  int robot_index = -1;  ///< index in the scene's robot list (and of its ray-cast body)
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  ///< start position on the floor, world, m
  double start_yaw = 0.0;                           ///< rad
  std::string partner;                ///< MAV: the UGV it starts paired with; empty for a UGV
  sensors::SensorSet sensors;         ///< the set-up of its sensors
  world::RobotDimensions dimensions;  ///< its body's (world::robotDimensions(kind))
};

/// The spec of robot `index` of `scene`, its sensors set up as `config` says.
AgentSpec agentSpec(const world::Scene& scene, std::size_t index,
                    const sensors::SensorConfig& config);

/// What changes while one robot runs (its goals, role and counters). Only the fleet writes it.
struct AgentState {
  MavRole role = MavRole::Passive;  ///< MAVs
  int partner = -1;  ///< agent index of the partner (a MAV's UGV; a UGV's passive MAV), -1 none
  /// MAVs: waypoints still to fly (active: to its target; passive: the approach to its UGV)
  std::vector<Eigen::Vector3d> flight_path;
  /// MAVs flying waypoints: the closest they came to the current one (m), when (s), and how many
  /// waypoints were left then; no progress for follower.stuck_time ends the flight (stuck).
  double flight_best = 0.0, flight_best_time = 0.0;
  std::size_t flight_left = 0;
  int marker_fixes = 0;  ///< MAVs: estimate corrections by marker detections
  DistanceMeter distance;
  int collisions = 0;
  double flight_time = 0.0;     ///< s airborne (MAVs)
  double waiting_since = -1.0;  ///< s when it began to yield to another robot, -1 when not
  double waited = 0.0;          ///< s spent yielding in all
  /// Safety-layer interventions: times its safety layer stopped it short of an obstacle or a
  /// robot it sensed, times it began to yield to another robot, and times a blocked path made it
  /// give up its goal so that the planner re-routes it.
  int safety_stops = 0, yields = 0, reroutes = 0;
  int rejoins = 0;  ///< passive MAVs: times it lost its UGV and was sent back to it on a path
  /// MAVs: holding where it is (hovering, neither flying waypoints nor trailing) until a UGV's
  /// marker tracker fixes its estimate (Fleet::holdForFix), and the times a UGV was sent to it.
  bool held_for_fix = false;
  int fetches = 0;
};

/// One robot in the fleet: its spec, its body, its mounted sensors with their random streams,
/// and its state. Anyone reads it; only the Fleet changes it. Asking a UGV for a MAV's part (or
/// the other way round) throws std::logic_error.
class Agent {
 public:
  /// Adds the robot `spec` describes to `world`, standing at its start (a MAV landed and
  /// passive); its random streams are drawn from the scene's master `seed` and its name.
  Agent(world::World& world, AgentSpec spec, const FleetParams& params, std::uint64_t seed);
  Agent(const Agent&) = delete;
  Agent& operator=(const Agent&) = delete;
  ~Agent();

  const AgentSpec& spec() const { return spec_; }
  const std::string& name() const { return spec_.name; }
  RobotKind kind() const { return spec_.kind; }
  const AgentState& state() const { return state_; }
  /// Body pose X_WB now (a UGV's on the floor under its centre, a MAV's at its body centre).
  Eigen::Isometry3d pose() const;
  /// UGVs: the body, its path follower, its LRF and marker tracker.
  const UgvBody& ugvBody() const;
  const PathFollower& follower() const;
  const sensors::Lrf& lrf() const;
  const sensors::MarkerTracker& marker() const;
  /// MAVs: the body, its own (drifting) pose estimate, its sonar and depth sensor.
  const MavBody& mavBody() const;
  const MavPoseEstimate& estimate() const;
  const sensors::Sonar& sonar() const;
  const sensors::DepthSensor& depth() const;

 private:
  friend class Fleet;

  AgentSpec spec_;
  std::unique_ptr<UgvBody> ugv_;
  std::unique_ptr<MavBody> mav_;
  std::vector<world::Rng> streams_;  ///< lrf/marker for a UGV, sonar/depth for a MAV, in order
  std::optional<sensors::Lrf> lrf_;
  std::optional<sensors::MarkerTracker> marker_;
  /// A UGV with `sensors.marker.model: vision`: its tracker on rendered Kinect frames.
  std::unique_ptr<sensors::VisionMarkerTracker> vision_marker_;
  std::optional<sensors::Sonar> sonar_;
  std::optional<sensors::DepthSensor> depth_;
  std::unique_ptr<PathFollower> follower_;
  std::optional<MavPoseEstimate> estimate_;
  AgentState state_;
  /// The safety layer's view: a UGV's last scans, each with its time (s) and its LRF points
  /// (world, m) indexed once as obstacles of radius 0, read oldest first as one list; a MAV's
  /// last sonar reading; whether the layer holds it back now.
  std::vector<std::pair<double, ObstacleIndex>> recent_scans_;
  /// A UGV's longer memory of LRF points round it (world, m), for reversing into what its
  /// forward-looking LRF no longer sees: one point per 5 cm cell, kept while near the robot.
  std::vector<Eigen::Vector2d> rear_points_;
  /// The 5 cm cells (integer coordinates) of rear_points_, one point each.
  struct CellHash {
    std::size_t operator()(const std::pair<long, long>& cell) const {
      return std::hash<long>()(cell.first * 1000003L + cell.second);
    }
  };
  std::unordered_set<std::pair<long, long>, CellHash> rear_cells_;
  std::optional<sensors::SonarReading> last_sonar_;
  std::vector<Eigen::Vector2d> sonar_caps_;  ///< sonarCapDirections of last_sonar_
  /// A MAV: what its team mapped that it cannot fly over within kMavMappedReach of its estimate,
  /// as the source answered at its last sonar reading (world, m; Fleet::setMappedObstacles; the
  /// exploration answers with the look it took at the reading before).
  std::vector<Eigen::Vector2d> mapped_near_;
  bool held_back_ = false;
  double last_held_ = -1e9;  ///< s, the last step the safety layer held it back
  double held_since_ = -1.0;  ///< s, since when it has been held back without a break; -1: not
  int yielding_to_ = -1;      ///< the agent it yields to now, -1 none
  FollowStatus last_status_ = FollowStatus::Idle;
  bool external_ = false;          ///< driven from outside (Fleet::driveExternally)
  bool real_ = false;              ///< a real robot (Fleet::makeReal)
  DriveCommand external_command_;  ///< what it was last asked from outside (a UGV)
  FlightCommand external_flight_;  ///< what it was last asked from outside (a MAV)
  double external_yaw_ = 0.0;      ///< a MAV driven from outside: the heading it is to hold, rad
};

/// Every robot of the scene, stepped together.
class Fleet {
 public:
  Fleet(world::World& world, const sensors::SensorConfig& sensors, world::RayCasterBackend backend,
        const FleetParams& params = {});
  ~Fleet();

  const std::vector<std::unique_ptr<Agent>>& agents() const { return agents_; }
  /// From now on robot `index` is driven from outside (a user's navigation stack), and it yields
  /// to no one. A UGV's path follower still tracks the planner's path (arrival, lack of progress)
  /// and its safety layer still filters what it is asked, but it is asked the last
  /// commandExternal (none yet: it stands still). A MAV flies the last commandFlight (none yet:
  /// it holds where it is) through its velocity controller and its safety layer's caps; the
  /// planner's waypoints are still ticked off as it passes them (arrival, lack of progress).
  void driveExternally(std::size_t index);
  /// What externally driven MAV `index` flies from the next step on (speeds clamped to its
  /// limits).
  void commandFlight(std::size_t index, const FlightCommand& command);
  /// The command (m/s forward, rad/s counter-clockwise) externally driven UGV `index` follows
  /// from the next step on.
  void commandExternal(std::size_t index, const DriveCommand& command);
  /// From now on robot `index` is a real robot (hardware in the loop): its simulated sensors are
  /// off, its body stands where placeReal puts it (the other robots sense it there), and what it
  /// measures comes in through publishReal. A UGV's path follower tracks the planner's path from
  /// there (arrival, lack of progress); a MAV's waypoints are ticked off as it passes them, its
  /// estimate is the pose it is placed at, and simulated UGVs' detections of its marker do not fix
  /// it (they see the body where the estimate put it); a real UGV's do. A robot driven
  /// externally: std::invalid_argument.
  void makeReal(std::size_t index);
  /// Whether agent `index` is a real robot.
  bool isReal(std::size_t index) const { return agents_.at(index)->real_; }
  /// Whether agent `index` is driven from outside (driveExternally).
  bool isExternal(std::size_t index) const { return agents_.at(index)->external_; }
  /// Puts real robot `index`'s body at pose X_WB (world, m; a UGV on the floor at its position
  /// and yaw, a MAV level at its yaw), at rest; a MAV's estimate becomes that pose.
  void placeReal(std::size_t index, const Eigen::Isometry3d& X_WB);
  /// Where MAV `index` is to fly now (world, m): its last waypoint, or with none while passive
  /// the point it trails its UGV at; nullopt with neither (an active MAV with no target).
  std::optional<Eigen::Vector3d> flightGoal(std::size_t index) const;
  /// Hands a real robot's measurement to the observers as the fleet's own measurements are
  /// (its agent must be real: else std::logic_error); a marker detection (MarkerDetection::id:
  /// the id-th MAV of the fleet) fixes that MAV's estimate first, as a simulated one does.
  void publishReal(const Measurement& measurement);
  /// Measures the sensors of different agents on `threads` threads (>= 1; the results are the
  /// same on any number).
  void setThreads(int threads);
  /// The threads the sensors measure on.
  int threads() const;
  /// The sensors' thread pool, idle outside the sensors' phase of a step (for loops of
  /// independent iterations elsewhere, e.g. the planner's distance fields); null on one thread.
  world::ThreadPool* threadPool() const { return pool_.get(); }
  /// Wall-clock time spent so far by phase.
  const FleetTiming& timing() const { return timing_; }
  /// The agent of this name, or -1.
  int find(const std::string& name) const;
  /// Sends a UGV along a path (world, m); its follower reports arrival and stuck.
  void driveTo(int agent, const std::vector<Eigen::Vector2d>& path);
  /// Makes a MAV active and sends it along 3D waypoints (the planner's z/hp/y).
  void flyTo(int agent, const std::vector<Eigen::Vector3d>& path);
  /// Drops a MAV's remaining waypoints: an active MAV holds at the last one it flew to, a
  /// passive one trails its UGV.
  void clearFlightPath(int agent);
  /// Makes an active MAV passive behind this UGV, its new partner (the planner's ha). A UGV
  /// followed by another passive MAV is refused (std::invalid_argument). The MAV first flies
  /// `approach` (3D waypoints, world, m; e.g. a path to where the UGV is), then trails the UGV.
  void joinPartner(int mav, int ugv, const std::vector<Eigen::Vector3d>& approach = {});
  /// Sends a passive MAV that lost its UGV back to it: it flies `approach` (3D waypoints, world,
  /// m; a path to where the UGV is now), then trails the UGV from there (the trail restarts at
  /// the UGV's position). Counted in its state's `rejoins`. Anything but a passive MAV with a
  /// partner is refused (std::invalid_argument).
  void rejoinPartner(int mav, const std::vector<Eigen::Vector3d>& approach);
  /// Makes MAV `mav` hold where it is, hovering (its waypoints dropped; a passive one stops
  /// trailing), or lets it go again (`hold` false). Anything but a MAV: std::invalid_argument.
  void holdForFix(int mav, bool hold);
  /// Counts a UGV sent to fix held MAV `mav`'s estimate (its state's `fetches`).
  void countFetch(int mav);
  /// Called with every measurement as it is taken.
  void onMeasurement(std::function<void(const Measurement&)> observer);
  /// What a team's map knows round a point: the occupied cells within `reach` (m) of `centre`
  /// (world, m) in the map agent `agent` plans with, each as an obstacle (e.g. the cell's
  /// centre, radius 0).
  using MappedObstacles = std::function<std::vector<Obstacle>(int agent,
                                                              const Eigen::Vector2d& centre,
                                                              double reach)>;
  /// Gives a reversing UGV's safety layer its team's map besides its own LRF memory: what it
  /// backs towards may never have been in its forward-looking LRF's view (it drove there in
  /// reverse) although a team mate mapped it. It uses those of the source's obstacles its own
  /// rear memory has no echo of within 0.1 m. Without a source it uses its own memory only.
  void setMappedObstacles(MappedObstacles source);
  /// One physics step: controllers, Bullet, ray-cast bodies, contacts, distances, due sensors.
  void step();
  /// Steps until `seconds` of simulation have passed.
  void run(double seconds);
  double time() const;
  /// Every agent's body as the ray caster has it (index = agent index), where they are now.
  std::vector<world::RobotBody> robotBodies() const;
  const std::vector<RoleTransition>& transitions() const { return transitions_; }
  const std::vector<CollisionEvent>& collisions() const { return collisions_; }

 private:
  void updateRayCasterBodies();
  /// What one agent's sensors measured in a step: an LRF scan (taken from sensor pose X_WS)
  /// and marker detections (per MAV agent index) of a UGV, a sonar reading and a depth frame of
  /// a MAV; each only when due.
  struct SensorOutput {
    std::optional<sensors::LaserScan> scan;
    Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
    std::vector<std::pair<std::size_t, sensors::MarkerDetection>> detections;
    std::optional<sensors::SonarReading> sonar;
    std::optional<sensors::DepthCloud> depth;
  };
  /// Every agent's sensors that are due this step: measured (in parallel on the pool), then used
  /// and published in agent order.
  void fireSensors();
  /// Agent `index`'s sensors due this step, measured (touches only the agent's own streams; a
  /// UGV with a vision marker tracker also the renderer, so it is measured on the stepping
  /// thread, not on the pool).
  SensorOutput measureSensors(Agent& agent, int index) const;
  /// Uses and publishes what agent `index` measured: its scan memory, the MAVs' marker fixes.
  void publishSensors(Agent& agent, int index, SensorOutput output);
  /// Keeps a UGV's scan (taken from sensor pose X_WS at `stamp` s) for its safety layer.
  void rememberScan(Agent& agent, const sensors::LaserScan& scan, const Eigen::Isometry3d& X_WS,
                    double stamp);
  Eigen::Vector3d trailTarget(const Agent& mav) const;
  /// Where a MAV is heading now (world, m): its next waypoint, or its trail point when it has
  /// none.
  Eigen::Vector3d nextPoint(const Agent& mav) const;
  /// Where MAV i, yielding to MAV j, moves its hover point (horizontal offset, m): sideways out of
  /// j's line when it stands close ahead of j on j's way (head-on in a corridor, j would be
  /// blocked by it for good), else zero.
  Eigen::Vector2d makeRoom(std::size_t i, std::size_t j) const;
  /// The agent of higher priority agent i must yield to now, or -1.
  int mustYield(std::size_t i) const;
  /// The safety layer's robot obstacles for agent i: the other robots' hulls it shares a height
  /// with, grown by the robot margin.
  std::vector<Obstacle> robotObstacles(std::size_t i) const;
  /// What a reversing UGV i keeps clear of beyond its recent scans: its rear memory and its
  /// team's mapped obstacles nearby that the memory has no echo of; only those within `reach`
  /// m of its centre (what bears on its safety layer: ugvSafetyReach).
  std::vector<Obstacle> rearObstacles(std::size_t i, double reach) const;
  /// The UGV command after agent i's safety layer; counts its stops.
  DriveCommand safeCommand(std::size_t i, const DriveCommand& wanted);
  /// Records whether the safety layer holds `agent` back this step (and counts its stops).
  void noteHeldBack(Agent& agent, bool held);
  /// Sets MAV agent i's velocity caps from its sonar and its team mates.
  void limitMav(std::size_t i);

  world::World& world_;
  FleetParams params_;
  std::unique_ptr<world::RayCaster> caster_;
  std::vector<std::unique_ptr<Agent>> agents_;
  std::vector<std::vector<Eigen::Vector2d>>
      trails_;  ///< per agent: a UGV's path so far (every 5 cm)
  std::vector<CollisionMonitor> monitors_;
  std::vector<std::function<void(const Measurement&)>> observers_;
  MappedObstacles mapped_obstacles_;
  std::vector<RoleTransition> transitions_;
  std::vector<CollisionEvent> collisions_;
  std::vector<long> sensor_period_steps_;  ///< per agent and sensor slot: physics steps per sample
  std::unique_ptr<world::ThreadPool> pool_;  ///< the sensors' threads; none: one thread
  FleetTiming timing_;
  /// The Kinect frames of the UGVs with a vision marker tracker (none without one); used on the
  /// thread that steps the fleet only (its GL context stays current there).
  std::unique_ptr<world::Renderer> renderer_;
  /// The robots as it draws them, in agent order (markers as set up; bodies moved per frame).
  std::vector<world::RenderRobot> render_robots_;
  mutable long rendered_step_ = -1;  ///< the step whose robots the renderer shows
};

}  // namespace ugvmav::robots
