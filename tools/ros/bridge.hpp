// The ROS 1 bridge: a run of `ugvmav run` whose clock, robots, sensor data and map go out on ROS
// topics as they happen (simulation time on /clock, frames after REP 105). No ROS type here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tools/cli/run_command.hpp"

namespace ugvmav::tools::ros_bridge {

/// How the bridge paces and names what it publishes.
struct BridgeOptions {
  /// Simulated seconds per wall-clock second the run is held to (1: real time); 0: as fast as it
  /// goes (--max-rate).
  double rate = 1.0;
  std::string node_name = "ugvmav";
  /// Simulated seconds between two publications of the robots' odometry and tf (50 Hz).
  double pose_period = 0.02;
  /// Simulated seconds between two looks at the map for a change to publish on /map.
  double map_period = 1.0;
  /// Robots driven from outside: each listens on /<name>/cmd_vel instead of its own path
  /// follower (a UGV) or waypoints (a MAV), and the planner's goal for it goes out on
  /// /<name>/goal.
  std::vector<std::string> external;
  /// An external robot whose last command is older than this (simulated s) stands still.
  double command_timeout = 0.5;
  /// Wall-clock seconds to wait for the ROS master at the start (0: it must be there).
  double wait_master = 0.0;
  /// Wall-clock seconds to wait, before the first step, for the nodes already subscribed to the
  /// bridge's topics (a `rosbag record` started first) to connect (0: start at once).
  double wait_subscribers = 0.0;
  /// Real robots (UGVs, hardware in the loop): each one's pose comes from /<name>/odom and its
  /// scans from /<name>/scan; the planner maps with them and sends its goals on /<name>/goal.
  std::vector<std::string> hil;
  /// A real robot whose odometry has stopped this long (simulated s) is lost: the team plans
  /// without it until its odometry comes back.
  double data_timeout = 1.0;
  /// A message stamped more than this (simulated s) before the clock, or after it, is stale.
  double stale_limit = 0.5;
  /// A real robot's reported position more than this (m) outside the world's floor is refused.
  double world_margin = 1.0;
  /// Simulated seconds between two publications of /ugvmav/diagnostics.
  double diagnostics_period = 1.0;
  /// Wall-clock seconds between two looks at the ROS master (gone: the run goes on; back: the
  /// bridge registers its topics with it again).
  double master_check_period = 1.0;
};

/// The bridge as a run's extension. Connects to the ROS master named by ROS_MASTER_URI once the
/// run's input is checked (RunExtension::check; no master: an InputError naming it).
std::unique_ptr<RunExtension> makeBridge(const BridgeOptions& options);

}  // namespace ugvmav::tools::ros_bridge
