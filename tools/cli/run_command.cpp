#include "tools/cli/run_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <deque>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "planner/exploration.hpp"
#include "sensors/camera.hpp"
#include "tools/cli/camera_output.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/instance_json.hpp"
#include "tools/cli/map_command.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::tools {
namespace {

// Set by SIGINT / SIGTERM: the run stops at the next physics step and writes its outputs.
volatile std::sig_atomic_t g_stop_requested = 0;

void requestStop(int) { g_stop_requested = 1; }

// Installs requestStop for SIGINT and SIGTERM; puts the previous handlers back when it goes.
struct SignalGuard {
  using Handler = void (*)(int);
  Handler previous_interrupt = std::signal(SIGINT, requestStop);
  Handler previous_terminate = std::signal(SIGTERM, requestStop);
  SignalGuard() = default;
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
  ~SignalGuard() {
    std::signal(SIGINT, previous_interrupt == SIG_ERR ? SIG_DFL : previous_interrupt);
    std::signal(SIGTERM, previous_terminate == SIG_ERR ? SIG_DFL : previous_terminate);
  }
};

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

std::string snapshotPng(const planner::Exploration& exploration,
                        const planner::FrontierSet& frontiers,
                        const planner::AllocationInstance& instance,
                        const planner::Allocation& allocation, bool distributed) {
  std::vector<PictureRobot> robots;
  for (const auto& agent : exploration.fleet().agents()) {
    const Eigen::Isometry3d pose = agent->pose();
    robots.push_back(PictureRobot{
        pose.translation().head<2>(), std::atan2(pose.linear()(1, 0), pose.linear()(0, 0)),
        agent->mav != nullptr, agent->mav && agent->role == robots::MavRole::Active});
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

// Every agent's team as "name:id name:id ...".
std::string teamsField(const planner::Exploration& exploration, const std::vector<int>& teams) {
  std::string field;
  const auto& agents = exploration.fleet().agents();
  for (std::size_t i = 0; i < teams.size() && i < agents.size(); ++i)
    field += fmt::format("{}{}:{}", i ? " " : "", agents[i]->name, teams[i]);
  return field;
}

std::string iterationsCsv(const planner::Exploration& exploration) {
  const std::vector<planner::IterationRecord>& records = exploration.iterations();
  std::string csv =
      "iteration,sim_time_s,ugv_candidates,passive_mav_candidates,mav_candidates,unreachable,"
      "viewpoints,agents,sent,joins,status,objective,nodes,violations,coverage_F,coverage_A,"
      "map_error_F,distance_total_m,collisions,role_transitions,ip_fallbacks,mav_pose_error_m,"
      "mapping_ms,frontiers_ms,distances_ms,visibility_ms,allocation_ms,partitioning_ms,frontiers_"
      "ugv_ms,frontiers_cloud_ms,"
      "frontiers_aerial_ms,team,ugv_spread_m,partition_events,merge_events,teams\n";
  for (const planner::IterationRecord& r : records) {
    csv += fmt::format(
        "{},{:.3f},{},{},{},{},{},{},{},{},{},{:.6g},{},{},{:.5f},{:.5f},{:.5f},{:.3f},{},{},{},"
        "{:.4f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{},{:.3f},{},{},"
        "{}\n",
        r.index, r.sim_time, r.ugv_candidates, r.passive_mav_candidates, r.mav_candidates,
        r.unreachable, r.viewpoints, r.agents, r.sent, r.joins, r.status, r.objective, r.nodes,
        r.violations, r.coverage_F, r.coverage_A, r.map_error_F, r.distance_total, r.collisions,
        r.role_transitions, r.ip_fallbacks, r.mav_pose_error, r.times.mapping, r.times.frontiers,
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
    const bool mav = agents[static_cast<std::size_t>(s.agent)]->mav != nullptr;
    csv += fmt::format("{:.3f},{},{:.4f},{:.4f},{:.4f},{:.4f},{},", s.time,
                       agents[static_cast<std::size_t>(s.agent)]->name, s.position.x(),
                       s.position.y(), s.position.z(), s.yaw, s.role);
    csv +=
        mav ? fmt::format("{:.4f},{:.4f},{:.4f},", s.estimate.x(), s.estimate.y(), s.estimate.z())
            : std::string(",,,");
    csv += fmt::format("{}\n", s.team);
  }
  return csv;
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

}  // namespace

int runRun(const RunOptions& options) {
  if (options.allocator != "ip" && options.allocator != "greedy")
    throw InputError("--allocator: must be ip or greedy (" + options.allocator + ")");
  if (!std::isfinite(options.max_sim_time) || options.max_sim_time <= 0.0 ||
      options.max_sim_time > 1e6)
    throw InputError(
        fmt::format("--max-sim-time: must lie in (0, 1e6] s ({})", options.max_sim_time));
  if (options.snapshots < 0 || options.snapshots > 1000000)
    throw InputError(fmt::format("--snapshots: must be 0 (none) or a number of iterations ({})",
                                 options.snapshots));
  const world::RayCasterBackend backend = rayCasterBackend(options.raycaster);
  // From here on SIGINT / SIGTERM end the run with its outputs written (a signal before the
  // loop starts ends it at once), until summary.json is written.
  g_stop_requested = 0;
  const SignalGuard guard;
  LoadedScene loaded = loadScene(options.scene_file, options.set);
  const robots::FleetParams& fleet_params = loaded.fleet;
  if (options.seed) loaded.scene.seed = *options.seed;
  const std::uint64_t seed = loaded.scene.seed;
  const std::filesystem::path out =
      options.out.empty() ? std::filesystem::path("out") /
                                fmt::format("{}-{}-{}", loaded.scene.name, options.allocator, seed)
                          : std::filesystem::path(options.out);
  checkOutputDirectory(out);
  // --record-camera NAME[:camera]: checked, and the renderer opened, before anything is written.
  const world::RobotSpec* camera_robot = nullptr;
  sensors::CameraKind camera_kind = sensors::CameraKind::Front;
  std::unique_ptr<world::Renderer> renderer;
  if (!options.record_camera.empty()) {
    const std::size_t colon = options.record_camera.find(':');
    const std::string name = options.record_camera.substr(0, colon);
    camera_robot = loaded.scene.findRobot(name);
    if (camera_robot == nullptr)
      throw InputError("--record-camera: '" + name + "' is not a robot of " + options.scene_file);
    const bool ugv = camera_robot->type == world::RobotType::Ugv;
    camera_kind = ugv ? sensors::CameraKind::Kinect : sensors::CameraKind::Front;
    if (colon != std::string::npos) {
      const std::string camera_name = options.record_camera.substr(colon + 1);
      const auto parsed = sensors::parseCameraKind(camera_name);
      if (!parsed)
        throw InputError("--record-camera: the camera must be front, down or kinect (" +
                         camera_name + ")");
      camera_kind = *parsed;
    }
    if ((camera_kind == sensors::CameraKind::Kinect) != ugv) {
      throw InputError(fmt::format(
          "--record-camera: {} is a {} and has no {} camera (MAVs carry front and down, UGVs "
          "kinect)",
          name, world::toString(camera_robot->type), sensors::toString(camera_kind)));
    }
    renderer = openRenderer(loaded.scene, options.egl_device, "ugvmav run", options.quiet);
  } else if (options.egl_device != -1) {
    throw InputError("--egl-device: only used with --record-camera");
  }
  planner::PlannerConfig config = loaded.planner;
  const bool distributed = config.teams.distributed;
  config.exploration.allocator =
      options.allocator == "ip" ? planner::AllocatorKind::Ip : planner::AllocatorKind::Greedy;
  config.exploration.max_sim_time = options.max_sim_time;

  const auto wall_start = std::chrono::steady_clock::now();
  // A setting that only the fleet or the loop can check (a sensor rate that does not divide the
  // physics rate) is bad input too.
  std::unique_ptr<planner::Exploration> built;
  try {
    built = std::make_unique<planner::Exploration>(loaded.scene, loaded.sensors, config,
                                                   fleet_params, backend);
  } catch (const std::invalid_argument& invalid) {
    throw InputError(options.scene_file + ": " + invalid.what());
  }
  planner::Exploration& exploration = *built;
  std::filesystem::create_directories(out);
  const std::filesystem::path snapshots = out / "snapshots", instances = out / "instances";
  if (options.snapshots > 0 || options.video) std::filesystem::create_directories(snapshots);
  if (options.dump_instances) std::filesystem::create_directories(instances);
  std::vector<std::filesystem::path> frames;
  const int every = options.snapshots > 0 ? options.snapshots : 1;
  exploration.onIteration([&](const planner::IterationRecord& record,
                              const planner::AllocationInstance& instance,
                              const planner::Allocation& allocation,
                              const planner::FrontierSet& frontiers) {
    const std::string number = fmt::format("{:04d}", record.index);
    if ((options.snapshots > 0 || options.video) && record.index % every == 0) {
      const std::filesystem::path frame = snapshots / (number + ".png");
      world::writeFileAtomically(
          frame, snapshotPng(exploration, frontiers, instance, allocation, distributed));
      frames.push_back(frame);
    }
    if (options.dump_instances && !instance.targets.empty()) {
      world::writeFileAtomically(instances / (number + ".json"),
                                 instanceJson(instance).dump(2) + "\n");
      planner::solveIp(instance, config.ip, (instances / (number + ".lp")).string());
      nlohmann::json solution = allocationJson(instance, allocation);
      solution["objective"] = planner::objective(instance, allocation);
      solution["status"] = allocation.status;
      world::writeFileAtomically(instances / (number + ".solution.json"), solution.dump(2) + "\n");
    }
  });

  // The camera recorder: after each physics step that reaches the next frame time, render the
  // robot's camera from its true pose with every robot where it is now.
  int camera_frames = 0;
  std::function<void()> after_step;
  std::optional<sensors::Camera> camera;
  world::RenderedFrame camera_frame;
  std::deque<std::pair<double, Eigen::Isometry3d>> camera_history;
  std::unique_ptr<CameraFrameWriter> camera_writer;
  int camera_agent = -1;
  world::Rng camera_rng(0);
  if (camera_robot != nullptr) {
    const sensors::SensorSet& set = loaded.sensors.forRobot(camera_robot->name);
    camera.emplace(camera_kind, set.camera(camera_kind));
    camera_writer = std::make_unique<CameraFrameWriter>(
        out / "camera", options.video ? out / "camera.avi" : std::filesystem::path(),
        camera->params().rate);
    camera_rng =
        world::Rng::stream(seed, camera_robot->name, "camera_" + sensors::toString(camera_kind));
    const auto& agents = exploration.fleet().agents();
    for (std::size_t i = 0; i < agents.size(); ++i)
      if (agents[i]->name == camera_robot->name) camera_agent = static_cast<int>(i);
    after_step = [&, marker = set.marker] {
      const robots::Fleet& fleet = exploration.fleet();
      const double now = fleet.time();
      const Eigen::Isometry3d X_WB = fleet.agents()[static_cast<std::size_t>(camera_agent)]->pose();
      const double exposure = camera->params().exposure;
      if (camera->params().motion_blur_samples > 1) {
        camera_history.emplace_back(now, X_WB);
        while (camera_history.size() > 2 && camera_history[1].first <= now - exposure)
          camera_history.pop_front();
      }
      const double rate = camera->params().rate;
      if (now + 1e-9 < camera_frames / rate) return;
      renderer->setRobots(renderRobots(loaded.scene, loaded.sensors, fleet.robotBodies()));
      const Eigen::Isometry3d X_WC = sensors::cameraOpticalPose(camera_kind, X_WB, marker);
      std::optional<Eigen::Isometry3d> start;
      if (!camera_history.empty())
        start = sensors::cameraOpticalPose(camera_kind, camera_history.front().second, marker);
      camera->capture(*renderer, X_WC, camera_agent, camera_rng, camera_frame,
                      start ? &*start : nullptr);
      CameraFrameInfo info;
      info.index = camera_frames;
      info.stamp = now;
      info.robot = camera_robot->name;
      info.camera = camera_kind;
      info.X_WC = X_WC;
      info.device = renderer->device().describe();
      camera_writer->write(camera_frame, camera->intrinsics(), info);
      ++camera_frames;
    };
  }

  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  double last_log = 0.0;
  auto progress = [&] {
    if (options.quiet) return;
    const double sim = exploration.simTime();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    const int iteration = static_cast<int>(exploration.iterations().size());
    const double coverage = exploration.coverageF();
    if (terminal) {
      std::cerr << fmt::format(
                       "\r{:7.1f} s sim  {:6.1f}x real time  coverage F {:5.1f} %  "
                       "iteration {}   ",
                       sim, wall > 0 ? sim / wall : 0.0, 100.0 * coverage, iteration)
                << std::flush;
    } else if (sim - last_log >= 60.0 - 1e-9) {
      last_log = sim;
      std::cerr << fmt::format(
          "ugvmav run: {:.0f} s sim, {:.1f}x real time, coverage F {:.1f} %, "
          "iteration {}\n",
          sim, wall > 0 ? sim / wall : 0.0, 100.0 * coverage, iteration);
    }
  };
  const planner::StopReason reason =
      exploration.run([] { return g_stop_requested != 0; }, progress, after_step);
  if (terminal && !options.quiet) std::cerr << "\n";
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  planner::ExplorationMetrics metrics = exploration.metrics();
  const planner::FrontierSet& last = exploration.lastFrontiers();
  nlohmann::json distance = nlohmann::json::object();
  for (const auto& [name, metres] : metrics.distance) distance[name] = metres;
  distance["total"] = metrics.distance_total;
  nlohmann::json collisions_by_agent = nlohmann::json::object();
  for (const auto& agent : exploration.fleet().agents()) {
    collisions_by_agent[agent->name] = agent->collisions;
  }
  nlohmann::json collision_events = nlohmann::json::array();
  const auto& fleet_agents = exploration.fleet().agents();
  const std::vector<world::Solid> solids = world::sceneSolids(loaded.scene);
  for (const robots::CollisionEvent& event : exploration.fleet().collisions()) {
    const robots::Agent& agent = *fleet_agents[static_cast<std::size_t>(event.robot)];
    collision_events.push_back(
        {{"t", event.time},
         {"agent", agent.name},
         {"with", event.other_robot >= 0
                      ? fleet_agents[static_cast<std::size_t>(event.other_robot)]->name
                      : solidName(loaded.scene, solids, event.solid)}});
  }
  nlohmann::json failures = nlohmann::json::array();
  for (const planner::TargetFailure& failure : exploration.failures()) {
    failures.push_back({{"t", failure.time},
                        {"agent", fleet_agents[static_cast<std::size_t>(failure.agent)]->name},
                        {"kind", planner::toString(failure.target.kind)},
                        {"x", failure.target.position.x()},
                        {"y", failure.target.position.y()},
                        {"reason", failure.reason}});
  }
  nlohmann::json leftover = nlohmann::json::array();
  for (const planner::LeftoverTarget& target : metrics.leftover) {
    leftover.push_back({{"kind", planner::toString(target.kind)},
                        {"x", target.position.x()},
                        {"y", target.position.y()},
                        {"gain_m2", target.gain},
                        {"reason", target.reason}});
  }
  nlohmann::json teams = nlohmann::json::object();
  for (std::size_t i = 0; i < metrics.teams.size(); ++i)
    teams[fleet_agents[i]->name] = metrics.teams[i];
  nlohmann::json team_events = nlohmann::json::array();
  for (const planner::TeamEvent& event : metrics.team_events) {
    nlohmann::json members = nlohmann::json::array();
    for (const std::vector<int>& team : event.members) {
      nlohmann::json names = nlohmann::json::array();
      for (const int i : team) names.push_back(fleet_agents[static_cast<std::size_t>(i)]->name);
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
    if (event.metis_worse && !options.quiet) {
      const std::string metis = event.metis_cut < 0
                                    ? std::string("METIS left a team empty")
                                    : fmt::format("METIS's cut {} was worse", event.metis_cut);
      std::cerr << fmt::format(
          "ugvmav run: split at {:.1f} s: {}; kept the exhaustive optimum (cut {})\n", event.time,
          metis, event.cut);
    }
  }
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
  nlohmann::json summary = {
      {"scene", loaded.scene.name},
      {"scene_file", options.scene_file},
      {"allocator", options.allocator},
      {"seed", seed},
      {"completed", metrics.completed},
      {"stop_reason", planner::toString(reason)},
      {"replan", config.exploration.replan == planner::ReplanPolicy::AllArrived ? "all_arrived"
                                                                                : "on_arrival"},
      {"constraints", config.planning.relaxed ? "relaxed" : "full"},
      {"pose_drift", fleet_params.drift.enabled},
      {"max_sim_time_s", options.max_sim_time},
      {"sim_time_s", metrics.sim_time},
      {"iterations", metrics.iterations},
      {"coverage_F", metrics.quality.coverage_F},
      {"coverage_A", metrics.quality.coverage_A},
      {"map_error_F", metrics.quality.map_error_F},
      {"aerial_rms_m", metrics.quality.aerial_rms_m},
      {"aerial_points", metrics.quality.cloud_points},
      {"mav_pose_error_m",
       {{"mean", metrics.mav_pose_error_mean}, {"max", metrics.mav_pose_error_max}}},
      {"distance_m", distance},
      {"mean_distance_per_agent_m", metrics.mean_distance_per_agent},
      {"collisions", metrics.collisions},
      {"collisions_by_agent", collisions_by_agent},
      {"collision_events", collision_events},
      {"target_failures", failures},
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
      {"team_events", team_events},
      {"leftover", leftover},
      {"timing",
       {{"iteration_ms",
         {{"mapping", spread(parts[0])},
          {"frontiers", spread(parts[1])},
          {"distances", spread(parts[2])},
          {"visibility", spread(parts[3])},
          {"allocation", spread(parts[4])},
          {"partitioning", spread(parts[5])},
          {"total", spread(parts[6])}}},
        {"wall_s", wall_seconds},
        {"real_time_factor", wall_seconds > 0 ? metrics.sim_time / wall_seconds : 0.0}}}};

  exploration.map().grid().writeMapServer(out / "map");
  exploration.map().aerial().writePcd(out / "aerial.pcd");
  world::writeFileAtomically(out / "iterations.csv", iterationsCsv(exploration));
  world::writeFileAtomically(out / "trajectories.csv", trajectoriesCsv(exploration));
  world::writeFileAtomically(
      out / "final.png",
      snapshotPng(exploration, last, planner::AllocationInstance{}, {}, distributed));
  if (options.video && !frames.empty()) {
    // MJPG in AVI: OpenCV's own writer, no codec library needed.
    const std::filesystem::path temporary = out / ".video.partial.avi";
    const cv::Mat first = cv::imread(frames.front().string());
    cv::VideoWriter writer(temporary.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 4.0,
                           first.size());
    if (!writer.isOpened())
      throw std::runtime_error("cannot write the video " + temporary.string());
    for (const std::filesystem::path& frame : frames) {
      cv::Mat image = cv::imread(frame.string());
      if (image.size() != first.size()) cv::resize(image, image, first.size());
      writer.write(image);
    }
    writer.release();
    std::filesystem::rename(temporary, out / "video.avi");
  }
  if (camera_robot != nullptr) {
    camera_writer->finish();
    summary["camera_recording"] = {{"robot", camera_robot->name},
                                   {"camera", sensors::toString(camera_kind)},
                                   {"frames", camera_frames},
                                   {"rate_hz", camera->params().rate},
                                   {"width", camera->intrinsics().width},
                                   {"height", camera->intrinsics().height},
                                   {"directory", "camera"},
                                   {"video", options.video && camera_frames > 0},
                                   {"device", renderer->device().describe()}};
  }
  world::writeFileAtomically(out / "summary.json", summary.dump(2) + "\n");
  if (!options.quiet) {
    std::cout << fmt::format(
        "{} {}: {} after {:.1f} s sim ({} iterations, {:.1f} s wall, {:.0f}x real time); coverage "
        "F {:.1f} %, A {:.1f} %; distance {:.1f} m; wrote {}\n",
        loaded.scene.name, options.allocator, planner::toString(reason), metrics.sim_time,
        metrics.iterations, wall_seconds, wall_seconds > 0 ? metrics.sim_time / wall_seconds : 0.0,
        100.0 * metrics.quality.coverage_F, 100.0 * metrics.quality.coverage_A,
        metrics.distance_total, out.string());
  }
  return kExitOk;
}

}  // namespace ugvmav::tools
