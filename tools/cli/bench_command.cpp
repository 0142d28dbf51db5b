#include "tools/cli/bench_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "sensors/mounts.hpp"
#include "sensors/sonar.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/ros_command.hpp"
#include "world/numeric.hpp"

namespace ugvmav::tools {
namespace {

// The rays one sensor pass of the whole fleet casts, with the body each batch skips.
struct Batch {
  std::vector<world::Ray> rays;
  int own_body = -1;
};

std::vector<Batch> fleetWorkload(const LoadedScene& loaded) {
  std::vector<Batch> batches;
  world::Rng rng(1);  // only for the sensors' bias draws; the rays do not depend on it
  for (std::size_t i = 0; i < loaded.scene.robots.size(); ++i) {
    const world::RobotSpec& robot = loaded.scene.robots[i];
    const sensors::SensorSet& set = loaded.sensors.forRobot(robot.name);
    const Eigen::Isometry3d X_WB = startBodyPose(robot);
    if (robot.type == world::RobotType::Ugv) {
      batches.push_back(
          {sensors::Lrf(set.lrf, rng).rays(sensors::lrfPose(X_WB, set.lrf)), static_cast<int>(i)});
    } else {
      batches.push_back(
          {sensors::Sonar(set.sonar, rng).rays(sensors::sonarPose(X_WB)), static_cast<int>(i)});
      batches.push_back({sensors::DepthSensor(set.depth).rays(sensors::depthOpticalPose(X_WB)),
                         static_cast<int>(i)});
    }
  }
  return batches;
}

// Casts the workload over and over on `threads` threads for about `seconds`; Mrays/s.
double measure(const world::RayCaster& caster, const std::vector<Batch>& batches, int threads,
               double seconds) {
  std::atomic<bool> stop{false};
  std::vector<long long> counts(static_cast<std::size_t>(threads), 0);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] {
      std::vector<world::RayHit> hits;
      long long count = 0;
      while (!stop.load(std::memory_order_relaxed)) {
        for (const Batch& batch : batches) {
          caster.cast(batch.rays, hits, batch.own_body);
          count += static_cast<long long>(batch.rays.size());
        }
      }
      counts[static_cast<std::size_t>(t)] = count;
    });
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  stop = true;
  for (std::thread& worker : workers) worker.join();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  long long total = 0;
  for (const long long count : counts) total += count;
  return static_cast<double>(total) / elapsed / 1e6;
}

}  // namespace

