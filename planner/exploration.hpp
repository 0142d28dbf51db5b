// The exploration loop (the paper's Section III): the fleet's sensors feed the team map; a
// planning iteration finds the candidates, builds the allocation instance, allocates (IP or
// greedy) and sends goals and role changes to the agents; physics and sensors run in between.
// Distributed mode (Section IV, planner.distributed): the UGVs are partitioned into teams when
// they disperse; each team has its own copy of the maps and plans alone; teams that meet merge.
// Records what a run needs for its outputs: iterations, trajectories, coverage over time,
// per-agent observed cells, leftover targets.
// The parts: planner/iteration.* (candidates, exclusion, instance and allocation of one team's
// iteration), planner/dispatch.* (the allocation's goals), planner/team_manager.* (the teams, their
// splits and merges), planner/run_recorder.* (the records and coverage); this class is the loop
// that ties them.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planner/allocation.hpp"
#include "planner/exploration_params.hpp"
#include "planner/iteration.hpp"
#include "planner/mapping.hpp"
#include "planner/planner_config.hpp"
#include "planner/planning.hpp"
#include "planner/run_recorder.hpp"
#include "planner/task.hpp"
#include "planner/team_manager.hpp"
#include "planner/teams.hpp"
#include "robots/fleet.hpp"
#include "sensors/sensor_config.hpp"
#include "world/ray_caster.hpp"
#include "world/scene.hpp"
#include "world/world.hpp"

namespace ugvmav::world {
class SerialWorker;
}

namespace ugvmav::planner {

class CameraAerialSource;
struct CameraMappingTotals;

/// A target left at the end: dropped after failures, unreachable, or still open.
struct LeftoverTarget {
  CandidateKind kind = CandidateKind::Ugv;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double gain = 0.0;  ///< m² (0 when not known)
  std::string reason;
};

/// Why a run ended: completed (nothing left worth exploring, and the coverage of F reached
/// explored_coverage), exhausted (nothing left worth exploring, but the coverage of F is below
/// it: a failure to explore), at the time limit, or interrupted.
enum class StopReason { Completed, Exhausted, TimeLimit, Interrupted };

/// "completed", "exhausted", "time_limit", "interrupted".
const char* toString(StopReason reason);

/// The metrics of a run (the summary's figures). Fractions in [0, 1], m, s.
struct ExplorationMetrics {
  bool completed = false;  ///< stopped as StopReason::Completed: explored
  StopReason reason = StopReason::TimeLimit;
  double sim_time = 0.0;
  int iterations = 0;
  MapQuality quality;
  double mav_pose_error_mean = 0.0, mav_pose_error_max = 0.0;  ///< over all MAV samples
  std::vector<std::pair<std::string, double>> distance;        ///< per agent, scene order
  double distance_total = 0.0;
  double mean_distance_per_agent = 0.0;
  /// Total distance over (agents x the longest agent's distance): 1 when every agent travelled
  /// as far as the busiest, 1 / agents when one did all the travelling (1 when none moved).
  double work_balance = 1.0;
  /// Per agent (scene order), s of simulation it spent free (freeAgents: no task, and for a
  /// passive MAV a UGV without one) while the run went on, and their mean.
  std::vector<std::pair<std::string, double>> idle_time;
  double mean_idle_time = 0.0;
  int collisions = 0, role_transitions = 0, ip_fallbacks = 0, violations = 0;
  std::optional<double> t90, t99;  ///< first time coverage_F reached 0.90 / 0.99
  /// Mean distance per agent (m) travelled by t90 / t99: the cost of exploring 90% / 99% of F
  /// (comparable between runs that stop at the time limit and runs that complete).
  std::optional<double> distance_per_agent_at_90, distance_per_agent_at_99;
  double overlap_ratio = 0.0;           ///< Σ per-agent observed cells / their union − 1
  double unmapped_elevated_area = 0.0;  ///< m² of the elevated region not mapped from above
  std::vector<LeftoverTarget> leftover;
  int partition_events = 0, merge_events = 0;  ///< distributed mode: splits and merges of teams
  std::vector<int> teams;                      ///< each agent's final team id (scene order)
  std::vector<TeamEvent> team_events;
};

/// A team as the loop keeps it: a stable id (0 for the first; each team made by a split gets a
/// new one, a merged team keeps the lower), its agents (fleet indices, scene order) and its map.
struct TeamView {
  int id = 0;
  std::vector<int> members;
  const TeamMap* map = nullptr;
};

/// Seconds between two attempts to send a passive MAV back to the UGV it lost.
inline constexpr double kRejoinRetry = 5.0;
/// How far below flight altitude a passive MAV may be and still be sent back to its UGV, m.
inline constexpr double kRejoinHeightMargin = 0.2;
/// Seconds after a UGV's drive to a MAV held for a fix ended without the fix before another is
/// sent.
inline constexpr double kFetchRetry = 5.0;
/// How far short of a held MAV's estimated position (on the UGV's side) a UGV sent to fix it
/// stops, m: its tracker sees a MAV at flight altitude from 0.4 to 1.8 m away horizontally, not
/// straight above.
inline constexpr double kFetchStandOff = 1.0;

/// One exploration run over a scene.
class Exploration {
 public:
  /// Called after every planning iteration with what it allocated.
  using IterationObserver = std::function<void(const IterationRecord&, const AllocationInstance&,
                                               const Allocation&, const FrontierSet&)>;

