// The exploration loop (the paper's Section III): the fleet's sensors feed the team map; a
// planning iteration finds the candidates, builds the allocation instance, allocates (IP or
// greedy) and sends goals and role changes to the agents; physics and sensors run in between.
// Distributed mode (Section IV, planner.distributed): the UGVs are partitioned into teams when
// they disperse; each team has its own copy of the maps and plans alone; teams that meet merge.
// Records what a run needs for its outputs: iterations, trajectories, coverage over time,
// per-agent observed cells, leftover targets.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planner/allocation.hpp"
#include "planner/exploration_params.hpp"
#include "planner/mapping.hpp"
#include "planner/planner_config.hpp"
#include "planner/planning.hpp"
#include "planner/teams.hpp"
#include "robots/fleet.hpp"
#include "sensors/sensor_config.hpp"
#include "world/ray_caster.hpp"
#include "world/scene.hpp"
#include "world/world.hpp"

namespace ugvmav::planner {

/// Wall-clock compute time of one planning iteration by part, ms. `mapping` is the time spent
/// integrating measurements since the previous iteration.
struct IterationTimes {
  double mapping = 0.0, frontiers = 0.0, distances = 0.0, visibility = 0.0, allocation = 0.0,
         partitioning = 0.0;
  double total() const {
    return mapping + frontiers + distances + visibility + allocation + partitioning;
  }
};

/// One planning iteration as recorded. Times in s of simulation, distances in m.
struct IterationRecord {
  int index = 0;
  double sim_time = 0.0;
  std::size_t ugv_candidates = 0, passive_mav_candidates = 0, mav_candidates = 0;
  std::size_t unreachable = 0;  ///< aerial candidates no MAV can reach
  int agents = 0;               ///< agents in the instance (the free ones)
  int sent = 0;                 ///< agents sent to a target
  int joins = 0;                ///< active MAVs sent to join a UGV
  std::size_t viewpoints = 0;   ///< UGV targets added to watch MAV targets (beyond the paper)
  double objective = 0.0;
  std::string status;   ///< the allocator's status ("optimal", "fallback", "greedy", ...)
  int nodes = 0;        ///< branch-and-bound nodes
  int violations = -1;  ///< constraints the allocation violates; -1 when not checked
  double coverage_F = 0.0, coverage_A = 0.0, map_error_F = 0.0;
  double distance_total = 0.0;
  int collisions = 0, role_transitions = 0, ip_fallbacks = 0;
  double mav_pose_error = 0.0;  ///< mean over the MAVs now, m
  IterationTimes times;
  /// The parts of times.frontiers: UGV frontiers and gains, cloud clustering, aerial candidates.
  double frontiers_ugv_ms = 0.0, frontiers_cloud_ms = 0.0, frontiers_aerial_ms = 0.0;
  /// Distributed mode: the id of the team this iteration planned for (0 when centralized), its
  /// UGVs' spread D = Σ d_ij (m, Eq. 11; 0 with one UGV), the partition and merge events so far,
  /// and every agent's team id now (scene order).
  int team = 0;
  double ugv_spread = 0.0;
  int partition_events = 0, merge_events = 0;
  std::vector<int> agent_teams;
};

/// One sample of one agent's trajectory. World frame, m and rad.
struct TrajectorySample {
  double time = 0.0;
  int agent = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  const char* role = "ugv";                            ///< "ugv", "passive", "active"
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();  ///< MAVs: their own estimate
  int team = 0;                                        ///< the agent's team id
};

/// A target left at the end: dropped after failures, unreachable, or still open.
struct LeftoverTarget {
  CandidateKind kind = CandidateKind::Ugv;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double gain = 0.0;  ///< m² (0 when not known)
  std::string reason;
};

/// An agent that gave up on its target: when (s), who (agent index), which target, why.
struct TargetFailure {
  double time = 0.0;
  int agent = -1;
  Candidate target;
  std::string reason;
};

/// A change of teams in distributed mode: a split (kind "split": the teams made, their agents,
/// the spread D that set it off (m) and the partition's cut, integer weights; METIS's cut and
/// whether the exhaustive optimum beat it) or a merge (kind "merge": the two team ids, the merged
/// team's agents). Time in s.
struct TeamEvent {
  double time = 0.0;
  std::string kind;
  std::vector<int> teams;
  std::vector<std::vector<int>> members;  ///< fleet indices per team (after the event)
  double spread = 0.0;
  std::int64_t cut = -1, metis_cut = -1;
  bool metis_worse = false;
  bool from_components = false;  ///< the cut separated UGVs that can talk: the components kept
};

/// Why a run ended.
enum class StopReason { Completed, TimeLimit, Interrupted };

/// "completed", "time_limit", "interrupted".
const char* toString(StopReason reason);

/// The metrics of a run (the summary's figures). Fractions in [0, 1], m, s.
struct ExplorationMetrics {
  bool completed = false;
  StopReason reason = StopReason::TimeLimit;
  double sim_time = 0.0;
  int iterations = 0;
  MapQuality quality;
  double mav_pose_error_mean = 0.0, mav_pose_error_max = 0.0;  ///< over all MAV samples
  std::vector<std::pair<std::string, double>> distance;        ///< per agent, scene order
  double distance_total = 0.0;
  double mean_distance_per_agent = 0.0;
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
  /// Runs until exploration is complete, max_sim_time or `should_stop()` (checked every physics
  /// step); `progress` (optional) is called every simulated second, `after_step` (optional) after
  /// every physics step (a camera recorder renders from there).
  StopReason run(const std::function<bool()>& should_stop = {},
                 const std::function<void()>& progress = {},
                 const std::function<void()>& after_step = {});