int runBenchRays(const BenchRaysOptions& options) {
  if (!(options.seconds >= 0.1 && options.seconds <= 600.0)) {
    throw InputError(fmt::format("--seconds: must lie in [0.1, 600] ({})", options.seconds));
  }
  const LoadedScene loaded = loadScene(options.scene_file);
  const std::vector<Batch> batches = fleetWorkload(loaded);
  std::size_t rays_per_pass = 0;
  for (const Batch& batch : batches) rays_per_pass += batch.rays.size();
  std::vector<world::RobotBody> bodies;
  for (const world::RobotSpec& robot : loaded.scene.robots)
    bodies.push_back(robotBody(robot, startBodyPose(robot)));
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  std::vector<world::RayCasterBackend> backends = {world::RayCasterBackend::Bullet};
  if (world::embreeAvailable()) backends.push_back(world::RayCasterBackend::Embree);
  nlohmann::json result;
  result["scene"] = loaded.scene.name;
  result["rays_per_pass"] = rays_per_pass;
  result["cores"] = cores;
  // Rounds alternate between the backends so that a busy or throttled moment of the machine
  // hits both alike; each figure is the median of its rounds.
  constexpr int kRounds = 5;
  std::vector<std::unique_ptr<world::RayCaster>> casters;
  for (const world::RayCasterBackend backend : backends) {
    casters.push_back(world::makeRayCaster(backend, loaded.scene));
    casters.back()->setRobotBodies(bodies);
  }
  std::vector<std::vector<double>> one(backends.size()), all(backends.size());
  const double round_seconds = options.seconds / kRounds;
  for (int round = 0; round < kRounds; ++round) {
    for (std::size_t b = 0; b < backends.size(); ++b) {
      one[b].push_back(measure(*casters[b], batches, 1, round_seconds));
      all[b].push_back(measure(*casters[b], batches, cores, round_seconds));
    }
  }
  using world::median;
  for (std::size_t b = 0; b < backends.size(); ++b) {
    // What placing the robot bodies costs (done after every physics step): median of 200 calls.
    std::vector<double> update_us;
    for (int call = 0; call < 200; ++call) {
      const auto start = std::chrono::steady_clock::now();
      casters[b]->setRobotBodies(bodies);
      update_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
              .count());
    }
    result[world::toString(backends[b])] = {{"mrays_per_s_1core", median(one[b])},
                                            {"mrays_per_s_all", median(all[b])},
                                            {"robot_update_us", median(update_us)}};
  }
  if (world::embreeAvailable()) {
    result["ratio_embree_over_bullet_1core"] = result["embree"]["mrays_per_s_1core"].get<double>() /
                                               result["bullet"]["mrays_per_s_1core"].get<double>();
  }
  if (options.json) {
    std::cout << result.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << fmt::format(
      "bench rays: {} ({} rays per fleet pass: LRF, sonar, depth of all robots); medians of 5 "
      "alternating "
      "rounds, {} s per backend and thread count\n",
      loaded.scene.name, rays_per_pass, options.seconds);
  for (const world::RayCasterBackend backend : backends) {
    const auto& entry = result[world::toString(backend)];
    std::cout << fmt::format(
        "  {:7} {:8.3f} Mrays/s on 1 core   {:8.3f} Mrays/s on {} cores   robot update {:.0f} us\n",
        world::toString(backend), entry["mrays_per_s_1core"].get<double>(),
        entry["mrays_per_s_all"].get<double>(), cores, entry["robot_update_us"].get<double>());
  }
  if (result.contains("ratio_embree_over_bullet_1core")) {
    std::cout << fmt::format("  embree / bullet on 1 core: {:.1f}x\n",
                             result["ratio_embree_over_bullet_1core"].get<double>());
  }
  return kExitOk;
}