  /// The scene's fleet at its starts, an empty team map. `seed` drives every random stream.
  Exploration(world::Scene scene, const sensors::SensorConfig& sensors, const PlannerConfig& config,
              const robots::FleetParams& fleet_params, world::RayCasterBackend backend);
  ~Exploration();

  void onIteration(IterationObserver observer) { observers_.push_back(std::move(observer)); }
  /// Agent `agent` is driven from outside from now on (robots::Fleet::driveExternally).
  void driveExternally(int agent) { fleet_->driveExternally(static_cast<std::size_t>(agent)); }
  /// What externally driven agent `agent` is asked from the next step on (m/s, rad/s).
  void commandExternal(int agent, const robots::DriveCommand& command) {
    fleet_->commandExternal(static_cast<std::size_t>(agent), command);
  }
  /// What externally driven MAV `agent` flies from the next step on (robots::FlightCommand).
  void commandFlight(int agent, const robots::FlightCommand& command) {
    fleet_->commandFlight(static_cast<std::size_t>(agent), command);
  }
  /// Agent `agent` (a UGV or a MAV) is a real robot from now on (robots::Fleet::makeReal): it is
  /// placed by placeReal, its data come in by publishReal, and it starts lost (setLost) until it
  /// reports.
  void makeReal(int agent);
  /// Puts real agent `agent` at body pose X_WB (world, m; robots::Fleet::placeReal).
  void placeReal(int agent, const Eigen::Isometry3d& X_WB) {
    fleet_->placeReal(static_cast<std::size_t>(agent), X_WB);
  }
  /// A real robot's measurement (its body_pose set: where it was taken from), mapped as the
  /// simulated robots' are.
  void publishReal(const robots::Measurement& measurement) { fleet_->publishReal(measurement); }
  /// Marks agent `agent` lost (its data stopped: its task is dropped, without a failure of its
  /// target, and its team plans without it, and without a passive MAV that follows it) or back.
  void setLost(int agent, bool lost);
  /// Whether agent `agent` is lost now.
  bool isLost(int agent) const { return lost_[static_cast<std::size_t>(agent)] != 0; }
  /// Calls `observer` with every measurement the fleet publishes, after the exploration's own use
  /// of it (in publishing order, on the main thread).
  void onMeasurement(std::function<void(const robots::Measurement&)> observer) {
    fleet_->onMeasurement(std::move(observer));
  }
  /// Runs until no candidate is left (completed or exhausted), max_sim_time or `should_stop()`
  /// (checked every physics step); `progress` (optional) is called every simulated second,
  /// `after_step` (optional) after every physics step (a camera recorder renders from there).
  StopReason run(const std::function<bool()>& should_stop = {},
                 const std::function<void()>& progress = {},
                 const std::function<void()>& after_step = {});

