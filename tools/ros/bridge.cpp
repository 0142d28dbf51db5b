// The ROS 1 bridge: see bridge.hpp. The only file with ROS types.
#include "tools/ros/bridge.hpp"

#include <fmt/format.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/Range.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>
#include <variant>
#include <vector>

#include "planner/exploration.hpp"
#include "robots/ugv.hpp"
#include "sensors/depth.hpp"
#include "sensors/mounts.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/stop_signal.hpp"

namespace ugvmav::tools::ros_bridge {
namespace {

geometry_msgs::Pose poseMessage(const Eigen::Isometry3d& pose) {
  geometry_msgs::Pose message;
  message.position.x = pose.translation().x();
  message.position.y = pose.translation().y();
  message.position.z = pose.translation().z();
  const Eigen::Quaterniond q(pose.rotation());
  message.orientation.x = q.x();
  message.orientation.y = q.y();
  message.orientation.z = q.z();
  message.orientation.w = q.w();
  return message;
}

geometry_msgs::TransformStamped transformMessage(const Eigen::Isometry3d& pose,
                                                 const std::string& parent,
                                                 const std::string& child, const ros::Time& stamp) {
  geometry_msgs::TransformStamped message;
  message.header.stamp = stamp;
  message.header.frame_id = parent;
  message.child_frame_id = child;
  message.transform.translation.x = pose.translation().x();
  message.transform.translation.y = pose.translation().y();
  message.transform.translation.z = pose.translation().z();
  const Eigen::Quaterniond q(pose.rotation());
  message.transform.rotation.x = q.x();
  message.transform.rotation.y = q.y();
  message.transform.rotation.z = q.z();
  message.transform.rotation.w = q.w();
  return message;
}

// REP 117: a range at or beyond `range_max` (no return) is +Inf.
float rangeOrInfinity(double range, double range_max) {
  return range >= range_max ? std::numeric_limits<float>::infinity() : static_cast<float>(range);
}

// An unorganized PointCloud2 (x, y, z float32) of `points` in `frame`.
template <class Point>
sensor_msgs::PointCloud2 xyzCloud(const std::vector<Point>& points, const std::string& frame,
                                  const ros::Time& stamp) {
  sensor_msgs::PointCloud2 message;
  message.header.stamp = stamp;
  message.header.frame_id = frame;
  sensor_msgs::PointCloud2Modifier modifier(message);
  modifier.setPointCloud2FieldsByString(1, "xyz");
  modifier.resize(points.size());
  message.height = 1;
  message.width = static_cast<std::uint32_t>(points.size());
  message.is_dense = true;
  if (points.empty()) return message;  // (the iterators need a point to point at)
  sensor_msgs::PointCloud2Iterator<float> x(message, "x"), y(message, "y"), z(message, "z");
  for (const Point& point : points) {
    *x = static_cast<float>(point.x());
    *y = static_cast<float>(point.y());
    *z = static_cast<float>(point.z());
    ++x, ++y, ++z;
  }
  return message;
}

// The publishers of one robot, under /<robot>/.
struct RobotTopics {
  std::string name;
  bool mav = false;
  ros::Publisher odom, ground_truth, scan, depth_points, role;
  std::vector<ros::Publisher> marker_pose;  ///< UGVs: per MAV (marker id), /<ugv>/marker_pose/<mav>
  std::vector<ros::Publisher> sonar;  ///< per transducer
  int last_role = -1;                 ///< the role last published (MAVs), -1: none yet
  // Driven from outside: its command subscription, the last command's simulation time (s; -1:
  // none yet), the goal last published (none: NaN), the commands taken and turned away.
  bool external = false;
  ros::Subscriber command;
  ros::Publisher goal;
  double command_time = -1.0;
  Eigen::Vector2d last_goal = Eigen::Vector2d::Constant(std::nan(""));
  long commands = 0, rejected_invalid = 0, rejected_oversized = 0;
  Eigen::Isometry3d last_pose = Eigen::Isometry3d::Identity();    ///< in its odom frame
  Eigen::Isometry3d last_truth = Eigen::Isometry3d::Identity();   ///< in map
  Eigen::Isometry3d map_to_odom = Eigen::Isometry3d::Identity();  ///< MAVs: moved by fixes
  int last_fixes = 0;                                             ///< MAVs: marker fixes seen
  double last_pose_time = -1.0;
};

class Bridge final : public RunExtension {
 public:
  explicit Bridge(const BridgeOptions& options) : options_(options) {}

