// `ugvmav_ros` (also started as `ugvmav ros`): `ugvmav run` on ROS 1 topics. Exit codes: 0 ok,
// 1 the run failed, 2 bad input (a missing ROS master among it).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <memory>

#include "tools/cli/cli_common.hpp"
#include "tools/cli/run_command.hpp"
#include "tools/ros/bridge.hpp"

int main(int argc, char** argv) {
  using namespace ugvmav;
  CLI::App app{
      "ugvmav ros: explore a scene as `ugvmav run` does, publishing the clock, the robots, their "
      "sensor data and the map on ROS 1 topics (ROS_MASTER_URI names the master)"};
  tools::RunOptions run;
  tools::addRunOptions(&app, &run);
  tools::ros_bridge::BridgeOptions bridge;
  bool max_rate = false;
  app.add_option("--rate", bridge.rate,
                 "Simulated seconds per wall-clock second the run is held to (1: real time)")
      ->capture_default_str();
  app.add_flag("--max-rate", max_rate, "Run as fast as it goes (no pacing to the wall clock)");
  app.add_option("--wait-master", bridge.wait_master,
                 "Wall-clock seconds to wait for the ROS master at the start (0: it must be "
                 "there)")
      ->capture_default_str();
  app.add_option("--wait-subscribers", bridge.wait_subscribers,
                 "Wall-clock seconds to wait before the first step for the nodes already "
                 "subscribed to the bridge's topics (a rosbag record started first) to connect, "
                 "so that they miss nothing (0: start at once)")
      ->capture_default_str();
  app.add_option("--external", bridge.external,
                 "NAME,...: these robots are driven from outside, on /NAME/cmd_vel "
                 "(geometry_msgs/Twist: a UGV's linear.x and angular.z, a MAV's linear x, y, z in "
                 "its body frame and angular.z), the planner's goal going out on /NAME/goal")
      ->delimiter(',');
  app.add_option(
         "--hil", bridge.hil,
         "NAME,...: these UGVs are real robots (hardware in the loop): pose from /NAME/odom, "
         "scans from /NAME/scan, the planner's goals out on /NAME/goal; the run is paced "
         "to the wall clock (--rate, 1 by default; --max-rate refused)")
      ->delimiter(',');
  app.add_option("--data-timeout", bridge.data_timeout,
                 "Simulated seconds without odometry after which a real robot is lost (the team "
                 "plans without it until it reports again)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& parse_error) {
    const int code = app.exit(parse_error);
    return code == 0 ? 0 : tools::kExitBadInput;
  }
  return tools::exitCodeOf("ugvmav ros", [&] {
    if (max_rate && app.count("--rate") > 0)
      throw tools::InputError("--rate and --max-rate: give one of them");
    if (max_rate) bridge.rate = 0.0;
    if (!(std::isfinite(bridge.wait_master) && bridge.wait_master >= 0.0 &&
          bridge.wait_master <= 86400.0))
      throw tools::InputError(
          fmt::format("--wait-master: must lie in [0, 86400] s ({:g})", bridge.wait_master));
    if (!(std::isfinite(bridge.wait_subscribers) && bridge.wait_subscribers >= 0.0 &&
          bridge.wait_subscribers <= 86400.0))
      throw tools::InputError(fmt::format("--wait-subscribers: must lie in [0, 86400] s ({:g})",
                                          bridge.wait_subscribers));
    if (!(std::isfinite(bridge.data_timeout) && bridge.data_timeout >= 0.05 &&
          bridge.data_timeout <= 3600.0))
      throw tools::InputError(
          fmt::format("--data-timeout: must lie in [0.05, 3600] s ({:g})", bridge.data_timeout));
    if (!max_rate && !(std::isfinite(bridge.rate) && bridge.rate >= 1e-3 && bridge.rate <= 1e6))
      throw tools::InputError(
          fmt::format("--rate: must lie in [0.001, 1e6] simulated s per s ({:g})", bridge.rate));
    std::unique_ptr<tools::RunExtension> extension = tools::ros_bridge::makeBridge(bridge);
    return tools::runRun(run, extension.get());
  });
}