  const world::Scene& scene() const { return scene_; }
  const robots::Fleet& fleet() const { return *fleet_; }
  /// With planner.aerial_source: camera, the MAVs' camera mapping over the run so far (segments
  /// still open are not in it until the run ends); nullptr otherwise.
  const CameraAerialSource* cameraSource() const { return camera_source_.get(); }
  /// Measures the robots' sensors on `threads` threads (>= 1) and, with more than one, integrates
  /// the measurements into the maps on a thread of their own while the robots move on; the
  /// results are the same on any number.
  void setThreads(int threads);
  /// Wall-clock seconds the main thread has waited so far for the maps' integration to catch up
  /// (0 on one thread).
  double integrationWait() const { return integration_wait_; }
  /// The fleet's map: the one team's map, or in distributed mode all teams' maps merged (made on
  /// each call then; valid until the next call or step).
  const TeamMap& map() const;
  /// The teams now (one when centralized).
  std::vector<TeamView> teams() const;
  double simTime() const;
  const std::vector<IterationRecord>& iterations() const { return recorder_->iterations(); }
  const std::vector<TrajectorySample>& trajectories() const { return recorder_->trajectories(); }
  const std::vector<TargetFailure>& failures() const { return recorder_->failures(); }
  /// The grid cells (row by row) the agent's own sensors have updated since the start.
  const std::vector<char>& observedCells(int agent) const;
  /// The candidates of every team's last iteration (after it ran).
  const FrontierSet& lastFrontiers() const { return last_frontiers_; }
  /// Coverage of F now (the cheap part of the metrics).
  double coverageF() const;
  /// Coverage of F and A and the map error now, without the cloud's RMS (cheap).
  MapQuality quickQuality() const;
  /// Every figure of the summary (computes the map quality, which walks the cloud).
  ExplorationMetrics metrics();

 private:
  void observe(const robots::Measurement& measurement);
  /// Runs `task` after every integration submitted so far: queued on the integrator (returns its
  /// ticket), or at once without one (returns 0).
  std::uint64_t inOrder(std::function<void()> task);
  /// Returns once every measurement published so far is in the maps: called before anything
  /// reads or changes a team's map (its grid, elevated and aerial maps) or the observed cells.
  void settle() const;
  /// Returns once every grid update published so far is in the maps (the integration of other
  /// measurements, which only read the grids, may go on).
  void settleGrids() const;
  /// Returns once the integrator's task `ticket` and those before it have run (0: at once).
  void waitFor(std::uint64_t ticket) const;
  /// The occupied cells of `map`'s grid within `reach` (m) of `centre` (world, m), each as an
  /// obstacle of radius 0; those in `region` (per cell, non-zero: the elevated region a MAV
  /// flies over) left out when it is given.
  static std::vector<robots::Obstacle> mappedObstacles(const TeamMap& map,
                                                       const Eigen::Vector2d& centre, double reach,
                                                       const std::vector<char>* region);
  // The loop of run(), without its final settle().
  StopReason runSteps(const std::function<bool()>& should_stop,
                      const std::function<void()>& progress,
                      const std::function<void()>& after_step);
  /// The samples and coverage due at physics step `step` (every `sample_steps` and
  /// `coverage_steps` steps).
  void recordStep(long step, long sample_steps, long coverage_steps);
  /// One planning iteration of one team: candidates, allocation, goals, record.
  void plan(Team& team);
  /// The record of an iteration of `team` at `now` (s), with the time spent since the last one.
  IterationRecord startRecord(const Team& team, double now);
  /// Notes the team's candidates in it, the record and the run (completed when no team has any).
  void noteCandidates(Team& team, const FrontierSet& frontiers, IterationRecord& record);
  /// When the team plans next; with nothing sent although agents were free, each offered target
  /// counts a failure (it gets dropped after max_failures such iterations).
  void scheduleNext(Team& team, const IterationRecord& record,
                    const std::vector<Candidate>& candidates, bool had_agents);
  /// Completes and keeps the record, then tells the observers.
  void finishIteration(IterationRecord record, const TeamAllocation& allocated,
                       const FrontierSet& offered);
  bool planningDue(const Team& team) const;
  /// The members that take part in planning: all but the lost agents and the passive MAVs that
  /// follow a lost UGV.
  std::vector<int> planningMembers(const std::vector<int>& members) const;
  /// Frees the agents that arrived, got stuck or ran out of time (every physics step).
  void updateTasks();
  /// Sends each passive MAV at flight altitude that lost its UGV (farther than
  /// planner.rejoin_distance from it, no approach being flown, not tried in the last
  /// kRejoinRetry s) back to it on a path over its team's MAV traversable space (from its
  /// estimate; none when there is no path).
  void rejoinLostFollowers();
  /// Holds each simulated MAV whose predicted position error exceeds
  /// planner.max_mav_position_stddev where it is (robots::Fleet::holdForFix), and sends a UGV of
  /// its team (its partner, else the nearest one free of another such drive) to a viewpoint
  /// kFetchStandOff short of its estimate, so that the UGV's tracker fixes it; lets it go once a
  /// fix brought the error back under the limit. Every simulated second, as rejoins.
  void fetchDriftedMavs();
  void fail(int agent, const std::string& reason);
  void arrived(int agent);