  ~Bridge() override { shutdown(); }

  void check(const LoadedScene& loaded) override {
    for (const std::string& name : options_.external) {
      const world::RobotSpec* robot = loaded.scene.findRobot(name);
      if (robot == nullptr)
        throw InputError("--external: '" + name + "' is not a robot of the scene");
      if (robot->type != world::RobotType::Ugv)
        throw InputError("--external: " + name +
                         " is a MAV; only UGVs can be driven from outside so far");
    }
    connect();
  }
  void attach(planner::Exploration& exploration, const LoadedScene&) override {
    exploration_ = &exploration;
    const auto& agents = exploration.fleet().agents();
    tf2_msgs::TFMessage statics;
    const ros::Time start(0.0);
    for (const auto& agent : agents) {
      RobotTopics topics;
      topics.name = agent->name();
      topics.mav = agent->kind() == robots::RobotKind::Mav;
      const std::string ns = "/" + topics.name + "/";
      const std::string base = topics.name + "/base_link";
      const sensors::SensorSet& set = agent->spec().sensors;
      topics.odom = advertise<nav_msgs::Odometry>(ns + "odom", 50);
      if (!topics.mav) {
        topics.scan = advertise<sensor_msgs::LaserScan>(ns + "scan", 10);
        for (const auto& other : agents) {
          if (other->kind() != robots::RobotKind::Mav) continue;
          topics.marker_pose.push_back(
              advertise<geometry_msgs::PoseStamped>(ns + "marker_pose/" + other->name(), 10));
          if (marker_names_.size() < topics.marker_pose.size())
            marker_names_.push_back(other->name());
        }
        statics.transforms.push_back(
            transformMessage(sensors::lrfPose(Eigen::Isometry3d::Identity(), set.lrf), base,
                             topics.name + "/laser", start));
      } else {
        topics.ground_truth = advertise<nav_msgs::Odometry>(ns + "ground_truth/odom", 50);
        topics.depth_points = advertise<sensor_msgs::PointCloud2>(ns + "depth/points", 5);
        topics.role = advertise<std_msgs::String>(ns + "role", 1, true);
        for (int k = 0; k < set.sonar.transducers; ++k) {
          topics.sonar.push_back(
              advertise<sensor_msgs::Range>(ns + "sonar/" + std::to_string(k), 10));
          Eigen::Isometry3d mount = sensors::sonarPose(Eigen::Isometry3d::Identity());
          mount.rotate(
              Eigen::AngleAxisd(2.0 * M_PI * k / set.sonar.transducers, Eigen::Vector3d::UnitZ()));
          statics.transforms.push_back(
              transformMessage(mount, base, topics.name + "/sonar_" + std::to_string(k), start));
        }
        statics.transforms.push_back(
            transformMessage(sensors::depthOpticalPose(Eigen::Isometry3d::Identity()), base,
                             topics.name + "/depth_optical", start));
      }
      // A UGV's odom frame is the map frame (its odometry is its pose); a MAV's moves with its
      // marker fixes (on /tf, publishPoses).
      if (!topics.mav)
        statics.transforms.push_back(
            transformMessage(Eigen::Isometry3d::Identity(), "map", topics.name + "/odom", start));
      robots_.push_back(std::move(topics));
    }
    for (const std::string& name : options_.external) {
      for (std::size_t i = 0; i < agents.size(); ++i) {
        if (agents[i]->name() != name || robots_[i].external) continue;
        RobotTopics& topics = robots_[i];
        topics.external = true;
        exploration.driveExternally(static_cast<int>(i));
        topics.goal = advertise<geometry_msgs::PoseStamped>("/" + name + "/goal", 1, true);
        topics.command = node_->subscribe<geometry_msgs::Twist>(
            "/" + name + "/cmd_vel", 10,
            [this, i](const geometry_msgs::Twist::ConstPtr& twist) { onCommand(i, *twist); });
      }
    }
    publish(tf_static_, "/tf_static", statics);
    exploration.onMeasurement(
        [this](const robots::Measurement& measurement) { onMeasurement(measurement); });
    exploration.onIteration(
        [this](const planner::IterationRecord&, const planner::AllocationInstance& instance,
               const planner::Allocation& allocation, const planner::FrontierSet& frontiers) {
          publishPlan(instance, allocation, frontiers);
        });
    wall_start_ = std::chrono::steady_clock::now();
  }

