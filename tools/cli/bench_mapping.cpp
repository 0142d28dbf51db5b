// `ugvmav bench mapping`: grid update, frontier extraction and cloud processing times.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "planner/mapping.hpp"
#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "tools/cli/bench_command.hpp"
#include "tools/cli/bench_workloads.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/map_command.hpp"
#include "world/numeric.hpp"

namespace ugvmav::tools {
namespace {

using Clock = world::WallClock;
using world::median;
using world::millisecondsSince;

struct SceneFigures {
  std::string scene;
  int width = 0, height = 0;
  double scan_ms = 0.0, sonar_ms = 0.0, depth_ms = 0.0;  // per reading or frame
  double sweep_ms = 0.0;                                 // one scan of every UGV
  double baseline_ms = 0.0, baseline_ugv_ms = 0.0, baseline_detection_ms = 0.0;  // all afresh
  double frontiers_ms = 0.0, ugv_ms = 0.0, aerial_ms = 0.0, cloud_ms = 0.0, detection_ms = 0.0;
  std::size_t candidates = 0, cloud_points = 0;
  double gain_hit_rate = 0.0;
};

// Mid-exploration workload: the nearer 40 % of 200 scan poses are mapped by every sensor
// (LRF; sonar and active depth at flight altitude), then `iterations` planning iterations each
// follow one sweep: one LRF scan from each of the UGVs at the next poses and one depth frame from
// a MAV there. Two maps are fed the same data: the baseline one does all the frontier work
// afresh every iteration, the other incrementally (TeamMap::setIncremental).
SceneFigures benchScene(const LoadedScene& loaded, int iterations) {
  SceneFigures figures;
  figures.scene = loaded.scene.name;
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), loaded.scene);
  const planner::MappingParams params = mappingParams(loaded);
  planner::TeamMap map(loaded.scene, params, world::Rng(1));
  planner::TeamMap baseline(loaded.scene, params, world::Rng(1));
  baseline.setIncremental(false);
  figures.width = map.grid().width();
  figures.height = map.grid().height();
  const sensors::SensorSet& set = loaded.sensors.defaults;
  world::Rng rng(3);
  const sensors::Lrf lrf(set.lrf, rng);
  const sensors::Sonar sonar(set.sonar, rng);
  const sensors::DepthSensor depth(set.depth);
  const std::vector<Eigen::Vector3d> poses = scanPoses(loaded, 200);
  const std::size_t mapped = std::max<std::size_t>(1, poses.size() * 2 / 5);
  std::vector<double> scan_ms, sonar_ms, depth_ms;
  auto scanAt = [&](const Eigen::Vector3d& pose, planner::TeamMap& target, bool timed,
                    const sensors::LaserScan* reuse) {
    const Eigen::Isometry3d X_WS =
        sensors::lrfPose(sensors::planarPose(pose.x(), pose.y(), 0.0, pose.z()), set.lrf);
    const sensors::LaserScan scan = reuse ? *reuse : lrf.measure(*caster, X_WS, -1, rng);
    const auto start = Clock::now();
    target.addScan(scan, X_WS);
    if (timed) scan_ms.push_back(millisecondsSince(start));
    return scan;
  };
  for (std::size_t i = 0; i < mapped; ++i) {
    const Eigen::Vector3d& pose = poses[i];
    const sensors::LaserScan scan = scanAt(pose, map, true, nullptr);
    scanAt(pose, baseline, false, &scan);
    const Eigen::Isometry3d X_WB = sensors::planarPose(pose.x(), pose.y(), 1.5, pose.z());
    const sensors::SonarReading reading = sonar.measure(*caster, X_WB, -1, rng);
    auto start = Clock::now();
    map.addSonar(reading, set.sonar, pose.head<2>());
    sonar_ms.push_back(millisecondsSince(start));
    baseline.addSonar(reading, set.sonar, pose.head<2>());
    const Eigen::Isometry3d X_WC = sensors::depthOpticalPose(X_WB);
    const sensors::DepthCloud cloud = depth.measure(*caster, X_WC, -1, rng);
    start = Clock::now();
    map.addActiveDepth(cloud, X_WC);
    depth_ms.push_back(millisecondsSince(start));
    baseline.addActiveDepth(cloud, X_WC);
  }
  std::size_t ugv_count = 0;
  for (const world::RobotSpec& robot : loaded.scene.robots)
    ugv_count += robot.type == world::RobotType::Ugv;
  ugv_count = std::max<std::size_t>(1, ugv_count);
  std::vector<Eigen::Vector2d> ugvs, mavs;
  for (std::size_t k = 0; k < ugv_count; ++k) {
    ugvs.push_back(poses[mapped - 1 - k % mapped].head<2>());
    mavs.push_back(ugvs.back());
  }
  // One warm-up iteration fills the gain cache, as the iterations before would have.
  map.frontiers(ugvs, mavs);
  std::vector<double> baseline_ugv_ms, baseline_detection_ms;
  std::vector<double> sweep_ms, baseline_ms, frontier_ms, ugv_ms, aerial_ms, cloud_ms, detection_ms;
  std::size_t next = mapped;
  for (int k = 0; k < iterations; ++k) {
    double sweep = 0.0;
    for (std::size_t u = 0; u < ugv_count; ++u) {
      const Eigen::Vector3d& pose = poses[next++ % poses.size()];
      const Eigen::Isometry3d X_WS =
          sensors::lrfPose(sensors::planarPose(pose.x(), pose.y(), 0.0, pose.z()), set.lrf);
      const sensors::LaserScan scan = lrf.measure(*caster, X_WS, -1, rng);
      const auto start = Clock::now();
      map.addScan(scan, X_WS);
      sweep += millisecondsSince(start);
      baseline.addScan(scan, X_WS);
      ugvs[u] = mavs[u] = pose.head<2>();
      // The active MAVs map too: one depth frame each.
      const Eigen::Isometry3d X_WC =
          sensors::depthOpticalPose(sensors::planarPose(pose.x(), pose.y(), 1.5, pose.z()));
      const sensors::DepthCloud cloud = depth.measure(*caster, X_WC, -1, rng);
      map.addActiveDepth(cloud, X_WC);
      baseline.addActiveDepth(cloud, X_WC);
    }
    sweep_ms.push_back(sweep);
    auto start = Clock::now();
    const planner::FrontierSet reference = baseline.frontiers(ugvs, mavs);
    baseline_ms.push_back(millisecondsSince(start));
    baseline_ugv_ms.push_back(reference.ugv_ms);
    baseline_detection_ms.push_back(reference.ugv_detection_ms);
    start = Clock::now();
    const planner::FrontierSet found = map.frontiers(ugvs, mavs);
    frontier_ms.push_back(millisecondsSince(start));
    ugv_ms.push_back(found.ugv_ms);
    detection_ms.push_back(found.ugv_detection_ms);
    aerial_ms.push_back(found.aerial_ms);
    cloud_ms.push_back(found.cloud_ms);
    figures.candidates = found.all().size();
    const auto expected = reference.all(), got = found.all();
    bool same = expected.size() == got.size();
    for (std::size_t c = 0; same && c < got.size(); ++c) {
      same = expected[c].kind == got[c].kind && expected[c].position == got[c].position &&
             expected[c].yaw == got[c].yaw && expected[c].gain == got[c].gain;
    }
    if (!same)
      throw std::runtime_error("bench mapping: incremental frontiers differ from the baseline");
  }
  figures.scan_ms = median(scan_ms);
  figures.sonar_ms = median(sonar_ms);
  figures.depth_ms = median(depth_ms);
  figures.sweep_ms = median(sweep_ms);
  figures.baseline_ms = median(baseline_ms);
  figures.baseline_ugv_ms = median(baseline_ugv_ms);
  figures.baseline_detection_ms = median(baseline_detection_ms);
  figures.frontiers_ms = median(frontier_ms);
  figures.ugv_ms = median(ugv_ms);
  figures.detection_ms = median(detection_ms);
  figures.aerial_ms = median(aerial_ms);
  figures.cloud_ms = median(cloud_ms);
  figures.cloud_points = map.aerial().points().size();
  return figures;
}

}  // namespace

