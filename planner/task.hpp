// What the exploration loop has given each agent to do (a Task per agent: nothing, drive or fly
// to a target, join a UGV), the targets a team leaves out for a while after they got an agent
// stuck (Cooldown), and where an agent believes it is.
#pragma once

#include <Eigen/Core>

#include "planner/frontiers.hpp"
#include "robots/fleet.hpp"

namespace ugvmav::planner {

/// What an agent is doing for the planner: nothing (it is free), driving (UGV) or flying (MAV)
/// to a target, or flying to join a UGV as its passive follower.
struct Task {
  enum class Kind { None, Drive, Fly, Join } kind = Kind::None;
  Candidate target;                                ///< Drive, Fly: the target it was sent to
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  ///< Fly: the true-frame end of its path, m
  double sent = 0.0;                               ///< when it was sent, s of simulation
  int collisions = 0;                              ///< the agent's collisions when it was sent
  /// Drive, Fly: the length of the path it was given over its top speed, s (it times out
  /// planner.iteration_timeout after that).
  double travel_time = 0.0;
  /// Drive: a UGV sent to fix a held MAV's estimate (its target a viewpoint near the MAV, not a
  /// frontier: failing it cools nothing down).
  bool fetch = false;
  /// Drive or Fly: it holds a target (the team's other agents keep away from it).
  bool toTarget() const { return kind == Kind::Drive || kind == Kind::Fly; }
};

/// A target left out for a while after it got an agent stuck: of this kind, at this position
/// (world, m), until this time (s of simulation).
struct Cooldown {
  CandidateKind kind = CandidateKind::Ugv;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double until = 0.0;
};

/// Where the agent believes it is (world, m): a MAV its own (drifting) estimate, a UGV its true
/// position (the paper's assumption).
inline Eigen::Vector3d estimatedPosition(const robots::Agent& agent) {
  if (agent.kind() == robots::RobotKind::Mav) return agent.estimate().pose().translation();
  return agent.pose().translation();
}

}  // namespace ugvmav::planner