  void afterStep() override {
    const double now = exploration_->simTime();
    // Commands that came in since the last step take effect from the next one on.
    ros::spinOnce();
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      RobotTopics& topics = robots_[i];
      if (!topics.external) continue;
      if (topics.command_time >= 0.0 && now - topics.command_time > options_.command_timeout) {
        exploration_->commandExternal(static_cast<int>(i), robots::DriveCommand{});
        topics.command_time = -1.0;
      }
    }
    const ros::Time stamp(now);
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    publish(clock_, "/clock", clock);
    if (now + 1e-9 >= next_pose_) {
      next_pose_ = now + options_.pose_period;
      publishPoses(now);
    }
    if (now + 1e-9 >= next_map_) {
      next_map_ = now + options_.map_period;
      publishMapIfChanged(stamp);
      publishAerialIfChanged(stamp);
    }
    if (options_.rate > 0.0) {
      const auto due =
          wall_start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(now / options_.rate));
      std::this_thread::sleep_until(due);
    }
    // The node shut down from outside (rosnode kill, a name clash): the run stops as on Ctrl-C.
    if (!ros::ok() && !StopSignal::requested()) {
      StopSignal::request();
      std::cerr << "ugvmav ros: the ROS node was shut down; the run stops\n";
    }
  }

  void finish(nlohmann::json& summary) override {
    // The map as the run ends (what map.pgm shows), latched for whoever asks later.
    publishMapIfChanged(ros::Time(exploration_->simTime()));
    publishAerialIfChanged(ros::Time(exploration_->simTime()));
    nlohmann::json counts = nlohmann::json::object();
    for (const auto& [topic, count] : published_) counts[topic] = count;
    nlohmann::json external = nlohmann::json::object();
    for (const RobotTopics& topics : robots_) {
      if (!topics.external) continue;
      external[topics.name] = {{"commands", topics.commands},
                               {"rejected_invalid", topics.rejected_invalid},
                               {"rejected_oversized", topics.rejected_oversized}};
    }
    summary["ros"] = {
        {"master", ros::master::getURI()},
        {"rate", options_.rate > 0.0 ? nlohmann::json(options_.rate) : nlohmann::json("max")},
        {"published", counts},
        {"external", external}};
    // What was published last (the final map and cloud) goes out on roscpp's own thread: give it
    // a moment before the node ends.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    shutdown();
  }

