// What an exploration run records for its outputs: the planning iterations, the trajectories
// (with the MAVs' pose error), the cells each agent observed, the targets given up on, coverage
// of F and A against the ground truth over time (t90/t99 and the distance travelled by then).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "planner/mapping.hpp"
#include "robots/fleet.hpp"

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
  int held_back = 0;            ///< agents whose long trip waits (holdBackLongTrips)
  std::size_t viewpoints = 0;   ///< UGV targets added to watch MAV targets (beyond the paper)
  double objective = 0.0;
  std::string status;   ///< the allocator's status ("optimal", "fallback", "greedy", ...)
  int nodes = 0;        ///< branch-and-bound nodes
  int violations = -1;  ///< constraints the allocation violates; -1 when not checked
  double coverage_F = 0.0, coverage_A = 0.0, map_error_F = 0.0;
  double distance_total = 0.0;
  int collisions = 0, role_transitions = 0, ip_fallbacks = 0;
  /// The fleet's safety-layer interventions so far (AgentState's, summed over the agents).
  int safety_stops = 0, yields = 0, reroutes = 0;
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

/// An agent that gave up on its target: when (s), who (agent index), which target, why.
struct TargetFailure {
  double time = 0.0;
  int agent = -1;
  Candidate target;
  std::string reason;
};

/// The mean distance the fleet's agents have travelled, m (0 without agents).
double meanDistancePerAgent(const robots::Fleet& fleet);

/// The records of one run. The ground truth comes as two masks over the team maps' grid cells
/// (row by row): F (free floor) and A (the elevated region).
class RunRecorder {
 public:
  /// `free_floor` and `elevated` over the same cells; `agents` agents, none observed anything.
  RunRecorder(std::vector<char> free_floor, std::vector<char> elevated, std::size_t agents);

  /// Coverage of F by these maps together (a cell counts when any map knows it), in [0, 1].
  double coverageF(const std::vector<const TeamMap*>& maps) const;
  /// Coverage of F and A and the map error of these maps as if they were merged
  /// (TeamMap::mergeFrom: per cell the state of the most certain log-odds, a top when any map has
  /// one), without the cloud's RMS. `maps` is not empty; the first one decides ties.
  MapQuality quickQuality(const std::vector<const TeamMap*>& maps) const;

  /// A coverage sample at `time` (s): the first sample at or over 0.90 / 0.99 of F sets t90 /
  /// t99 and the mean distance per agent by then (m).
  void recordCoverage(double time, double coverage_F, double distance_per_agent);
  std::optional<double> t90() const { return t90_; }
  std::optional<double> t99() const { return t99_; }
  std::optional<double> distancePerAgentAt90() const { return distance_at_90_; }
  std::optional<double> distancePerAgentAt99() const { return distance_at_99_; }

  /// One trajectory sample of every agent now; `team_ids` holds each agent's team id.
  void sampleFleet(const robots::Fleet& fleet, const std::vector<int>& team_ids);
  /// One trajectory sample; a MAV's (`mav`) distance between estimate and position (m) counts
  /// in the pose error.
  void addSample(const TrajectorySample& sample, bool mav);
  /// Every sample so far, in time order (each time every agent in scene order).
  const std::vector<TrajectorySample>& trajectories() const { return trajectories_; }
  /// Mean and largest MAV pose error over every MAV sample, m (0 without any).
  double poseErrorMean() const;
  double poseErrorMax() const { return pose_error_max_; }

  /// The grid cells (row by row) the agent's own sensors have updated since the start (set them
  /// through the mutable one).
  const std::vector<char>& observed(int agent) const;
  std::vector<char>& observed(int agent);
  /// Σ of the agents' observed cells over their union, minus 1 (0 when nothing was observed).
  double overlapRatio() const;

  /// An allocation of status `status` that violated `violations` constraints (-1: not checked):
  /// "fallback" and "infeasible" count as IP fallbacks.
  void countAllocation(const std::string& status, int violations);
  /// IP fallbacks and violated constraints over every allocation so far.
  int ipFallbacks() const { return ip_fallbacks_; }
  int violations() const { return violations_; }

  /// Completes an iteration's record with the run's state now (map quality, distance, MAV pose
  /// error, collisions, safety-layer interventions, role transitions, IP fallbacks so far) and keeps it; returns the kept one.
  const IterationRecord& addIteration(IterationRecord record, const robots::Fleet& fleet,
                                      const MapQuality& quality);
  /// Every iteration's record so far, in order.
  const std::vector<IterationRecord>& iterations() const { return iterations_; }

  /// An agent gave up on its target; every such failure so far, in order.
  void addFailure(TargetFailure failure) { failures_.push_back(std::move(failure)); }
  const std::vector<TargetFailure>& failures() const { return failures_; }

 private:
  std::vector<char> free_floor_;      ///< truth F over the grid's cells
  std::vector<char> elevated_truth_;  ///< truth A over the grid's cells
  std::size_t free_floor_total_ = 0, elevated_total_ = 0;
  std::vector<std::vector<char>> observed_;  ///< per agent: grid cells its sensors updated
  std::vector<IterationRecord> iterations_;
  std::vector<TrajectorySample> trajectories_;
  std::vector<TargetFailure> failures_;
  std::optional<double> t90_, t99_;
  std::optional<double> distance_at_90_, distance_at_99_;  ///< mean per agent, m
  double pose_error_sum_ = 0.0, pose_error_max_ = 0.0;
  std::size_t pose_error_samples_ = 0;
  int ip_fallbacks_ = 0, violations_ = 0;
};

}  // namespace ugvmav::planner
