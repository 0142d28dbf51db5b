// The ROS 1 bridge: see bridge.hpp. The only file with ROS types.
#include "tools/ros/bridge.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <fmt/format.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <ros/xmlrpc_manager.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/Range.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <thread>
#include <variant>
#include <vector>

#include "planner/exploration.hpp"
#include "robots/ugv.hpp"
#include "sensors/depth.hpp"
#include "sensors/mounts.hpp"
#include "tools/cli/camera_output.hpp"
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

// A frame name without its leading '/' (tf2 names have none; old tf ones may).
std::string bareFrame(const std::string& frame) {
  return !frame.empty() && frame.front() == '/' ? frame.substr(1) : frame;
}

// Whether a pose's numbers are all finite and its orientation a unit quaternion (to 1 %).
bool validPose(const geometry_msgs::Pose& pose) {
  const geometry_msgs::Point& p = pose.position;
  const geometry_msgs::Quaternion& q = pose.orientation;
  const double values[7] = {p.x, p.y, p.z, q.x, q.y, q.z, q.w};
  return std::all_of(std::begin(values), std::end(values),
                     [](double value) { return std::isfinite(value); }) &&
         std::abs(Eigen::Quaterniond(q.w, q.x, q.y, q.z).norm() - 1.0) <= 0.01;
}

// A pose from a position (m) and a yaw (rad): level.
Eigen::Isometry3d levelPose(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(position);
  pose.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}

// A real robot's pose at a stamp, from its odometry (its odom frame; a UGV's on the floor, z 0;
// a MAV's at its height): m, rad, simulated s. Level: roll and pitch are not used.
struct OdomPose {
  double stamp = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Isometry3d isometry() const { return levelPose(position, yaw); }
};

// The publishers of one robot, under /<robot>/.
struct RobotTopics {
  std::string name;
  bool mav = false;
  ros::Publisher odom, ground_truth, scan, depth_points, role;
  std::vector<ros::Publisher> marker_pose;  ///< UGVs: per MAV (marker id), /<ugv>/marker_pose/<mav>
  std::vector<ros::Publisher> sonar;  ///< per transducer
  int last_role = -1;                 ///< the role last published (MAVs), -1: none yet
  // Driven from outside: its command subscription, the last command's simulation time (s; -1:
  // none yet), the goal last published (none: NaN), the commands taken (those turned away are
  // in the bridge's drop counts).
  bool external = false;
  ros::Subscriber command;
  ros::Publisher goal;
  double command_time = -1.0;
  Eigen::Vector3d last_goal = Eigen::Vector3d::Constant(std::nan(""));
  long commands = 0;
  Eigen::Isometry3d last_pose = Eigen::Isometry3d::Identity();    ///< in its odom frame
  Eigen::Isometry3d last_truth = Eigen::Isometry3d::Identity();   ///< in map
  Eigen::Isometry3d map_to_odom = Eigen::Isometry3d::Identity();  ///< MAVs: moved by fixes
  int last_fixes = 0;                                             ///< MAVs: marker fixes seen
  double last_pose_time = -1.0;
  // A real robot (hardware in the loop): its odometry and scan subscriptions, its poses of the
  // last 2 s (by stamp), when its last odometry came (simulated s; -1: never), whether its body
  // is due to be moved, its scans waiting to be mapped, what it sent, and its lost episodes
  // (start, end; end NaN while lost).
  bool real = false;
  ros::Subscriber real_odom, real_scan, real_depth;
  std::vector<ros::Subscriber> real_markers;  ///< per marker id: /<ugv>/marker_pose/<mav>
  std::vector<ros::Subscriber> real_sonar;    ///< a real MAV's, per transducer
  std::deque<OdomPose> odoms;
  double odom_received = -1.0;
  bool place_due = false;
  std::vector<std::pair<double, sensors::LaserScan>> pending_scans;
  std::vector<std::pair<double, sensors::MarkerDetection>> pending_markers;
  /// A real MAV: per transducer, its last range not yet mapped (stamp, m; +Inf no echo, -Inf too
  /// close; NaN: none) and the largest range its last message gave (m); its depth frames waiting
  /// to be mapped, and the stamp of the last one mapped (simulated s).
  std::vector<std::pair<double, double>> pending_sonar;
  std::vector<double> sonar_limit;
  std::vector<std::pair<double, sensors::DepthCloud>> pending_depth;
  double last_depth = -1e9;
  long odoms_taken = 0, scans_mapped = 0, marker_fixes = 0, sonar_mapped = 0, depth_mapped = 0;
  std::vector<std::pair<double, double>> lost_episodes;
};

class Bridge final : public RunExtension {
 public:
  explicit Bridge(const BridgeOptions& options) : options_(options) {}

  ~Bridge() override { shutdown(); }