  const world::Scene& scene() const { return scene_; }
  const robots::Fleet& fleet() const { return *fleet_; }
  /// The fleet's map: the one team's map, or in distributed mode all teams' maps merged (made on
  /// each call then; valid until the next call or step).
  const TeamMap& map() const;
  /// The teams now (one when centralized).
  std::vector<TeamView> teams() const;
  double simTime() const;
  const std::vector<IterationRecord>& iterations() const { return iterations_; }
  const std::vector<TrajectorySample>& trajectories() const { return trajectories_; }
  const std::vector<TargetFailure>& failures() const { return failures_; }
  /// The grid cells (row by row) the agent's own sensors have updated since the start.
  const std::vector<char>& observedCells(int agent) const {
    return observed_[static_cast<std::size_t>(agent)];
  }
  /// The candidates of every team's last iteration (after it ran).
  const FrontierSet& lastFrontiers() const { return last_frontiers_; }
  /// Coverage of F now (the cheap part of the metrics).
  double coverageF() const;
  /// Coverage of F and A and the map error now, without the cloud's RMS (cheap).
  MapQuality quickQuality() const;
  /// Every figure of the summary (computes the map quality, which walks the cloud).
  ExplorationMetrics metrics();

 private:
  struct Task;
  struct Team;
  void observe(const robots::Measurement& measurement);
  void plan(Team& team);
  /// Distributed mode, before the due teams plan: teams whose UGVs can talk merge, then each due
  /// team whose UGVs dispersed (D over the threshold, 2+ communication components) splits.
  void reorganize();
  /// Splits `teams_[index]` when its UGVs dispersed; true when it did.
  bool maybeSplit(std::size_t index);
  /// A team's UGVs (fleet indices, scene order).
  std::vector<int> ugvsOf(const Team& team) const;
  /// The UGV graph of a team's UGVs over its own map.
  UgvGraph teamGraph(Team& team, const std::vector<int>& ugvs) const;
  bool planningDue(const Team& team) const;
  void refreshLastFrontiers();
  /// Beyond the paper: for each MAV target that no UGV sees from where it stands nor from a UGV
  /// candidate, a UGV target without gain of its own (a viewpoint) from which the tracker sees a
  /// MAV there, so that the FF pairs can send a UGV to watch it.
  void addViewpoints(TeamMap& map, FrontierSet& offered, const std::vector<AllocationAgent>& agents,
                     const VisibilityModel& visibility);
  void updateTasks();
  void sample();
  void fail(int agent, const std::string& reason);
  void arrived(int agent);
  Eigen::Vector3d estimatedPosition(int agent) const;

  world::Scene scene_;
  sensors::SensorConfig sensors_;
  PlannerConfig config_;
  robots::FleetParams fleet_params_;
  std::unique_ptr<world::World> world_;
  std::unique_ptr<robots::Fleet> fleet_;
  std::vector<Team> teams_;
  std::vector<int> team_of_;       ///< agent -> index into teams_
  std::vector<int> last_partner_;  ///< MAV -> the UGV it last followed (its team on a split)
  int next_team_id_ = 1, partition_events_ = 0, merge_events_ = 0;
  double partitioning_ms_ = 0.0;  ///< team bookkeeping since the last iteration
  std::vector<TeamEvent> team_events_;
  mutable std::unique_ptr<TeamMap> merged_;
  std::vector<Task> tasks_;
  std::vector<IterationObserver> observers_;
  std::vector<IterationRecord> iterations_;
  std::vector<TrajectorySample> trajectories_;
  std::vector<TargetFailure> failures_;
  std::vector<std::vector<char>> observed_;  ///< per agent: grid cells its sensors updated
  std::vector<char> free_floor_;             ///< truth F over the grid's cells
  std::vector<char> elevated_truth_;         ///< truth A over the grid's cells
  std::size_t elevated_total_ = 0;
  std::size_t free_floor_total_ = 0;
  FrontierSet last_frontiers_;
  bool completed_ = false;
  StopReason stop_reason_ = StopReason::TimeLimit;
  double mapping_ms_ = 0.0;
  long next_sample_step_ = 0, next_coverage_step_ = 0;
  std::optional<double> t90_, t99_;
  std::optional<double> distance_at_90_, distance_at_99_;  ///< mean per agent, m
  double pose_error_sum_ = 0.0, pose_error_max_ = 0.0;
  std::size_t pose_error_samples_ = 0;
  int ip_fallbacks_ = 0, violations_ = 0;
};

}  // namespace ugvmav::planner