void registerBench(CLI::App& app, Commands& commands) {
  CLI::App* bench = app.add_subcommand(
      "bench", "Benchmarks that print ratios against a baseline of the same run");
  bench->require_subcommand(1);

  auto rays = std::make_shared<BenchRaysOptions>();
  rays->scene_file = UGVMAV_DEFAULT_BENCH_SCENE;
  CLI::App* bench_rays =
      bench->add_subcommand("rays", "Ray-casting throughput of each backend on a scene's sensors");
  bench_rays->add_option("scene", rays->scene_file, "Scene file (YAML)")->capture_default_str();
  bench_rays->add_option("--seconds", rays->seconds, "Seconds per backend and thread count")
      ->capture_default_str();
  bench_rays->add_flag("--json", rays->json, "Print the figures as JSON");
  commands.push_back({bench_rays, [rays] { return runBenchRays(*rays); }});

  const std::vector<std::string> offices = {UGVMAV_SCENE_DIR "/office_1.yaml",
                                            UGVMAV_SCENE_DIR "/office_2.yaml",
                                            UGVMAV_SCENE_DIR "/office_3.yaml"};
  auto mapping = std::make_shared<BenchMappingOptions>();
  mapping->scene_files = offices;
  CLI::App* bench_mapping = bench->add_subcommand(
      "mapping", "Grid update, frontier extraction and cloud processing times per scene");
  bench_mapping->add_option("scenes", mapping->scene_files, "Scene files (YAML)")
      ->capture_default_str();
  bench_mapping
      ->add_option("--iterations", mapping->iterations, "Planning iterations timed per scene")
      ->capture_default_str();
  bench_mapping->add_flag("--json", mapping->json, "Print the figures as JSON");
  bench_mapping->add_flag("!--no-synthetic", mapping->synthetic,
                          "Leave out the generated 40 m x 40 m office");
  commands.push_back({bench_mapping, [mapping] { return runBenchMapping(*mapping); }});

  auto run = std::make_shared<BenchRunOptions>();
  run->scene_files = offices;
  CLI::App* bench_run = bench->add_subcommand(
      "run", "Real-time factor of whole explorations of each scene, on one core and all cores");
  bench_run->add_option("scenes", run->scene_files,
                        "Scene files (default: the shipped office scenes)");
  bench_run->add_option("--max-sim-time", run->max_sim_time, "Simulated seconds per run at most")
      ->capture_default_str();
  bench_run->add_flag("--json", run->json, "Print the figures as JSON");
  commands.push_back({bench_run, [run] { return runBenchRun(*run); }});

  auto allocate = std::make_shared<BenchAllocateOptions>();
  allocate->scene_files = offices;
  CLI::App* bench_allocate = bench->add_subcommand(
      "allocate", "IP and greedy allocation times and objectives; distance-field times");
  bench_allocate
      ->add_option("scenes", allocate->scene_files, "Scene files for recorded instances (YAML)")
      ->capture_default_str();
  bench_allocate->add_option("--instances", allocate->instances, "Random instances per size")
      ->capture_default_str();
  bench_allocate->add_flag("--json", allocate->json, "Print the figures as JSON");
  commands.push_back({bench_allocate, [allocate] { return runBenchAllocate(*allocate); }});

  auto render = std::make_shared<BenchRenderOptions>();
  render->scene_files = {UGVMAV_SCENE_DIR "/office_1.yaml", UGVMAV_SCENE_DIR "/office_2.yaml",
                         UGVMAV_SCENE_DIR "/office_3.yaml",
                         UGVMAV_SCENE_DIR "/eb_room_with_corner.yaml"};
  CLI::App* bench_render = bench->add_subcommand(
      "render", "Camera frames per second (render + read-back) per scene, against 200 boxes");
  bench_render->add_option("scenes", render->scene_files, "Scene files (YAML)")
      ->capture_default_str();
  bench_render->add_option("--seconds", render->seconds, "Seconds per camera")
      ->capture_default_str();
  bench_render->add_option("--egl-device", render->egl_device,
                           "EGL device index (default: UGVMAV_EGL_DEVICE, else the first GPU, "
                           "else Mesa llvmpipe)");
  bench_render->add_flag("--json", render->json, "Print the figures as JSON");
  commands.push_back({bench_render, [render] { return runBenchRender(*render); }});

  auto study = std::make_shared<BenchStudyOptions>();
  study->scene_file = UGVMAV_SCENE_DIR "/office_1.yaml";
  CLI::App* bench_study = bench->add_subcommand(
      "study", "Speed-up of the study pool: a fixed small study on 1 worker vs all workers");
  bench_study->add_option("scene", study->scene_file, "Scene file (YAML)")->capture_default_str();
  CLI::Option* study_sim_time =
      bench_study->add_option("--max-sim-time", study->max_sim_time, "Simulated seconds per run")
          ->capture_default_str();
  bench_study->add_option("--workers", study->workers,
                          "Workers of the parallel pool (default: all cores)");
  bench_study->add_flag("--keep", study->keep, "Keep the temporary study folders");
  // The plan's own max_sim_time holds for its samples.
  bench_study
      ->add_option("--protocol", study->protocol,
                   "Project this study plan's wall time from one sample run per cell")
      ->excludes(study_sim_time);
  bench_study->add_flag("--all-arms", study->all_arms,
                        "With --protocol: a sample per arm too (default: the first arm's)");
  bench_study->add_flag("--json", study->json, "Print the figures as JSON");
  commands.push_back({bench_study, [study] { return runBenchStudy(*study); }});

  auto startup = std::make_shared<BenchStartupOptions>();
  startup->scene_file = UGVMAV_SCENE_DIR "/office_1.yaml";
  CLI::App* bench_startup = bench->add_subcommand(
      "startup", "Start-up time of --help, check and a run, against starting /bin/true");
  bench_startup->add_option("scene", startup->scene_file, "Scene file (YAML)")
      ->capture_default_str();
  bench_startup->add_option("--repeats", startup->repeats, "Starts of each command")
      ->capture_default_str();
  bench_startup->add_flag("--json", startup->json, "Print the figures as JSON");
  commands.push_back({bench_startup, [startup] { return runBenchStartup(*startup); }});
  registerBenchRos(bench, commands);
}

}  // namespace ugvmav::tools