int runBenchMapping(const BenchMappingOptions& options) {
  if (options.iterations < 1 || options.iterations > 10000)
    throw InputError(fmt::format("--iterations: must lie in [1, 10000] ({})", options.iterations));
  std::vector<LoadedScene> scenes;
  for (const std::string& file : options.scene_files) scenes.push_back(loadScene(file));
  if (options.synthetic) scenes.push_back(syntheticOffice());
  nlohmann::json result = nlohmann::json::array();
  for (const LoadedScene& loaded : scenes) {
    const SceneFigures f = benchScene(loaded, options.iterations);
    result.push_back(
        {{"scene", f.scene},
         {"cells", {f.width, f.height}},
         {"scan_update_ms", f.scan_ms},
         {"sonar_update_ms", f.sonar_ms},
         {"depth_update_ms", f.depth_ms},
         {"sweep_update_ms", f.sweep_ms},
         {"frontiers_ms", f.frontiers_ms},
         {"frontiers_baseline_ms", f.baseline_ms},
         {"ugv_frontiers_ms", f.ugv_ms},
         {"ugv_frontiers_baseline_ms", f.baseline_ugv_ms},
         {"ugv_ratio_baseline_over_incremental", f.baseline_ugv_ms / f.ugv_ms},
         {"ugv_detection_ms", f.detection_ms},
         {"ugv_detection_baseline_ms", f.baseline_detection_ms},
         {"detection_ratio_baseline_over_incremental", f.baseline_detection_ms / f.detection_ms},
         {"aerial_frontiers_ms", f.aerial_ms},
         {"cloud_processing_ms", f.cloud_ms},
         {"sweep_plus_detection_ms", f.sweep_ms + f.detection_ms},
         {"candidates", f.candidates},
         {"cloud_points", f.cloud_points}});
  }
  if (options.json) {
    std::cout << result.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << fmt::format("{} planning iterations per scene; medians, ms, one thread\n",
                           options.iterations);
  std::cout
      << "                              per scan       sweep | UGV frontiers: baseline  incr.  "
         "ratio | detection: baseline incr. ratio | aerial  cloud | sweep+detection  "
         "candidates\n";
  std::cout << "scene               cells     LRF  sonar depth\n";
  for (const auto& row : result) {
    auto number = [&](const char* key) { return row[key].get<double>(); };
    std::cout << fmt::format(
        "{:<18} {:>4}x{:<4} {:>4.2f} {:>5.2f} {:>5.2f} {:>6.2f} |               {:>8.2f} "
        "{:>6.2f} {:>5.1f}x |            {:>8.2f} {:>5.2f} {:>4.1f}x | {:>6.2f} {:>6.2f} | "
        "{:>15.2f}  {:>10}\n",
        row["scene"].get<std::string>(), row["cells"][0].get<int>(), row["cells"][1].get<int>(),
        number("scan_update_ms"), number("sonar_update_ms"), number("depth_update_ms"),
        number("sweep_update_ms"), number("ugv_frontiers_baseline_ms"), number("ugv_frontiers_ms"),
        number("ugv_ratio_baseline_over_incremental"), number("ugv_detection_baseline_ms"),
        number("ugv_detection_ms"), number("detection_ratio_baseline_over_incremental"),
        number("aerial_frontiers_ms"), number("cloud_processing_ms"),
        number("sweep_plus_detection_ms"), row["candidates"].get<std::size_t>());
  }
  return kExitOk;
}

}  // namespace ugvmav::tools