 private:
  // Joins the ROS master named by ROS_MASTER_URI (waiting up to --wait-master for it) as an
  // anonymous node, and advertises the global topics.
  void connect() {
    const char* uri = std::getenv("ROS_MASTER_URI");
    if (uri != nullptr && !std::regex_match(uri, std::regex(R"(https?://[^:/\s]+:[0-9]{1,5}/?)")))
      throw InputError(std::string("ROS_MASTER_URI: must read http://HOST:PORT (") + uri + ")");
    ros::M_string remappings;
    ros::init(remappings, options_.node_name,
              ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(options_.wait_master));
    while (!ros::master::check()) {
      if (std::chrono::steady_clock::now() >= give_up) {
        throw InputError("no ROS master at " + ros::master::getURI() +
                         (options_.wait_master > 0.0
                              ? fmt::format(" after waiting {:g} s", options_.wait_master)
                              : std::string()) +
                         " (start roscore, or set ROS_MASTER_URI)");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    node_ = std::make_unique<ros::NodeHandle>();
    clock_ = advertise<rosgraph_msgs::Clock>("/clock", 10);
    tf_ = advertise<tf2_msgs::TFMessage>("/tf", 100);
    tf_static_ = advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    map_ = advertise<nav_msgs::OccupancyGrid>("/map", 1, true);
    aerial_ = advertise<sensor_msgs::PointCloud2>("/aerial_cloud", 1, true);
    frontiers_ = advertise<visualization_msgs::MarkerArray>("/frontiers", 1, true);
    allocation_ = advertise<visualization_msgs::MarkerArray>("/allocation", 1, true);
  }

  template <class Message>
  ros::Publisher advertise(const std::string& topic, int queue, bool latch = false) {
    published_[topic] = 0;
    return node_->advertise<Message>(topic, static_cast<std::uint32_t>(queue), latch);
  }

  template <class Message>
  void publish(const ros::Publisher& publisher, const std::string& topic, const Message& message) {
    publisher.publish(message);
    ++published_[topic];
  }

  void shutdown() {
    if (node_) {
      node_.reset();
      ros::shutdown();
    }
  }

  // A command for external robot i: NaN or infinite parts are invalid, a speed or turn rate
  // beyond the UGV's limits is oversized; both are turned away (counted) and the robot keeps
  // its last command. The other parts of the twist (sideways, vertical, roll, pitch) are not
  // used by a differential drive.
  void onCommand(std::size_t i, const geometry_msgs::Twist& twist) {
    RobotTopics& topics = robots_[i];
    const double values[6] = {twist.linear.x,  twist.linear.y,  twist.linear.z,
                              twist.angular.x, twist.angular.y, twist.angular.z};
    for (const double value : values) {
      if (!std::isfinite(value)) {
        ++topics.rejected_invalid;
        return;
      }
    }
    const robots::UgvParams& limits = exploration_->fleet().agents()[i]->ugvBody().params();
    if (std::abs(twist.linear.x) > limits.max_speed + 1e-9 ||
        std::abs(twist.angular.z) > limits.max_turn_rate + 1e-9) {
      ++topics.rejected_oversized;
      return;
    }
    exploration_->commandExternal(static_cast<int>(i),
                                  robots::DriveCommand{twist.linear.x, twist.angular.z});
    topics.command_time = exploration_->simTime();
    ++topics.commands;
  }

  // A body-frame twist from two poses `dt` s apart.
  static geometry_msgs::Twist twistBetween(const Eigen::Isometry3d& before,
                                           const Eigen::Isometry3d& after, double dt) {
    geometry_msgs::Twist twist;
    const Eigen::Vector3d linear =
        after.rotation().transpose() * (after.translation() - before.translation()) / dt;
    const Eigen::AngleAxisd turn(before.rotation().transpose() * after.rotation());
    const Eigen::Vector3d angular = turn.axis() * turn.angle() / dt;
    twist.linear.x = linear.x();
    twist.linear.y = linear.y();
    twist.linear.z = linear.z();
    twist.angular.x = angular.x();
    twist.angular.y = angular.y();
    twist.angular.z = angular.z();
    return twist;
  }

  // Odometry and tf. A UGV's odom is its pose (map -> odom the identity). A MAV's odom frame
  // follows its own estimate continuously, as REP 105 asks: a marker fix that moves the estimate
  // moves map -> <mav>/odom instead (the estimate in map is map_to_odom * odom pose).
  void publishPoses(double now) {
    const ros::Time stamp(now);
    tf2_msgs::TFMessage transforms;
    const auto& agents = exploration_->fleet().agents();
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const robots::Agent& agent = *agents[i];
      RobotTopics& topics = robots_[i];
      const Eigen::Isometry3d truth = agent.pose();
      Eigen::Isometry3d in_odom = truth;
      if (topics.mav) {
        const Eigen::Isometry3d estimate = agent.estimate().pose();
        const int fixes = agent.state().marker_fixes;
        if (topics.last_pose_time >= 0.0 && fixes != topics.last_fixes) {
          // Fixed since the last publication: odom stays where it was (the motion of that one
          // period is dropped), the correction goes into map -> odom.
          topics.map_to_odom = estimate * topics.last_pose.inverse();
        }
        topics.last_fixes = fixes;
        in_odom = topics.map_to_odom.inverse() * estimate;
        transforms.transforms.push_back(
            transformMessage(topics.map_to_odom, "map", topics.name + "/odom", stamp));
      }
      nav_msgs::Odometry odom;
      odom.header.stamp = stamp;
      odom.header.frame_id = topics.name + "/odom";
      odom.child_frame_id = topics.name + "/base_link";
      odom.pose.pose = poseMessage(in_odom);
      const bool moved = topics.last_pose_time >= 0.0 && now > topics.last_pose_time;
      if (moved)
        odom.twist.twist = twistBetween(topics.last_pose, in_odom, now - topics.last_pose_time);
      publish(topics.odom, "/" + topics.name + "/odom", odom);
      transforms.transforms.push_back(
          transformMessage(in_odom, topics.name + "/odom", topics.name + "/base_link", stamp));
      if (topics.mav) {
        nav_msgs::Odometry ground;
        ground.header.stamp = stamp;
        ground.header.frame_id = "map";
        ground.child_frame_id = topics.name + "/base_link";
        ground.pose.pose = poseMessage(truth);
        if (moved)
          ground.twist.twist = twistBetween(topics.last_truth, truth, now - topics.last_pose_time);
        publish(topics.ground_truth, "/" + topics.name + "/ground_truth/odom", ground);
        const int role = agent.state().role == robots::MavRole::Active ? 1 : 0;
        if (role != topics.last_role) {
          topics.last_role = role;
          std_msgs::String text;
          text.data = role == 1 ? "active" : "passive";
          publish(topics.role, "/" + topics.name + "/role", text);
        }
      }
      topics.last_pose = in_odom;
      topics.last_truth = truth;
      topics.last_pose_time = now;
      if (topics.external) {
        // The planner's goal: the end of the path it gave the robot, each time it changes.
        const robots::PathFollower& follower = agent.follower();
        const Eigen::Vector2d goal = follower.goal();
        if (follower.status() == robots::FollowStatus::Following && goal != topics.last_goal) {
          topics.last_goal = goal;
          geometry_msgs::PoseStamped message;
          message.header.stamp = stamp;
          message.header.frame_id = "map";
          message.pose.position.x = goal.x();
          message.pose.position.y = goal.y();
          message.pose.orientation.w = 1.0;
          publish(topics.goal, "/" + topics.name + "/goal", message);
        }
      }
    }
    publish(tf_, "/tf", transforms);
  }

  void publishMapIfChanged(const ros::Time& stamp) {
    const planner::OccupancyGrid& grid = exploration_->map().grid();
    if (map_published_ && grid.changeStamp() == map_stamp_) return;
    map_published_ = true;
    map_stamp_ = grid.changeStamp();
    nav_msgs::OccupancyGrid message;
    message.header.stamp = stamp;
    message.header.frame_id = "map";
    message.info.map_load_time = stamp;
    message.info.resolution = static_cast<float>(grid.resolution());
    message.info.width = static_cast<std::uint32_t>(grid.width());
    message.info.height = static_cast<std::uint32_t>(grid.height());
    message.info.origin.position.x = grid.origin().x();
    message.info.origin.position.y = grid.origin().y();
    message.info.origin.orientation.w = 1.0;
    message.data.resize(grid.states().size());
    for (std::size_t i = 0; i < grid.states().size(); ++i) {
      switch (grid.states()[i]) {
        case planner::CellState::Unknown:
          message.data[i] = -1;
          break;
        case planner::CellState::Free:
          message.data[i] = 0;
          break;
        case planner::CellState::Occupied:
          message.data[i] = 100;
          break;
      }
    }
    publish(map_, "/map", message);
  }

  static visualization_msgs::Marker marker(const std::string& ns, int id, int type,
                                           const ros::Time& stamp, double r, double g, double b) {
    visualization_msgs::Marker m;
    m.header.stamp = stamp;
    m.header.frame_id = "map";
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.color.r = static_cast<float>(r);
    m.color.g = static_cast<float>(g);
    m.color.b = static_cast<float>(b);
    m.color.a = 1.0f;
    return m;
  }

  static geometry_msgs::Point point(const Eigen::Vector2d& p, double z) {
    geometry_msgs::Point q;
    q.x = p.x();
    q.y = p.y();
    q.z = z;
    return q;
  }

  // /frontiers: the paper's coloured arrows (red UGV, green passive MAV, blue MAV frontiers),
  // each at its target facing the unknown; /allocation: an arrow from each agent to its allotted
  // target (red UGVs, blue MAVs) and a yellow line for each helper pair (the UGV that watches an
  // active MAV, the UGV a MAV joins). Each iteration replaces the last.
  void publishPlan(const planner::AllocationInstance& instance,
                   const planner::Allocation& allocation, const planner::FrontierSet& frontiers) {
    const ros::Time stamp(exploration_->simTime());
    visualization_msgs::Marker clear;
    clear.header.frame_id = "map";
    clear.header.stamp = stamp;
    clear.action = visualization_msgs::Marker::DELETEALL;
    visualization_msgs::MarkerArray arrows;
    arrows.markers.push_back(clear);
    int id = 0;
    const std::pair<const std::vector<planner::Candidate>*, Eigen::Vector3d> kinds[] = {
        {&frontiers.ugv, {1, 0, 0}},
        {&frontiers.passive_mav, {0, 0.8, 0}},
        {&frontiers.mav, {0, 0, 1}}};
    for (const auto& [candidates, colour] : kinds) {
      for (const planner::Candidate& candidate : *candidates) {
        visualization_msgs::Marker m = marker("frontiers", id++, visualization_msgs::Marker::ARROW,
                                              stamp, colour.x(), colour.y(), colour.z());
        const Eigen::Vector2d facing(std::cos(candidate.yaw), std::sin(candidate.yaw));
        m.points.push_back(point(candidate.position, 0.05));
        m.points.push_back(point(candidate.position + 0.4 * facing, 0.05));
        m.scale.x = 0.04;  // shaft diameter, m
        m.scale.y = 0.1;   // head diameter
        m.scale.z = 0.1;   // head length
        arrows.markers.push_back(m);
      }
    }
    publish(frontiers_, "/frontiers", arrows);
    visualization_msgs::MarkerArray plan;
    plan.markers.push_back(clear);
    id = 0;
    visualization_msgs::Marker pairs =
        marker("allocation", id++, visualization_msgs::Marker::LINE_LIST, stamp, 1, 0.85, 0);
    pairs.scale.x = 0.03;
    for (std::size_t a = 0; a < instance.agents.size() && a < allocation.target.size(); ++a) {
      const planner::AllocationAgent& agent = instance.agents[a];
      const bool ugv = agent.role == planner::AgentRole::Ugv;
      const int target = allocation.target[a];
      if (target >= 0 && target < static_cast<int>(instance.targets.size())) {
        visualization_msgs::Marker m = marker("allocation", id++, visualization_msgs::Marker::ARROW,
                                              stamp, ugv ? 1 : 0, 0, ugv ? 0 : 1);
        m.points.push_back(point(agent.position, 0.1));
        m.points.push_back(point(instance.targets[static_cast<std::size_t>(target)].position, 0.1));
        m.scale.x = 0.05;
        m.scale.y = 0.12;
        m.scale.z = 0.15;
        plan.markers.push_back(m);
      }
      const int helper = a < allocation.helper.size() ? allocation.helper[a] : -1;
      if (helper >= 0 && helper < static_cast<int>(instance.agents.size())) {
        pairs.points.push_back(point(agent.position, 0.1));
        pairs.points.push_back(
            point(instance.agents[static_cast<std::size_t>(helper)].position, 0.1));
      }
    }
    if (!pairs.points.empty()) plan.markers.push_back(pairs);
    publish(allocation_, "/allocation", plan);
  }

  // /aerial_cloud: the team's aerial map's points (map frame), when they changed.
  void publishAerialIfChanged(const ros::Time& stamp) {
    const std::vector<Eigen::Vector3f>& points = exploration_->map().aerial().points();
    // Points change in place too: a hash (FNV-1a) of them tells a change.
    std::uint64_t hash = 1469598103934665603ULL;
    const auto* bytes = reinterpret_cast<const unsigned char*>(points.data());
    for (std::size_t k = 0; k < points.size() * sizeof(Eigen::Vector3f); ++k)
      hash = (hash ^ bytes[k]) * 1099511628211ULL;
    if (aerial_published_ && hash == aerial_hash_) return;
    aerial_published_ = true;
    aerial_hash_ = hash;
    publish(aerial_, "/aerial_cloud", xyzCloud(points, "map", stamp));
  }

  void onMeasurement(const robots::Measurement& measurement) {
    RobotTopics& topics = robots_[static_cast<std::size_t>(measurement.agent)];
    const robots::Agent& agent =
        *exploration_->fleet().agents()[static_cast<std::size_t>(measurement.agent)];
    const ros::Time stamp(measurement.stamp);
    const std::string ns = "/" + topics.name + "/";
    if (const auto* scan = std::get_if<sensors::LaserScan>(&measurement.data)) {
      sensor_msgs::LaserScan message;
      message.header.stamp = stamp;
      message.header.frame_id = topics.name + "/laser";
      message.angle_min = static_cast<float>(scan->angle_min);
      message.angle_max = static_cast<float>(scan->angle_max);
      message.angle_increment = static_cast<float>(scan->angle_increment);
      message.scan_time = static_cast<float>(1.0 / agent.spec().sensors.lrf.rate);
      message.range_min = static_cast<float>(scan->range_min);
      message.range_max = static_cast<float>(scan->range_max);
      // REP 117: a beam with no return (a miss, a lost return, closer than range_min: the
      // scan reads range_max) is +Inf.
      message.ranges.reserve(scan->ranges.size());
      for (const double range : scan->ranges)
        message.ranges.push_back(rangeOrInfinity(range, scan->range_max));
      publish(topics.scan, ns + "scan", message);
    } else if (const auto* detection = std::get_if<sensors::MarkerDetection>(&measurement.data)) {
      if (!detection->detected || detection->id < 0 ||
          detection->id >= static_cast<int>(topics.marker_pose.size()))
        return;
      // The Kinect pans to each MAV it tracks: its optical frame at this stamp goes on /tf
      // (from the UGV's base_link), and the marker's pose in it on the MAV's own topic.
      const std::string camera = topics.name + "/kinect_optical";
      tf2_msgs::TFMessage transforms;
      transforms.transforms.push_back(
          transformMessage(agent.pose().inverse() * detection->camera_pose,
                           topics.name + "/base_link", camera, stamp));
      publish(tf_, "/tf", transforms);
      geometry_msgs::PoseStamped message;
      message.header.stamp = stamp;
      message.header.frame_id = camera;
      Eigen::Isometry3d marker = Eigen::Isometry3d::Identity();
      marker.translation() = detection->position;
      marker.linear() = detection->orientation.toRotationMatrix();
      message.pose = poseMessage(marker);
      const std::size_t id = static_cast<std::size_t>(detection->id);
      publish(topics.marker_pose[id], ns + "marker_pose/" + marker_names_[id], message);
    } else if (const auto* sonar = std::get_if<sensors::SonarReading>(&measurement.data)) {
      const sensors::SonarParams& params = agent.spec().sensors.sonar;
      for (std::size_t k = 0; k < sonar->ranges.size() && k < topics.sonar.size(); ++k) {
        sensor_msgs::Range message;
        message.header.stamp = stamp;
        message.header.frame_id = topics.name + "/sonar_" + std::to_string(k);
        message.radiation_type = sensor_msgs::Range::ULTRASOUND;
        message.field_of_view = static_cast<float>(params.beam_width);
        message.min_range = static_cast<float>(sonar->range_min);
        message.max_range = static_cast<float>(sonar->range_max);
        message.range = rangeOrInfinity(sonar->ranges[k], sonar->range_max);  // no echo: +Inf
        publish(topics.sonar[k], ns + "sonar/" + std::to_string(k), message);
      }
    } else if (const auto* cloud = std::get_if<sensors::DepthCloud>(&measurement.data)) {
      publish(topics.depth_points, ns + "depth/points",
              xyzCloud(cloud->points, topics.name + "/depth_optical", stamp));
    }
  }

  BridgeOptions options_;
  std::unique_ptr<ros::NodeHandle> node_;
  ros::Publisher clock_, tf_, tf_static_, map_, aerial_, frontiers_, allocation_;
  std::vector<RobotTopics> robots_;
  std::vector<std::string> marker_names_;  ///< per marker id: the MAV that carries it
  std::map<std::string, long> published_;  ///< messages per topic
  planner::Exploration* exploration_ = nullptr;
  std::chrono::steady_clock::time_point wall_start_;
  double next_pose_ = 0.0, next_map_ = 0.0;
  bool map_published_ = false, aerial_published_ = false;
  std::uint64_t aerial_hash_ = 0;
  std::uint64_t map_stamp_ = 0;
};

}  // namespace

std::unique_ptr<RunExtension> makeBridge(const BridgeOptions& options) {
  return std::make_unique<Bridge>(options);
}

}  // namespace ugvmav::tools::ros_bridge