  void check(const LoadedScene& loaded) override {
    for (const std::string& name : options_.external) {
      if (loaded.scene.findRobot(name) == nullptr)
        throw InputError("--external: '" + name + "' is not a robot of the scene");
    }
    std::set<std::string> real;
    for (const std::string& name : options_.hil) {
      const world::RobotSpec* robot = loaded.scene.findRobot(name);
      if (robot == nullptr) throw InputError("--hil: '" + name + "' is not a robot of the scene");
      if (std::find(options_.external.begin(), options_.external.end(), name) !=
          options_.external.end())
        throw InputError("--hil and --external: " + name + " is given to both");
      if (!real.insert(name).second) throw InputError("--hil: " + name + " is named twice");
    }
    if (!options_.hil.empty() && options_.rate <= 0.0)
      throw InputError(
          "--max-rate: a run with real robots (--hil) is paced to the wall clock; give --rate "
          "(1 for real robots)");
    connect();
  }
  void attach(planner::Exploration& exploration, const LoadedScene&) override {
    exploration_ = &exploration;
    const auto& agents = exploration.fleet().agents();
    tf2_msgs::TFMessage statics;
    const ros::Time start(0.0);
    for (const auto& agent : agents) {
      if (agent->kind() == robots::RobotKind::Mav) marker_names_.push_back(agent->name());
    }
    for (const auto& agent : agents) {
      RobotTopics topics;
      topics.name = agent->name();
      topics.mav = agent->kind() == robots::RobotKind::Mav;
      topics.real =
          std::find(options_.hil.begin(), options_.hil.end(), topics.name) != options_.hil.end();
      const std::string ns = "/" + topics.name + "/";
      const std::string base = topics.name + "/base_link";
      const sensors::SensorSet& set = agent->spec().sensors;
      if (topics.real) {
        // A real robot publishes its own odometry, sensor data and frames. The bridge takes a
        // UGV's odom frame as the map frame (a UGV's pose is known, the paper's assumption). A
        // MAV's odom frame starts at its start pose in the scene (on the floor, its odometry's
        // origin where it takes off) and is moved in map by its marker fixes (map -> <mav>/odom
        // on /tf).
        if (topics.mav) {
          topics.map_to_odom =
              levelPose(Eigen::Vector3d(agent->spec().start.x(), agent->spec().start.y(), 0.0),
                        agent->spec().start_yaw);
          topics.role = advertise<std_msgs::String>(ns + "role", 1, true);
          topics.pending_sonar.assign(static_cast<std::size_t>(set.sonar.transducers),
                                      {0.0, std::nan("")});
          topics.sonar_limit.assign(static_cast<std::size_t>(set.sonar.transducers), 0.0);
        } else {
          statics.transforms.push_back(
              transformMessage(Eigen::Isometry3d::Identity(), "map", topics.name + "/odom", start));
        }
        robots_.push_back(std::move(topics));
        continue;
      }
      topics.odom = advertise<nav_msgs::Odometry>(ns + "odom", 50);
      if (!topics.mav) {
        topics.scan = advertise<sensor_msgs::LaserScan>(ns + "scan", 10);
        for (const auto& other : agents) {
          if (other->kind() != robots::RobotKind::Mav) continue;
          topics.marker_pose.push_back(
              advertise<geometry_msgs::PoseStamped>(ns + "marker_pose/" + other->name(), 10));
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
      }
    }
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      if (!robots_[i].real) continue;
      exploration.makeReal(static_cast<int>(i));  // lost until its odometry comes
      robots_[i].lost_episodes.emplace_back(exploration.simTime(), std::nan(""));
      robots_[i].goal =
          advertise<geometry_msgs::PoseStamped>("/" + robots_[i].name + "/goal", 1, true);
    }
    subscribe();
    // A real robot's drivers stamp their data with this run's /clock.
    if (!options_.hil.empty()) ros::param::set("/use_sim_time", true);
    publish(tf_static_, "/tf_static", statics);
    if (options_.wait_subscribers > 0.0) waitForSubscribers();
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
    // Commands and real robots' data that came in since the last step take effect from the next
    // one on.
    ros::spinOnce();
    takeRealData(now);
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      RobotTopics& topics = robots_[i];
      if (!topics.external) continue;
      if (topics.command_time >= 0.0 && now - topics.command_time > options_.command_timeout) {
        if (topics.mav) {
          exploration_->commandFlight(static_cast<int>(i), robots::FlightCommand{});
        } else {
          exploration_->commandExternal(static_cast<int>(i), robots::DriveCommand{});
        }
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
    if (now + 1e-9 >= next_diagnostics_) {
      next_diagnostics_ = now + options_.diagnostics_period;
      publishDiagnostics(stamp);
    }
    checkMaster();
    if (options_.rate > 0.0) {
      // Held to the rate; a run that fell behind (a long planning iteration) goes on from where
      // it is instead of racing to catch up: simulated time never runs faster than the rate
      // (real robots' data would look stale, their odometry stopped).
      auto due = wall_start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(now / options_.rate));
      const auto wall_now = std::chrono::steady_clock::now();
      if (wall_now - due > std::chrono::milliseconds(100)) {
        wall_start_ += wall_now - due;
        due = wall_now;
      }
      std::this_thread::sleep_until(due);
    }
    // The node shut down from outside (rosnode kill, a name clash): the run stops as on Ctrl-C.
    if (!ros::ok() && !StopSignal::requested()) {
      StopSignal::request();
      std::cerr << "ugvmav ros: the ROS node was shut down; the run stops\n";
    }
  }

  // The recorded camera's topics: /<robot>/camera (a MAV's front camera), /<robot>/camera_down
  // or /<robot>/kinect (a UGV's), each with image_raw and camera_info.
  void recordingCamera(const world::RobotSpec& robot, sensors::CameraKind kind) override {
    const char* base = kind == sensors::CameraKind::Front  ? "camera"
                       : kind == sensors::CameraKind::Down ? "camera_down"
                                                           : "kinect";
    camera_robot_ = robot.name;
    camera_frame_ = robot.name + "/" + base + "_optical";
    image_topic_ = "/" + robot.name + "/" + base + "/image_raw";
    camera_info_topic_ = "/" + robot.name + "/" + base + "/camera_info";
    image_ = advertise<sensor_msgs::Image>(image_topic_, 5);
    camera_info_ = advertise<sensor_msgs::CameraInfo>(camera_info_topic_, 5);
  }