  world::Scene scene_;
  sensors::SensorConfig sensors_;
  PlannerConfig config_;
  robots::FleetParams fleet_params_;
  std::unique_ptr<world::World> world_;
  std::unique_ptr<robots::Fleet> fleet_;
  std::unique_ptr<CameraAerialSource> camera_source_;  ///< planner.aerial_source: camera
  std::unique_ptr<TeamManager> teams_;
  std::unique_ptr<RunRecorder> recorder_;
  std::vector<Task> tasks_;  ///< per agent
  std::vector<double> rejoin_tried_;
  std::vector<long> idle_steps_;  ///< per agent: physics steps it spent free (freeAgents)
  /// Per agent: since when it has been free (s of simulation), or -1 while it has a task.
  std::vector<double> free_since_;
  /// Per agent: the next target of the route the routes allocator gave it last (the
  /// commitment, planner.routes.commitment), world m.
  std::vector<std::optional<Eigen::Vector2d>>
      continuation_;                  ///< per
                                      ///< agent: s of its last rejoin attempt (-inf: none)
  std::vector<char> lost_;            ///< per agent: lost (setLost)
  /// Per agent (MAVs held for a fix): the UGV driving to fix it (-1: none), and when the last such
  /// drive ended (s; -inf: none yet).
  std::vector<int> fetcher_;
  std::vector<double> fetch_ended_;
  std::vector<IterationObserver> observers_;
  FrontierSet last_frontiers_;
  bool completed_ = false;  ///< no team has a candidate left
  StopReason stop_reason_ = StopReason::TimeLimit;
  double mapping_ms_ = 0.0;  ///< measurement integration since the last iteration
  long next_sample_step_ = 0, next_coverage_step_ = 0;
  mutable double integration_wait_ = 0.0;  ///< s, see integrationWait()
  /// Per team map: the elevated region the MAVs' safety layers last took (its simulated time,
  /// s, and its cells), renewed when kFlightRegionAge old.
  std::map<const TeamMap*, std::pair<double, std::vector<char>>> flight_regions_;
  static constexpr double kFlightRegionAge = 2.0;  ///< s
  std::uint64_t grid_ticket_ = 0;          ///< the integrator's ticket of the last scan submitted
  /// Per agent (MAVs): the look at its team's map queued at its last sonar reading, its answer
  /// to be given at the next (the integrator's ticket, 0: run; the obstacles it found).
  struct MavLook {
    std::uint64_t ticket = 0;
    std::vector<robots::Obstacle> obstacles;
  };
  std::vector<MavLook> mav_looks_;
  /// Integrates the measurements in the order they were published, while the main thread steps
  /// the robots on (none: at once, on the main thread). Last, so that it ends first.
  std::unique_ptr<world::SerialWorker> integrator_;
};

}  // namespace ugvmav::planner
