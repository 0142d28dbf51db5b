#include "tools/cli/run_outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "planner/camera_aerial_source.hpp"
#include "tools/cli/map_command.hpp"
#include "tools/cli/video_writer.hpp"
#include "world/atomic_file.hpp"
#include "world/image_io.hpp"
#include "world/numeric.hpp"

namespace ugvmav::tools {
namespace {

// Median, 95th percentile and maximum of a list of figures.
nlohmann::json spread(std::vector<double> values) {
  if (values.empty()) return {{"median", 0.0}, {"p95", 0.0}, {"max", 0.0}};
  std::sort(values.begin(), values.end());
  auto at = [&](double q) {
    return values[std::min(values.size() - 1,
                           static_cast<std::size_t>(std::ceil(q * values.size())) - 1)];
  };
  return {{"median", values[(values.size() - 1) / 2]}, {"p95", at(0.95)}, {"max", values.back()}};
}

// Every agent's team as "name:id name:id ...".
std::string teamsField(const planner::Exploration& exploration, const std::vector<int>& teams) {
  std::string field;
  const auto& agents = exploration.fleet().agents();
  for (std::size_t i = 0; i < teams.size() && i < agents.size(); ++i)
    field += fmt::format("{}{}:{}", i ? " " : "", agents[i]->name(), teams[i]);
  return field;
}

// What a collision touched: "wall 3", "object 5 (desk)", "outer wall".
std::string solidName(const world::Scene& scene, const std::vector<world::Solid>& solids,
                      int solid) {
  if (solid < 0 || solid >= static_cast<int>(solids.size())) return "static geometry";
  const world::Solid& s = solids[static_cast<std::size_t>(solid)];
  switch (s.source) {
    case world::SolidSource::Wall:
      return fmt::format("wall {}", s.source_index);
    case world::SolidSource::Object:
      return fmt::format(
          "object {} ({})", s.source_index,
          world::toString(scene.objects[static_cast<std::size_t>(s.source_index)].type));
    case world::SolidSource::MapCells:
      return "map wall";
    case world::SolidSource::OuterWall:
      return "outer wall";
  }
  return "static geometry";
}

nlohmann::json optionalValue(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// distance_m: each agent's distance and the total, m.
nlohmann::json distanceJson(const planner::ExplorationMetrics& metrics) {
  nlohmann::json distance = nlohmann::json::object();
  for (const auto& [name, metres] : metrics.distance) distance[name] = metres;
  distance["total"] = metrics.distance_total;
  return distance;
}

// idle_time_s: per agent, s it spent free, and their mean.
nlohmann::json idleJson(const planner::ExplorationMetrics& metrics) {
  nlohmann::json idle = nlohmann::json::object();
  for (const auto& [name, seconds] : metrics.idle_time) idle[name] = seconds;
  idle["mean"] = metrics.mean_idle_time;
  return idle;
}

// collision_events: each collision's time, agent and what it touched.
nlohmann::json collisionEventsJson(const planner::Exploration& exploration,
                                   const world::Scene& scene) {
  nlohmann::json events = nlohmann::json::array();
  const auto& agents = exploration.fleet().agents();
  const std::vector<world::Solid> solids = world::sceneSolids(scene);
  for (const robots::CollisionEvent& event : exploration.fleet().collisions()) {
    const robots::Agent& agent = *agents[static_cast<std::size_t>(event.robot)];
    events.push_back({{"t", event.time},
                      {"agent", agent.name()},
                      {"with", event.other_robot >= 0
                                   ? agents[static_cast<std::size_t>(event.other_robot)]->name()
                                   : solidName(scene, solids, event.solid)}});
  }
  return events;
}

// target_failures: each target an agent gave up, when and why.
nlohmann::json targetFailuresJson(const planner::Exploration& exploration) {
  nlohmann::json failures = nlohmann::json::array();
  const auto& agents = exploration.fleet().agents();
  for (const planner::TargetFailure& failure : exploration.failures()) {
    failures.push_back({{"t", failure.time},
                        {"agent", agents[static_cast<std::size_t>(failure.agent)]->name()},
                        {"kind", planner::toString(failure.target.kind)},
                        {"x", failure.target.position.x()},
                        {"y", failure.target.position.y()},
                        {"reason", failure.reason}});
  }
  return failures;
}

// leftover: the targets still open at the end, with their gain m^2 and why.
nlohmann::json leftoverJson(const planner::ExplorationMetrics& metrics) {
  nlohmann::json leftover = nlohmann::json::array();
  for (const planner::LeftoverTarget& target : metrics.leftover) {
    leftover.push_back({{"kind", planner::toString(target.kind)},
                        {"x", target.position.x()},
                        {"y", target.position.y()},
                        {"gain_m2", target.gain},
                        {"reason", target.reason}});
  }
  return leftover;
}

// team_events: each split or merge with the teams' members by name.
nlohmann::json teamEventsJson(const planner::Exploration& exploration,
                              const planner::ExplorationMetrics& metrics) {
  const auto& agents = exploration.fleet().agents();
  nlohmann::json team_events = nlohmann::json::array();
  for (const planner::TeamEvent& event : metrics.team_events) {
    nlohmann::json members = nlohmann::json::array();
    for (const std::vector<int>& team : event.members) {
      nlohmann::json names = nlohmann::json::array();
      for (const int i : team) names.push_back(agents[static_cast<std::size_t>(i)]->name());
      members.push_back(names);
    }
    nlohmann::json entry = {
        {"t", event.time}, {"kind", event.kind}, {"teams", event.teams}, {"members", members}};
    if (event.kind == "split") {
      entry["ugv_spread_m"] = event.spread;
      entry["cut"] = event.cut;
      entry["metis_cut"] = event.metis_cut;
      entry["metis_worse"] = event.metis_worse;
      entry["from_components"] = event.from_components;
    }
    team_events.push_back(entry);
  }
  return team_events;
}

// timing: each part's iteration times (median, p95, max in ms), wall s, real-time factor.
nlohmann::json timingJson(const planner::Exploration& exploration,
                          const planner::ExplorationMetrics& metrics, double wall_seconds) {
  std::vector<double> parts[7];
  for (const planner::IterationRecord& r : exploration.iterations()) {
    parts[0].push_back(r.times.mapping);
    parts[1].push_back(r.times.frontiers);
    parts[2].push_back(r.times.distances);
    parts[3].push_back(r.times.visibility);
    parts[4].push_back(r.times.allocation);
    parts[5].push_back(r.times.partitioning);
    parts[6].push_back(r.times.total());
  }
  return {{"iteration_ms",
           {{"mapping", spread(parts[0])},
            {"frontiers", spread(parts[1])},
            {"distances", spread(parts[2])},
            {"visibility", spread(parts[3])},
            {"allocation", spread(parts[4])},
            {"partitioning", spread(parts[5])},
            {"total", spread(parts[6])}}},
          {"wall_s", wall_seconds},
          {"real_time_factor", wall_seconds > 0 ? metrics.sim_time / wall_seconds : 0.0}};
}

}  // namespace

std::string snapshotPng(const planner::Exploration& exploration,
                        const planner::FrontierSet& frontiers,
                        const planner::AllocationInstance& instance,
                        const planner::Allocation& allocation, bool distributed,
                        const std::vector<int>& stops_before) {
  std::vector<PictureRobot> robots;
  const auto& agents = exploration.fleet().agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const robots::Agent& agent = *agents[i];
    const Eigen::Isometry3d pose = agent.pose();
    PictureRobot robot{
        pose.translation().head<2>(), world::yawOf(pose), agent.kind() == robots::RobotKind::Mav,
        agent.kind() == robots::RobotKind::Mav && agent.state().role == robots::MavRole::Active};
    robot.yielding = agent.state().waiting_since >= 0.0;
    robot.stopped = i < stops_before.size() && agent.state().safety_stops > stops_before[i];
    robots.push_back(robot);
  }
  if (distributed) {
    for (const planner::TeamView& team : exploration.teams()) {
      for (const int member : team.members) robots[static_cast<std::size_t>(member)].team = team.id;
    }
  }
  // The allotted visibility pairs: a MAV sent to a target with the UGV that watches it (from
  // its own target when it has one, else from where it stands).
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;
  for (std::size_t a = 0; a < instance.agents.size() && a < allocation.target.size(); ++a) {
    if (instance.agents[a].role != planner::AgentRole::PassiveMav) continue;
    const int target = allocation.target[a], helper = allocation.helper[a];
    if (target < 0 || helper < 0) continue;
    const int helper_target = allocation.target[static_cast<std::size_t>(helper)];
    const Eigen::Vector2d watcher =
        helper_target >= 0 ? instance.targets[static_cast<std::size_t>(helper_target)].position
                           : instance.agents[static_cast<std::size_t>(helper)].position;
    pairs.emplace_back(watcher, instance.targets[static_cast<std::size_t>(target)].position);
  }
  return mapPicturePng(exploration.map(), frontiers, robots, pairs);
}

std::string iterationsCsv(const planner::Exploration& exploration) {
  const std::vector<planner::IterationRecord>& records = exploration.iterations();
  std::string csv =
      "iteration,sim_time_s,ugv_candidates,passive_mav_candidates,mav_candidates,unreachable,"
      "viewpoints,agents,sent,joins,held_back,status,objective,nodes,violations,coverage_F,"
      "coverage_A,map_error_F,distance_total_m,collisions,safety_stops,yields,reroutes,"
      "role_transitions,ip_fallbacks,mav_pose_error_m,"
      "mapping_ms,frontiers_ms,distances_ms,visibility_ms,allocation_ms,partitioning_ms,frontiers_"
      "ugv_ms,frontiers_cloud_ms,"
      "frontiers_aerial_ms,team,ugv_spread_m,partition_events,merge_events,teams\n";
  for (const planner::IterationRecord& r : records) {
    csv += fmt::format(
        "{},{:.3f},{},{},{},{},{},{},{},{},{},{},{:.6g},{},{},{:.5f},{:.5f},{:.5f},{:.3f},{},"
        "{},{},{},{},{},"
        "{:.4f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{},{:.3f},{},{},"
        "{}\n",
        r.index, r.sim_time, r.ugv_candidates, r.passive_mav_candidates, r.mav_candidates,
        r.unreachable, r.viewpoints, r.agents, r.sent, r.joins, r.held_back, r.status,
        r.objective, r.nodes, r.violations, r.coverage_F, r.coverage_A, r.map_error_F,
        r.distance_total, r.collisions, r.safety_stops, r.yields, r.reroutes, r.role_transitions,
        r.ip_fallbacks, r.mav_pose_error, r.times.mapping, r.times.frontiers,
        r.times.distances, r.times.visibility, r.times.allocation, r.times.partitioning,
        r.frontiers_ugv_ms, r.frontiers_cloud_ms, r.frontiers_aerial_ms, r.team, r.ugv_spread,
        r.partition_events, r.merge_events, teamsField(exploration, r.agent_teams));
  }
  return csv;
}

std::string trajectoriesCsv(const planner::Exploration& exploration) {
  std::string csv = "t,agent,x,y,z,yaw,role,estimated_x,estimated_y,estimated_z,team\n";
  const auto& agents = exploration.fleet().agents();
  for (const planner::TrajectorySample& s : exploration.trajectories()) {
    const bool mav = agents[static_cast<std::size_t>(s.agent)]->kind() == robots::RobotKind::Mav;
    csv += fmt::format("{:.3f},{},{:.4f},{:.4f},{:.4f},{:.4f},{},", s.time,
                       agents[static_cast<std::size_t>(s.agent)]->name(), s.position.x(),
                       s.position.y(), s.position.z(), s.yaw, s.role);
    csv +=
        mav ? fmt::format("{:.4f},{:.4f},{:.4f},", s.estimate.x(), s.estimate.y(), s.estimate.z())
            : std::string(",,,");
    csv += fmt::format("{}\n", s.team);
  }
  return csv;
}

nlohmann::json runSummary(const planner::Exploration& exploration,
                          const planner::ExplorationMetrics& metrics, const world::Scene& scene,
                          const planner::PlannerConfig& config, const RunDescription& run) {
  const auto& agents = exploration.fleet().agents();
  nlohmann::json collisions_by_agent = nlohmann::json::object();
  for (const auto& agent : agents) collisions_by_agent[agent->name()] = agent->state().collisions;
  // Contacts with another robot and with static geometry, one per event (a robot-robot contact
  // is an event of each robot, as in `collisions`).
  int collisions_robot = 0;
  for (const robots::CollisionEvent& event : exploration.fleet().collisions())
    collisions_robot += event.other_robot >= 0;
  // Safety-layer interventions per agent and over the fleet.
  nlohmann::json interventions_by_agent = nlohmann::json::object();
  int safety_stops = 0, yields = 0, reroutes = 0, rejoins = 0, fetches = 0;
  for (const auto& agent : agents) {
    const robots::AgentState& state = agent->state();
    interventions_by_agent[agent->name()] = {{"stops", state.safety_stops},
                                             {"yields", state.yields},
                                             {"reroutes", state.reroutes},
                                             {"rejoins", state.rejoins},
                                             {"fetches", state.fetches}};
    safety_stops += state.safety_stops;
    yields += state.yields;
    reroutes += state.reroutes;
    rejoins += state.rejoins;
    fetches += state.fetches;
  }
  nlohmann::json teams = nlohmann::json::object();
  for (std::size_t i = 0; i < metrics.teams.size(); ++i)
    teams[agents[i]->name()] = metrics.teams[i];
  nlohmann::json summary = {
      {"scene", scene.name},
      {"scene_file", run.scene_file},
      {"allocator", run.allocator},
      {"seed", run.seed},
      {"completed", metrics.completed},
      {"stop_reason", planner::toString(run.reason)},
      {"replan", config.exploration.replan == planner::ReplanPolicy::AllArrived ? "all_arrived"
                                                                                : "on_arrival"},
      {"constraints", config.planning.relaxed ? "relaxed" : "full"},
      {"pose_drift", run.pose_drift},
      {"max_sim_time_s", run.max_sim_time},
      {"sim_time_s", metrics.sim_time},
      {"iterations", metrics.iterations},
      {"coverage_F", metrics.quality.coverage_F},
      {"coverage_A", metrics.quality.coverage_A},
      {"map_error_F", metrics.quality.map_error_F},
      {"aerial_rms_m", metrics.quality.aerial_rms_m},
      {"aerial_points", metrics.quality.cloud_points},
      {"elevated_precision", metrics.quality.elevated_precision},
      {"elevated_recall", metrics.quality.elevated_recall},
      {"elevated_cells", metrics.quality.elevated_cells},
      {"elevated_full_height_cells", metrics.quality.elevated_full_height_cells},
      {"mav_pose_error_m",
       {{"mean", metrics.mav_pose_error_mean}, {"max", metrics.mav_pose_error_max}}},
      {"distance_m", distanceJson(metrics)},
      {"mean_distance_per_agent_m", metrics.mean_distance_per_agent},
      {"work_balance", metrics.work_balance},
      {"idle_time_s", idleJson(metrics)},
      {"collisions", metrics.collisions},
      {"collisions_static", metrics.collisions - collisions_robot},
      {"collisions_robot", collisions_robot},
      {"collisions_by_agent", collisions_by_agent},
      {"collision_events", collisionEventsJson(exploration, scene)},
      {"target_failures", targetFailuresJson(exploration)},
      {"safety_stops", safety_stops},
      {"yields", yields},
      {"reroutes", reroutes},
      {"rejoins", rejoins},
      {"fetches", fetches},
      {"interventions_by_agent", interventions_by_agent},
      {"role_transitions", metrics.role_transitions},
      {"t90_s", optionalValue(metrics.t90)},
      {"t99_s", optionalValue(metrics.t99)},
      {"distance_per_agent_at_90_m", optionalValue(metrics.distance_per_agent_at_90)},
      {"distance_per_agent_at_99_m", optionalValue(metrics.distance_per_agent_at_99)},
      {"overlap_ratio", metrics.overlap_ratio},
      {"ip_fallbacks", metrics.ip_fallbacks},
      {"constraint_violations", config.exploration.check_allocations
                                    ? nlohmann::json(metrics.violations)
                                    : nlohmann::json(nullptr)},
      {"unmapped_elevated_area_m2", metrics.unmapped_elevated_area},
      {"distributed", config.teams.distributed},
      {"partition_events", metrics.partition_events},
      {"merge_events", metrics.merge_events},
      {"teams", teams},
      {"team_events", teamEventsJson(exploration, metrics)},
      {"leftover", leftoverJson(metrics)},
      {"timing", timingJson(exploration, metrics, run.wall_seconds)}};
  // planner.aerial_source: camera: what the MAVs' cameras mapped.
  if (const planner::CameraAerialSource* source = exploration.cameraSource()) {
    const planner::CameraMappingTotals totals = source->totals();
    std::vector<double> scale_errors;
    for (double error : totals.scale_errors) scale_errors.push_back(std::abs(error));
    summary["camera_mapping"] = {
        {"frames", totals.frames},
        {"segments", totals.segments},
        {"placed_segments", totals.scale_errors.size()},
        {"keyframes", totals.keyframes},
        {"points", totals.points},
        {"scale_error_median", world::median(scale_errors)},
        {"placement_error_median_m", world::median(totals.placement_errors)}};
  }
  return summary;
}

void warnWorseMetisSplits(const planner::ExplorationMetrics& metrics) {
  for (const planner::TeamEvent& event : metrics.team_events) {
    if (!event.metis_worse) continue;
    const std::string metis = event.metis_cut < 0
                                  ? std::string("METIS left a team empty")
                                  : fmt::format("METIS's cut {} was worse", event.metis_cut);
    std::cerr << fmt::format(
        "ugvmav run: split at {:.1f} s: {}; kept the exhaustive optimum (cut {})\n", event.time,
        metis, event.cut);
  }
}

void writeSnapshotVideo(const std::vector<std::filesystem::path>& frames,
                        const std::filesystem::path& file) {
  // A snapshot as the video writer takes it: blue-green-red, at `size` when one is given.
  auto readFrame = [](const std::filesystem::path& path, cv::Size size) {
    std::vector<unsigned char> bytes;
    if (!world::readImageFile(path, bytes))
      throw std::runtime_error("cannot read the snapshot " + path.string());
    world::DecodedImage decoded;
    try {
      decoded = world::decodeImage(bytes);
    } catch (const world::ImageError& error) {
      throw std::runtime_error("snapshot " + path.string() + ": " + error.what());
    }
    cv::Mat image(decoded.height, decoded.width, CV_8UC3);
    const double scale = 255.0 / decoded.max_value;
    for (int row = 0; row < decoded.height; ++row) {
      for (int column = 0; column < decoded.width; ++column) {
        cv::Vec3b& pixel = image.at<cv::Vec3b>(row, column);
        for (int channel = 0; channel < 3; ++channel) {
          const int from = decoded.channels == 1 ? 0 : channel;
          pixel[2 - channel] = cv::saturate_cast<uchar>(decoded.at(column, row, from) * scale);
        }
      }
    }
    if (size.width > 0 && image.size() != size) cv::resize(image, image, size);
    return image;
  };
  // MJPG in AVI: OpenCV's own writer, no codec library needed. Every snapshot at the first one's
  // size.
  world::writeFileAtomicallyWith(file, [&](const std::filesystem::path& temporary) {
    const cv::Mat first = readFrame(frames.front(), cv::Size());
    VideoWriter writer(temporary, 4.0, first.cols, first.rows);
    writer.write(first.ptr<std::uint8_t>());
    for (std::size_t i = 1; i < frames.size(); ++i)
      writer.write(readFrame(frames[i], first.size()).ptr<std::uint8_t>());
    writer.close();
    return true;
  });
}

CameraRecorder::CameraRecorder(const LoadedScene& loaded, const world::RobotSpec& robot,
                               sensors::CameraKind kind, world::Renderer& renderer,
                               const planner::Exploration& exploration,
                               const std::filesystem::path& out, bool video, std::uint64_t seed)
    : loaded_(loaded),
      robot_(robot),
      kind_(kind),
      renderer_(renderer),
      exploration_(exploration),
      video_(video),
      camera_(kind, loaded.sensors.forRobot(robot.name).camera(kind)),
      marker_(loaded.sensors.forRobot(robot.name).marker),
      rng_(world::Rng::stream(seed, robot.name, "camera_" + sensors::toString(kind))) {
  writer_ = std::make_unique<CameraFrameWriter>(
      out / "camera", video ? out / "camera.avi" : std::filesystem::path(), camera_.params().rate);
  const auto& agents = exploration.fleet().agents();
  for (std::size_t i = 0; i < agents.size(); ++i)
    if (agents[i]->name() == robot.name) agent_ = static_cast<int>(i);
}

void CameraRecorder::afterStep() {
  const robots::Fleet& fleet = exploration_.fleet();
  const double now = fleet.time();
  const Eigen::Isometry3d X_WB = fleet.agents()[static_cast<std::size_t>(agent_)]->pose();
  const double exposure = camera_.params().exposure;
  if (camera_.params().motion_blur_samples > 1) {
    history_.emplace_back(now, X_WB);
    while (history_.size() > 2 && history_[1].first <= now - exposure) history_.pop_front();
  }
  const double rate = camera_.params().rate;
  if (now + 1e-9 < frames_ / rate) return;
  renderer_.setRobots(sensors::renderRobots(loaded_.scene, loaded_.sensors, fleet.robotBodies()));
  const Eigen::Isometry3d X_WC = sensors::cameraOpticalPose(kind_, X_WB, marker_);
  std::optional<Eigen::Isometry3d> start;
  if (!history_.empty())
    start = sensors::cameraOpticalPose(kind_, history_.front().second, marker_);
  camera_.capture(renderer_, X_WC, agent_, rng_, frame_, start ? &*start : nullptr);
  CameraFrameInfo info;
  info.index = frames_;
  info.stamp = now;
  info.robot = robot_.name;
  info.camera = kind_;
  info.X_WC = X_WC;
  info.device = renderer_.device().describe();
  writer_->write(frame_, camera_.intrinsics(), info);
  if (observer_) observer_(frame_, camera_.intrinsics(), info);
  ++frames_;
}

nlohmann::json CameraRecorder::finish() {
  writer_->finish();
  return {{"robot", robot_.name},
          {"camera", sensors::toString(kind_)},
          {"frames", frames_},
          {"rate_hz", camera_.params().rate},
          {"width", camera_.intrinsics().width},
          {"height", camera_.intrinsics().height},
          {"directory", "camera"},
          {"video", video_ && frames_ > 0},
          {"device", renderer_.device().describe()}};
}

}  // namespace ugvmav::tools