  // A recorded frame: its RGB image (rgb8), its intrinsics (plumb_bob, no distortion) and its
  // optical frame on /tf from the robot's base_link at the frame's stamp (the Kinect pans).
  void cameraFrame(const world::RenderedFrame& frame, const world::CameraIntrinsics& intrinsics,
                   const CameraFrameInfo& info) override {
    const ros::Time stamp(info.stamp);
    const auto& agents = exploration_->fleet().agents();
    for (const auto& agent : agents) {
      if (agent->name() != camera_robot_) continue;
      tf2_msgs::TFMessage transforms;
      transforms.transforms.push_back(transformMessage(
          agent->pose().inverse() * info.X_WC, camera_robot_ + "/base_link", camera_frame_, stamp));
      publish(tf_, "/tf", transforms);
    }
    sensor_msgs::Image image;
    image.header.stamp = stamp;
    image.header.frame_id = camera_frame_;
    image.width = static_cast<std::uint32_t>(frame.width);
    image.height = static_cast<std::uint32_t>(frame.height);
    image.encoding = "rgb8";
    image.is_bigendian = 0;
    image.step = 3 * image.width;
    image.data = frame.rgb;
    publish(image_, image_topic_, image);
    sensor_msgs::CameraInfo camera;
    camera.header = image.header;
    camera.width = image.width;
    camera.height = image.height;
    camera.distortion_model = "plumb_bob";
    camera.D.assign(5, 0.0);
    camera.K = {intrinsics.fx, 0.0, intrinsics.cx, 0.0, intrinsics.fy,
                intrinsics.cy, 0.0, 0.0,           1.0};
    camera.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    camera.P = {intrinsics.fx, 0.0, intrinsics.cx, 0.0, 0.0, intrinsics.fy,
                intrinsics.cy, 0.0, 0.0,           0.0, 1.0, 0.0};
    publish(camera_info_, camera_info_topic_, camera);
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
                               {"rejected_invalid", droppedCount(topics.name, "invalid")},
                               {"rejected_oversized", droppedCount(topics.name, "oversized")}};
    }
    nlohmann::json real = nlohmann::json::object();
    const double end = exploration_->simTime();
    for (const RobotTopics& topics : robots_) {
      if (!topics.real) continue;
      nlohmann::json episodes = nlohmann::json::array();
      double lost_time = 0.0;
      for (const auto& [from, to] : topics.lost_episodes) {
        episodes.push_back({{"from", from},
                            {"to", std::isnan(to) ? nlohmann::json(nullptr) : nlohmann::json(to)}});
        lost_time += (std::isnan(to) ? end : to) - from;
      }
      nlohmann::json& entry = real[topics.name];
      entry = {
          {"odometry_messages", topics.odoms_taken}, {"lost", episodes}, {"lost_time", lost_time}};
      if (topics.mav) {
        entry["sonar_mapped"] = topics.sonar_mapped;
        entry["depth_mapped"] = topics.depth_mapped;
      } else {
        entry["scans_mapped"] = topics.scans_mapped;
        entry["marker_fixes"] = topics.marker_fixes;
      }
    }
    nlohmann::json received = nlohmann::json::object();
    for (const auto& [topic, count] : received_) received[topic] = count;
    nlohmann::json dropped = nlohmann::json::object();
    for (const auto& [topic, reasons] : dropped_) {
      for (const auto& [reason, count] : reasons) dropped[topic][reason] = count;
    }
    summary["ros"] = {
        {"master", ros::master::getURI()},
        {"rate", options_.rate > 0.0 ? nlohmann::json(options_.rate) : nlohmann::json("max")},
        {"published", counts},
        {"received", received},
        {"dropped", dropped},
        {"master_lost", master_lost_},
        {"master_reconnections", master_reconnections_},
        {"external", external},
        {"hil", real}};
    // /use_sim_time back to what it was before the run (not set), so that nodes started on this
    // master later do not wait for a /clock that has stopped.
    if (!options_.hil.empty() && master_up_) ros::param::del("/use_sim_time");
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
    diagnostics_ = advertise<diagnostic_msgs::DiagnosticArray>("/ugvmav/diagnostics", 10);
  }

  template <class Message>
  ros::Publisher advertise(const std::string& topic, int queue, bool latch = false) {
    published_[topic] = 0;
    advertised_types_[topic] = ros::message_traits::datatype<Message>();
    ros::Publisher publisher =
        node_->advertise<Message>(topic, static_cast<std::uint32_t>(queue), latch);
    publishers_[topic] = publisher;
    return publisher;
  }

  // Waits (wall clock, up to --wait-subscribers) until every node the master lists as subscribed
  // to a topic the bridge publishes is connected to it, so that what such a node records starts
  // at the run's first message. Those still not connected then are named on stderr and the run
  // starts without them.
  void waitForSubscribers() const {
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(options_.wait_subscribers));
    std::vector<std::string> waiting;
    for (;;) {
      waiting.clear();
      XmlRpc::XmlRpcValue request, response, payload;
      request[0] = ros::this_node::getName();
      const bool answered =
          ros::master::execute("getSystemState", request, response, payload, false);
      if (answered && payload.getType() == XmlRpc::XmlRpcValue::TypeArray && payload.size() > 1) {
        XmlRpc::XmlRpcValue& subscriptions = payload[1];  // [[topic, [node, ...]], ...]
        for (int i = 0; i < subscriptions.size(); ++i) {
          const std::string topic = subscriptions[i][0];
          const auto publisher = publishers_.find(topic);
          if (publisher == publishers_.end()) continue;
          int listed = 0;
          for (int k = 0; k < subscriptions[i][1].size(); ++k) {
            if (static_cast<std::string>(subscriptions[i][1][k]) != ros::this_node::getName())
              ++listed;
          }
          if (static_cast<int>(publisher->second.getNumSubscribers()) < listed)
            waiting.push_back(topic);
        }
      } else {
        waiting.push_back("(the master did not answer getSystemState)");
      }
      if (waiting.empty()) return;
      if (std::chrono::steady_clock::now() >= give_up) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::string names;
    for (const std::string& topic : waiting) names += (names.empty() ? "" : ", ") + topic;
    std::cerr << fmt::format(
        "ugvmav ros: after waiting {:g} s (--wait-subscribers) not every subscriber is connected "
        "to {}; the run starts without them\n",
        options_.wait_subscribers, names);
  }

  // Subscribes to what the bridge listens to: the external robots' commands, the real robots'
  // odometry and scans.
  void subscribe() {
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      RobotTopics& topics = robots_[i];
      const std::string ns = "/" + topics.name + "/";
      if (topics.external) {
        topics.command = node_->subscribe<geometry_msgs::Twist>(
            ns + "cmd_vel", 10,
            [this, i](const geometry_msgs::Twist::ConstPtr& twist) { onCommand(i, *twist); });
        subscribed_types_[ns + "cmd_vel"] = ros::message_traits::datatype<geometry_msgs::Twist>();
      }
      if (topics.real) {
        topics.real_odom = node_->subscribe<nav_msgs::Odometry>(
            ns + "odom", 50,
            [this, i](const nav_msgs::Odometry::ConstPtr& odom) { onRealOdom(i, *odom); });
        subscribed_types_[ns + "odom"] = ros::message_traits::datatype<nav_msgs::Odometry>();
      }
      if (topics.real && topics.mav) {
        for (std::size_t k = 0; k < topics.pending_sonar.size(); ++k) {
          const std::string topic = ns + "sonar/" + std::to_string(k);
          topics.real_sonar.push_back(node_->subscribe<sensor_msgs::Range>(
              topic, 20, [this, i, k](const sensor_msgs::Range::ConstPtr& range) {
                onRealSonar(i, k, *range);
              }));
          subscribed_types_[topic] = ros::message_traits::datatype<sensor_msgs::Range>();
        }
        topics.real_depth = node_->subscribe<sensor_msgs::PointCloud2>(
            ns + "depth/points", 5,
            [this, i](const sensor_msgs::PointCloud2::ConstPtr& cloud) { onRealDepth(i, *cloud); });
        subscribed_types_[ns + "depth/points"] =
            ros::message_traits::datatype<sensor_msgs::PointCloud2>();
      } else if (topics.real) {
        topics.real_scan = node_->subscribe<sensor_msgs::LaserScan>(
            ns + "scan", 20,
            [this, i](const sensor_msgs::LaserScan::ConstPtr& scan) { onRealScan(i, *scan); });
        subscribed_types_[ns + "scan"] = ros::message_traits::datatype<sensor_msgs::LaserScan>();
        for (std::size_t id = 0; id < marker_names_.size(); ++id) {
          const std::string topic = ns + "marker_pose/" + marker_names_[id];
          topics.real_markers.push_back(node_->subscribe<geometry_msgs::PoseStamped>(
              topic, 10, [this, i, id](const geometry_msgs::PoseStamped::ConstPtr& pose) {
                onRealMarker(i, id, *pose);
              }));
          subscribed_types_[topic] = ros::message_traits::datatype<geometry_msgs::PoseStamped>();
        }
      }
    }
  }

  // A message on `topic` turned away for `reason` (counted for the summary and the diagnostics).
  void drop(const std::string& topic, const std::string& reason) { ++dropped_[topic][reason]; }

  // The commands to external robot `name` turned away for `reason`.
  long droppedCount(const std::string& name, const std::string& reason) const {
    const auto topic = dropped_.find("/" + name + "/cmd_vel");
    if (topic == dropped_.end()) return 0;
    const auto count = topic->second.find(reason);
    return count == topic->second.end() ? 0 : count->second;
  }

  // Whether a stamp (simulated s) is more than the stale limit away from the clock.
  bool stale(const ros::Time& stamp) const {
    const double now = exploration_->simTime();
    return std::abs(stamp.toSec() - now) > options_.stale_limit;
  }

  // A real robot's odometry: a UGV's pose in map (its odom frame taken as map; "map" accepted
  // too), a MAV's in its own odom frame (map_to_odom). Turned away: another frame, NaN/Inf or a
  // non-unit orientation, a position far outside the world, a stale or out-of-order stamp.
  void onRealOdom(std::size_t i, const nav_msgs::Odometry& odom) {
    RobotTopics& topics = robots_[i];
    const std::string topic = "/" + topics.name + "/odom";
    ++received_[topic];
    const std::string frame = bareFrame(odom.header.frame_id);
    const std::string child = bareFrame(odom.child_frame_id);
    if ((frame != topics.name + "/odom" && (topics.mav || frame != "map")) ||
        (!child.empty() && child != topics.name + "/base_link"))
      return drop(topic, "frame");
    if (!validPose(odom.pose.pose)) return drop(topic, "invalid");
    const geometry_msgs::Point& p = odom.pose.pose.position;
    const geometry_msgs::Quaternion& q = odom.pose.pose.orientation;
    const Eigen::Quaterniond orientation(q.w, q.x, q.y, q.z);
    const world::Scene& scene = exploration_->scene();
    // Where it is in map (a MAV's height within the walls', with the margin).
    const Eigen::Vector3d in_map = topics.map_to_odom * Eigen::Vector3d(p.x, p.y, p.z);
    const Eigen::Vector2d position = in_map.head<2>();
    const Eigen::Vector2d margin = Eigen::Vector2d::Constant(options_.world_margin);
    if ((position.array() < (scene.bounds_min - margin).array()).any() ||
        (position.array() > (scene.bounds_max + margin).array()).any() ||
        (topics.mav && (in_map.z() < -options_.world_margin ||
                        in_map.z() > scene.wall_height + options_.world_margin)))
      return drop(topic, "outside");
    if (stale(odom.header.stamp) ||
        (!topics.odoms.empty() && odom.header.stamp.toSec() < topics.odoms.back().stamp))
      return drop(topic, "stale");
    const Eigen::Vector3d heading = orientation.normalized() * Eigen::Vector3d::UnitX();
    OdomPose pose;
    pose.stamp = odom.header.stamp.toSec();
    pose.position = Eigen::Vector3d(p.x, p.y, topics.mav ? p.z : 0.0);
    pose.yaw = std::atan2(heading.y(), heading.x());
    // The same stamp again (the clock held still while the run planned): the newer pose.
    if (!topics.odoms.empty() && topics.odoms.back().stamp == pose.stamp) topics.odoms.pop_back();
    topics.odoms.push_back(pose);
    while (topics.odoms.front().stamp < pose.stamp - 2.0) topics.odoms.pop_front();
    topics.odom_received = exploration_->simTime();
    topics.place_due = true;
    ++topics.odoms_taken;
  }

  // A real robot's scan, in its laser frame (mounted as the scene's LRF). Turned away: another
  // frame, NaN/Inf or inconsistent angles and limits, a negative range, a count of ranges that
  // does not match the angles, a stale stamp. REP 117's non-finite ranges (no return, too close,
  // an error) and those beyond the LRF's range are misses, as the simulated LRF's are.
  void onRealScan(std::size_t i, const sensor_msgs::LaserScan& message) {
    RobotTopics& topics = robots_[i];
    const std::string topic = "/" + topics.name + "/scan";
    ++received_[topic];
    if (bareFrame(message.header.frame_id) != topics.name + "/laser") return drop(topic, "frame");
    const double angle_min = message.angle_min, angle_max = message.angle_max;
    const double increment = message.angle_increment;
    if (!std::isfinite(angle_min) || !std::isfinite(angle_max) || !std::isfinite(increment) ||
        increment == 0.0 || (angle_max - angle_min) / increment < 0.0 ||
        !std::isfinite(message.range_min) || !std::isfinite(message.range_max) ||
        message.range_min < 0.0f || message.range_max <= message.range_min)
      return drop(topic, "invalid");
    const double beams = (angle_max - angle_min) / increment + 1.0;
    if (message.ranges.empty() || message.ranges.size() > 100000 ||
        std::abs(static_cast<double>(message.ranges.size()) - beams) > 1.0)
      return drop(topic, "size");
    for (const float range : message.ranges) {
      if (std::isfinite(range) && range < 0.0f) return drop(topic, "invalid");  // not -Inf
    }
    if (stale(message.header.stamp)) return drop(topic, "stale");
    const robots::Agent& agent = *exploration_->fleet().agents()[i];
    sensors::LaserScan scan;
    scan.angle_min = angle_min;
    scan.angle_max = angle_max;
    scan.angle_increment = increment;
    scan.range_min = message.range_min;
    scan.range_max = std::min<double>(message.range_max, agent.lrf().params().range_max);
    // REP 117: +Inf (and a range at or past the limit) is no return, a miss that clears the beam
    // up to the limit; NaN (an error), -Inf and anything below range_min (too close) tell
    // nothing about the beam: traced over range_min only, with no hit (marked as on a robot,
    // which mapping does not mark occupied).
    scan.ranges.reserve(message.ranges.size());
    scan.robot_hit.assign(message.ranges.size(), -1);
    for (std::size_t k = 0; k < message.ranges.size(); ++k) {
      const float range = message.ranges[k];
      if (std::isnan(range) || range < scan.range_min) {
        scan.ranges.push_back(scan.range_min);
        scan.robot_hit[k] = static_cast<int>(i);
      } else {
        scan.ranges.push_back(range < scan.range_max ? static_cast<double>(range) : scan.range_max);
      }
    }
    topics.pending_scans.emplace_back(message.header.stamp.toSec(), std::move(scan));
  }

  // A real UGV's detection of MAV `id`'s marker: the marker's pose in the UGV's base_link (its
  // tracker's camera pose, after its pan, applied by its own tf), as this bridge's marker_pose
  // gives it in the Kinect's frame. Turned away: another frame, NaN/Inf or a non-unit
  // orientation, a marker farther than twice the tracker's range, a stale stamp.
  void onRealMarker(std::size_t i, std::size_t id, const geometry_msgs::PoseStamped& message) {
    RobotTopics& topics = robots_[i];
    const std::string topic = "/" + topics.name + "/marker_pose/" + marker_names_[id];
    ++received_[topic];
    if (bareFrame(message.header.frame_id) != topics.name + "/base_link")
      return drop(topic, "frame");
    if (!validPose(message.pose)) return drop(topic, "invalid");
    const geometry_msgs::Point& p = message.pose.position;
    const geometry_msgs::Quaternion& q = message.pose.orientation;
    const Eigen::Quaterniond orientation(q.w, q.x, q.y, q.z);
    const Eigen::Vector3d position(p.x, p.y, p.z);
    const robots::Agent& agent = *exploration_->fleet().agents()[i];
    // (From base_link, not the camera: twice the tracker's range is far outside it.)
    if (position.norm() > 2.0 * agent.marker().params().range_max) return drop(topic, "outside");
    if (stale(message.header.stamp)) return drop(topic, "stale");
    sensors::MarkerDetection detection;
    detection.visible = detection.detected = true;
    detection.id = static_cast<int>(id);
    detection.probability = 1.0;
    detection.distance = position.norm();
    detection.position = position;
    detection.orientation = orientation.normalized();
    topics.pending_markers.emplace_back(message.header.stamp.toSec(), detection);
  }

  // A real MAV's range from sonar transducer k (sensor_msgs/Range in <mav>/sonar_<k>, mounted as
  // the scene's ring). REP 117: +Inf is no echo within max_range, -Inf an echo closer than
  // min_range. Turned away: another frame, NaN or inconsistent limits, NaN or a negative finite
  // range, a stale stamp.
  void onRealSonar(std::size_t i, std::size_t k, const sensor_msgs::Range& message) {
    RobotTopics& topics = robots_[i];
    const std::string topic = "/" + topics.name + "/sonar/" + std::to_string(k);
    ++received_[topic];
    if (bareFrame(message.header.frame_id) != topics.name + "/sonar_" + std::to_string(k))
      return drop(topic, "frame");
    if (!std::isfinite(message.min_range) || !std::isfinite(message.max_range) ||
        message.min_range < 0.0f || message.max_range <= message.min_range ||
        std::isnan(message.range) || (std::isfinite(message.range) && message.range < 0.0f))
      return drop(topic, "invalid");
    if (stale(message.header.stamp)) return drop(topic, "stale");
    topics.pending_sonar[k] = {message.header.stamp.toSec(), message.range};
    topics.sonar_limit[k] = message.max_range;
  }

  // A real MAV's depth frame (sensor_msgs/PointCloud2 in <mav>/depth_optical, mounted as the
  // scene's depth sensor): its float32 x, y, z; NaN points (no return) left out; an organized
  // cloud (height > 1) keeps its pixels. Turned away: another frame, no float32 x/y/z fields or
  // a big-endian layout, a data size that does not match the layout, more than a million points
  // (oversized), a stale stamp.
  void onRealDepth(std::size_t i, const sensor_msgs::PointCloud2& message) {
    RobotTopics& topics = robots_[i];
    const std::string topic = "/" + topics.name + "/depth/points";
    ++received_[topic];
    if (bareFrame(message.header.frame_id) != topics.name + "/depth_optical")
      return drop(topic, "frame");
    std::uint32_t offsets[3] = {0, 0, 0};
    int found = 0;
    for (const sensor_msgs::PointField& field : message.fields) {
      const int axis = field.name == "x" ? 0 : field.name == "y" ? 1 : field.name == "z" ? 2 : -1;
      if (axis < 0) continue;
      if (field.datatype != sensor_msgs::PointField::FLOAT32 || field.count != 1 ||
          field.offset + 4 > message.point_step)
        return drop(topic, "invalid");
      offsets[axis] = field.offset;
      found |= 1 << axis;
    }
    if (found != 7 || message.is_bigendian) return drop(topic, "invalid");
    const std::uint64_t points = static_cast<std::uint64_t>(message.width) * message.height;
    if (points > 1000000) return drop(topic, "oversized");
    if (static_cast<std::uint64_t>(message.row_step) <
            static_cast<std::uint64_t>(message.width) * message.point_step ||
        message.data.size() != static_cast<std::uint64_t>(message.row_step) * message.height)
      return drop(topic, "size");
    if (stale(message.header.stamp)) return drop(topic, "stale");
    sensors::DepthCloud cloud;
    const bool organized = message.height > 1;
    if (organized) cloud.columns = static_cast<int>(message.width);
    for (std::uint32_t v = 0; v < message.height; ++v) {
      for (std::uint32_t u = 0; u < message.width; ++u) {
        const std::uint8_t* at = &message.data[v * message.row_step + u * message.point_step];
        float xyz[3];
        for (int axis = 0; axis < 3; ++axis) std::memcpy(&xyz[axis], at + offsets[axis], 4);
        if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) continue;
        cloud.points.emplace_back(xyz[0], xyz[1], xyz[2]);
        cloud.robot_hit.push_back(-1);
        if (organized) cloud.pixel.push_back(static_cast<int>(u + v * message.width));
      }
    }
    topics.pending_depth.emplace_back(message.header.stamp.toSec(), std::move(cloud));
  }

  // A real MAV's sonar ring as one reading, once every transducer has reported since the last
  // one: stamped with the newest range, its beams about the MAV's heading then (its odometry
  // nearest that stamp, in map) as the scene's ring has them. Ranges beyond the smallest
  // max_range the transducers gave (and the scene's) are no echo.
  void takeRealSonar(RobotTopics& topics, int agent) {
    if (topics.pending_sonar.empty() ||
        std::any_of(topics.pending_sonar.begin(), topics.pending_sonar.end(),
                    [](const auto& range) { return std::isnan(range.second); }))
      return;
    double stamp = -1e300, limit = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < topics.pending_sonar.size(); ++k) {
      stamp = std::max(stamp, topics.pending_sonar[k].first);
      limit = std::min(limit, topics.sonar_limit[k]);
    }
    const OdomPose* nearest = poseAt(topics, stamp);
    if (nearest == nullptr) {
      for (std::size_t k = 0; k < topics.pending_sonar.size(); ++k)
        drop("/" + topics.name + "/sonar/" + std::to_string(k), "no_pose");
    } else {
      const robots::Agent& mav = *exploration_->fleet().agents()[static_cast<std::size_t>(agent)];
      const sensors::SonarParams& params = mav.sonar().params();
      const Eigen::Isometry3d X_WB = topics.map_to_odom * nearest->isometry();
      const double yaw = world::yawOf(X_WB);
      sensors::SonarReading reading;
      reading.range_min = params.range_min;
      reading.range_max = std::min(limit, params.range_max);
      const std::size_t transducers = topics.pending_sonar.size();
      for (std::size_t k = 0; k < transducers; ++k) {
        const double range = topics.pending_sonar[k].second;
        reading.ranges.push_back(range == -std::numeric_limits<double>::infinity()
                                     ? reading.range_min
                                     : std::clamp(range, reading.range_min, reading.range_max));
        reading.angles.push_back(
            std::remainder(yaw + 2.0 * M_PI * static_cast<double>(k) / transducers, 2.0 * M_PI));
      }
      robots::Measurement measurement;
      measurement.stamp = stamp;
      measurement.agent = agent;
      measurement.body_pose = X_WB;
      measurement.data = std::move(reading);
      exploration_->publishReal(measurement);
      ++topics.sonar_mapped;
    }
    for (auto& range : topics.pending_sonar) range = {0.0, std::nan("")};
  }

  // A real MAV's depth frames, each placed with its odometry nearest its stamp (in map); frames
  // coming faster than the scene's depth sensor (at the MAV's role's rate) are not mapped
  // (dropped as "rate").
  void takeRealDepth(RobotTopics& topics, int agent) {
    const robots::Agent& mav = *exploration_->fleet().agents()[static_cast<std::size_t>(agent)];
    const sensors::DepthParams& params = mav.depth().params();
    const double rate =
        mav.state().role == robots::MavRole::Active ? params.rate_active : params.rate_passive;
    const std::string topic = "/" + topics.name + "/depth/points";
    for (auto& [stamp, cloud] : topics.pending_depth) {
      if (stamp < topics.last_depth + 1.0 / rate - 1e-6) {
        drop(topic, "rate");
        continue;
      }
      const OdomPose* nearest = poseAt(topics, stamp);
      if (nearest == nullptr) {
        drop(topic, "no_pose");
        continue;
      }
      topics.last_depth = stamp;
      robots::Measurement measurement;
      measurement.stamp = stamp;
      measurement.agent = agent;
      measurement.body_pose = topics.map_to_odom * nearest->isometry();
      measurement.data = std::move(cloud);
      exploration_->publishReal(measurement);
      ++topics.depth_mapped;
    }
    topics.pending_depth.clear();
  }

  // After a real UGV's detection fixed MAV `mav` (agent index) and the MAV is real: its odom
  // frame moves in map so that its odometry nearest the detection's stamp reads as the fix
  // (x, y and yaw from the fix, the height its own), and its body goes there.
  void moveRealOdomFrame(std::size_t mav, double stamp) {
    RobotTopics& topics = robots_[mav];
    if (!topics.real) return;
    const OdomPose* nearest = poseAt(topics, stamp);
    if (nearest == nullptr) return;
    const Eigen::Isometry3d fixed = exploration_->fleet().agents()[mav]->estimate().pose();
    // The height is the MAV's own at the detection's stamp: the estimate's height is that of its
    // latest odometry (placeReal), which a late detection would shift the odom frame by.
    const Eigen::Vector3d position(fixed.translation().x(), fixed.translation().y(),
                                   (topics.map_to_odom * nearest->isometry()).translation().z());
    const Eigen::Isometry3d level = levelPose(position, world::yawOf(fixed));
    topics.map_to_odom = level * nearest->isometry().inverse();
    topics.place_due = !topics.odoms.empty();
  }

  // The odometry of a real robot nearest a stamp (within the stale limit), or null.
  const OdomPose* poseAt(const RobotTopics& topics, double stamp) const {
    const OdomPose* nearest = nullptr;
    for (const OdomPose& pose : topics.odoms) {
      if (nearest == nullptr || std::abs(pose.stamp - stamp) < std::abs(nearest->stamp - stamp))
        nearest = &pose;
    }
    if (nearest == nullptr || std::abs(nearest->stamp - stamp) > options_.stale_limit)
      return nullptr;
    return nearest;
  }

  // Between two steps: each real robot's body goes to its last odometry, its scans go into the
  // maps and its marker detections fix the MAVs (placed with its odometry nearest their stamps),
  // and a robot whose odometry stopped for the data timeout is lost (back when it comes again).
  void takeRealData(double now) {
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      RobotTopics& topics = robots_[i];
      if (!topics.real) continue;
      const int agent = static_cast<int>(i);
      if (topics.place_due) {
        exploration_->placeReal(agent, topics.map_to_odom * topics.odoms.back().isometry());
        topics.place_due = false;
      }
      if (topics.mav) {
        takeRealSonar(topics, agent);
        takeRealDepth(topics, agent);
      }
      for (auto& [stamp, scan] : topics.pending_scans) {
        const OdomPose* nearest = poseAt(topics, stamp);
        if (nearest == nullptr) {
          drop("/" + topics.name + "/scan", "no_pose");
          continue;
        }
        robots::Measurement measurement;
        measurement.stamp = stamp;
        measurement.agent = agent;
        measurement.body_pose = nearest->isometry();
        measurement.data = std::move(scan);
        exploration_->publishReal(measurement);
        ++topics.scans_mapped;
      }
      topics.pending_scans.clear();
      for (auto& [stamp, detection] : topics.pending_markers) {
        const OdomPose* nearest = poseAt(topics, stamp);
        if (nearest == nullptr) {
          drop("/" + topics.name + "/marker_pose/" +
                   marker_names_[static_cast<std::size_t>(detection.id)],
               "no_pose");
          continue;
        }
        detection.camera_pose = nearest->isometry();  // the marker is given in base_link
        robots::Measurement measurement;
        measurement.stamp = stamp;
        measurement.agent = agent;
        measurement.body_pose = nearest->isometry();
        measurement.data = detection;
        exploration_->publishReal(measurement);
        ++topics.marker_fixes;
        const int mav =
            exploration_->fleet().find(marker_names_[static_cast<std::size_t>(detection.id)]);
        moveRealOdomFrame(static_cast<std::size_t>(mav), stamp);
      }
      topics.pending_markers.clear();
      const bool lost =
          topics.odom_received < 0.0 || now - topics.odom_received > options_.data_timeout;
      if (lost == exploration_->isLost(agent)) continue;
      exploration_->setLost(agent, lost);
      if (lost) {
        topics.lost_episodes.emplace_back(now, std::nan(""));
        std::cerr << fmt::format("ugvmav ros: {} lost at {:.1f} s (no odometry for {:g} s)\n",
                                 topics.name, now, options_.data_timeout);
      } else {
        if (!topics.lost_episodes.empty()) topics.lost_episodes.back().second = now;
        std::cerr << fmt::format("ugvmav ros: {} reports at {:.1f} s\n", topics.name, now);
      }
    }
  }

  // /ugvmav/diagnostics: the bridge's counts of messages received and turned away (per topic
  // and reason), and each real robot's state (ok, lost).
  void publishDiagnostics(const ros::Time& stamp) {
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = stamp;
    auto value = [](const std::string& key, const std::string& text) {
      diagnostic_msgs::KeyValue pair;
      pair.key = key;
      pair.value = text;
      return pair;
    };
    diagnostic_msgs::DiagnosticStatus bridge;
    bridge.name = "ugvmav: bridge";
    bridge.hardware_id = options_.node_name;
    long dropped = 0;
    for (const auto& [topic, count] : received_)
      bridge.values.push_back(value("received " + topic, std::to_string(count)));
    for (const auto& [topic, reasons] : dropped_) {
      for (const auto& [reason, count] : reasons) {
        bridge.values.push_back(value("dropped " + topic + " " + reason, std::to_string(count)));
        dropped += count;
      }
    }
    bridge.level = dropped > 0 ? diagnostic_msgs::DiagnosticStatus::WARN
                               : diagnostic_msgs::DiagnosticStatus::OK;
    bridge.message = dropped > 0 ? fmt::format("{} messages dropped", dropped) : "ok";
    array.status.push_back(bridge);
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      const RobotTopics& topics = robots_[i];
      if (!topics.real) continue;
      diagnostic_msgs::DiagnosticStatus robot;
      robot.name = "ugvmav: " + topics.name;
      robot.hardware_id = topics.name;
      const bool lost = exploration_->isLost(static_cast<int>(i));
      robot.level =
          lost ? diagnostic_msgs::DiagnosticStatus::ERROR : diagnostic_msgs::DiagnosticStatus::OK;
      robot.message = !lost ? "ok" : topics.odom_received < 0.0 ? "lost: no odometry yet" : "lost";
      robot.values.push_back(value("odometry messages", std::to_string(topics.odoms_taken)));
      if (topics.mav) {
        robot.values.push_back(value("sonar readings mapped", std::to_string(topics.sonar_mapped)));
        robot.values.push_back(value("depth frames mapped", std::to_string(topics.depth_mapped)));
      } else {
        robot.values.push_back(value("scans mapped", std::to_string(topics.scans_mapped)));
      }
      robot.values.push_back(value("lost episodes", std::to_string(topics.lost_episodes.size())));
      array.status.push_back(robot);
    }
    publish(diagnostics_, "/ugvmav/diagnostics", array);
  }

  // Every master_check_period s of wall clock: a master gone leaves the run going (the topics'
  // connections stay); a master back (restarted) gets the bridge's publishers registered again
  // and its subscriptions made anew, as at the start.
  void checkMaster() {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_master_check_) return;
    next_master_check_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(options_.master_check_period));
    const bool up = ros::master::check();
    if (up == master_up_) return;
    master_up_ = up;
    if (!up) {
      ++master_lost_;
      std::cerr << "ugvmav ros: the ROS master at " << ros::master::getURI()
                << " is gone; the run goes on and reconnects when it is back\n";
      return;
    }
    // Registered as roscpp registers at advertise and subscribe, keeping the connections the
    // topics have (a subscription made anew would drop its links to publishers that do not
    // register again). Not all of it taken: tried again at the next look.
    bool registered = true;
    auto registration = [&](const char* method, const std::string& topic,
                            const std::string& type) {
      XmlRpc::XmlRpcValue request, response, payload;
      request[0] = ros::this_node::getName();
      request[1] = topic;
      request[2] = type;
      request[3] = ros::XMLRPCManager::instance()->getServerURI();
      registered = ros::master::execute(method, request, response, payload, false) && registered;
    };
    for (const auto& [topic, type] : advertised_types_) registration("registerPublisher", topic, type);
    for (const auto& [topic, type] : subscribed_types_)
      registration("registerSubscriber", topic, type);
    if (!options_.hil.empty()) ros::param::set("/use_sim_time", true);
    if (!registered) {
      master_up_ = false;
      return;
    }
    ++master_reconnections_;
    std::cerr << "ugvmav ros: the ROS master is back; topics registered again\n";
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
    const std::string topic = "/" + topics.name + "/cmd_vel";
    ++received_[topic];
    const double values[6] = {twist.linear.x,  twist.linear.y,  twist.linear.z,
                              twist.angular.x, twist.angular.y, twist.angular.z};
    if (!std::all_of(std::begin(values), std::end(values),
                     [](double value) { return std::isfinite(value); }))
      return drop(topic, "invalid");
    const robots::Agent& agent = *exploration_->fleet().agents()[i];
    if (topics.mav) {
      // Body frame: x forward, y left, z up; a turn about z.
      const robots::MavParams& limits = agent.mavBody().params();
      if (std::hypot(twist.linear.x, twist.linear.y) > limits.max_speed + 1e-9 ||
          std::abs(twist.linear.z) > limits.max_vertical_speed + 1e-9 ||
          std::abs(twist.angular.z) > robots::kMaxMavYawRate + 1e-9)
        return drop(topic, "oversized");
      robots::FlightCommand command;
      command.velocity = Eigen::Vector3d(twist.linear.x, twist.linear.y, twist.linear.z);
      command.yaw_rate = twist.angular.z;
      exploration_->commandFlight(static_cast<int>(i), command);
    } else {
      const robots::UgvParams& limits = agent.ugvBody().params();
      if (std::abs(twist.linear.x) > limits.max_speed + 1e-9 ||
          std::abs(twist.angular.z) > limits.max_turn_rate + 1e-9)
        return drop(topic, "oversized");
      exploration_->commandExternal(static_cast<int>(i),
                                    robots::DriveCommand{twist.linear.x, twist.angular.z});
    }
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
      if (topics.real) {  // its odometry and frames are its own; a MAV's odom frame in map ours
        if (topics.mav) {
          transforms.transforms.push_back(
              transformMessage(topics.map_to_odom, "map", topics.name + "/odom", stamp));
          publishRole(agent, topics);
        }
        publishGoal(i, topics, stamp);
        continue;
      }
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
        publishRole(agent, topics);
      }
      topics.last_pose = in_odom;
      topics.last_truth = truth;
      topics.last_pose_time = now;
      if (topics.external) publishGoal(i, topics, stamp);
    }
    publish(tf_, "/tf", transforms);
  }

  // A MAV's role (std_msgs/String "active" or "passive", latched), each time it changes.
  void publishRole(const robots::Agent& agent, RobotTopics& topics) {
    const int role = agent.state().role == robots::MavRole::Active ? 1 : 0;
    if (role == topics.last_role) return;
    topics.last_role = role;
    std_msgs::String text;
    text.data = role == 1 ? "active" : "passive";
    publish(topics.role, "/" + topics.name + "/role", text);
  }

  // An external or real robot's goal: the end of the path the planner gave it (a MAV's last
  // waypoint, at its height; a real passive MAV with none, the point it is to trail its UGV at,
  // again each time it moves by 5 cm), each time it changes.
  void publishGoal(std::size_t i, RobotTopics& topics, const ros::Time& stamp) {
    const robots::Fleet& fleet = exploration_->fleet();
    const robots::Agent& agent = *fleet.agents()[i];
    Eigen::Vector3d goal = Eigen::Vector3d::Zero();
    if (topics.mav && topics.real) {
      const std::optional<Eigen::Vector3d> flight = fleet.flightGoal(i);
      if (!flight || (*flight - topics.last_goal).norm() < 0.05) return;
      goal = *flight;
    } else if (topics.mav) {
      if (agent.state().flight_path.empty()) return;
      goal = agent.state().flight_path.back();
    } else {
      const robots::PathFollower& follower = agent.follower();
      if (follower.status() != robots::FollowStatus::Following) return;
      goal.head<2>() = follower.goal();
    }
    if (goal == topics.last_goal) return;
    topics.last_goal = goal;
    geometry_msgs::PoseStamped message;
    message.header.stamp = stamp;
    message.header.frame_id = "map";
    message.pose.position.x = goal.x();
    message.pose.position.y = goal.y();
    message.pose.position.z = goal.z();
    message.pose.orientation.w = 1.0;
    publish(topics.goal, "/" + topics.name + "/goal", message);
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
    if (topics.real) return;  // its own data, on its own topics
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
      // The Kinect pans to each MAV it tracks (all of those in view at one stamp): its optical
      // frame as turned to this MAV, <ugv>/kinect_optical_<mav>, goes on /tf at this stamp (from
      // the UGV's base_link; one frame per MAV, as tf keeps one transform per frame and stamp),
      // and the marker's pose in it on the MAV's own topic.
      const std::string camera =
          topics.name + "/kinect_optical_" + marker_names_[static_cast<std::size_t>(detection->id)];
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
  ros::Publisher clock_, tf_, tf_static_, map_, aerial_, frontiers_, allocation_, diagnostics_;
  ros::Publisher image_, camera_info_;  ///< the recorded camera's (--record-camera)
  std::string camera_robot_, camera_frame_, image_topic_, camera_info_topic_;
  std::vector<RobotTopics> robots_;
  std::vector<std::string> marker_names_;  ///< per marker id: the MAV that carries it
  std::map<std::string, long> published_;  ///< messages per topic
  std::map<std::string, std::string> advertised_types_;  ///< per topic published: its type
  std::map<std::string, ros::Publisher> publishers_;     ///< per topic published: its publisher
  std::map<std::string, std::string> subscribed_types_;  ///< per topic subscribed: its type
  std::map<std::string, long> received_;                        ///< messages per topic subscribed
  std::map<std::string, std::map<std::string, long>> dropped_;  ///< per topic and reason
  bool master_up_ = true;
  long master_lost_ = 0, master_reconnections_ = 0;
  std::chrono::steady_clock::time_point next_master_check_;
  planner::Exploration* exploration_ = nullptr;
  std::chrono::steady_clock::time_point wall_start_;
  double next_pose_ = 0.0, next_map_ = 0.0, next_diagnostics_ = 0.0;
  bool map_published_ = false, aerial_published_ = false;
  std::uint64_t aerial_hash_ = 0;
  std::uint64_t map_stamp_ = 0;
};

}  // namespace

std::unique_ptr<RunExtension> makeBridge(const BridgeOptions& options) {
  return std::make_unique<Bridge>(options);
}

}  // namespace ugvmav::tools::ros_bridge
