// `ugvmav bench allocate`: IP against greedy solve times and objectives on random instances and
// on instances built from mapped scenes; distance fields on the 40 m x 40 m office.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "planner/planning.hpp"
#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "tools/cli/bench_command.hpp"
#include "tools/cli/bench_workloads.hpp"
#include "tools/cli/map_command.hpp"

namespace ugvmav::tools {
namespace {

using Clock = std::chrono::steady_clock;

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t index = std::min(
      values.size() - 1, static_cast<std::size_t>(std::ceil(q * values.size())) - (q > 0 ? 1 : 0));
  return values[index];
}

// A random instance on a 20 m x 20 m floor: `ugvs` UGVs, `mavs` MAVs (alternately active and
// passive, each passive one following its own UGV), `per_kind` UGV and `per_kind` MAV targets;
// paths 0-50 % longer than straight lines, 10 % unreachable; FF and CF for pairs within the
// tracker's reach (0.6-4 m) with probability 0.5; C = 1 m.
planner::AllocationInstance randomInstance(world::Rng& rng, int ugvs, int mavs, int per_kind) {
  planner::AllocationInstance instance;
  auto point = [&] { return Eigen::Vector2d(20.0 * rng.uniform(), 20.0 * rng.uniform()); };
  for (int u = 0; u < ugvs; ++u)
    instance.agents.push_back(
        {fmt::format("ugv{}", u + 1), planner::AgentRole::Ugv, point(), -1, std::nullopt});
  for (int m = 0; m < mavs; ++m) {
    const int partner = m % ugvs;
    const bool passive = m % 2 == 1 && m < 2 * ugvs;
    instance.agents.push_back(
        {fmt::format("mav{}", m + 1),
         passive ? planner::AgentRole::PassiveMav : planner::AgentRole::ActiveMav,
         passive ? instance.agents[static_cast<std::size_t>(partner)].position : point(), partner,
         std::nullopt});
  }
  // A passive MAV follows its own UGV: at most one per UGV.
  std::vector<int> followers(static_cast<std::size_t>(ugvs), 0);
  for (auto& agent : instance.agents) {
    if (agent.role != planner::AgentRole::PassiveMav) continue;
    if (followers[static_cast<std::size_t>(agent.partner)]++ > 0)
      agent.role = planner::AgentRole::ActiveMav;
  }
  for (int k = 0; k < 2 * per_kind; ++k)
    instance.targets.push_back({k >= per_kind, point(), 0.2 + 6.0 * rng.uniform()});
  const std::size_t n = instance.agents.size(), t = instance.targets.size();
  instance.distance.assign(n, std::vector<double>(t, planner::AllocationInstance::kUnreachable));
  instance.agent_distance.assign(n,
                                 std::vector<double>(n, planner::AllocationInstance::kUnreachable));
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t j = 0; j < t; ++j) {
      if (rng.bernoulli(0.1)) continue;
      instance.distance[a][j] =
          (instance.targets[j].position - instance.agents[a].position).norm() *
          (1.0 + 0.5 * rng.uniform());
    }
    for (std::size_t b = 0; b < n; ++b)
      instance.agent_distance[a][b] =
          (instance.agents[b].position - instance.agents[a].position).norm();
  }
  auto reach = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double d = (a - b).norm();
    return d >= 0.6 && d <= 4.0 && rng.bernoulli(0.5);
  };
  for (std::size_t q = 0; q < t; ++q) {
    if (!instance.targets[q].mav) continue;
    for (std::size_t g = 0; g < t; ++g) {
      if (!instance.targets[g].mav &&
          reach(instance.targets[g].position, instance.targets[q].position))
        instance.ff.emplace_back(static_cast<int>(g), static_cast<int>(q));
    }
    for (std::size_t u = 0; u < static_cast<std::size_t>(ugvs); ++u) {
      if (reach(instance.agents[u].position, instance.targets[q].position))
        instance.cf.emplace_back(static_cast<int>(u), static_cast<int>(q));
    }
  }
  return instance;
}

struct Figures {
  std::string name;
  int agents = 0, targets = 0, instances = 0;
  std::vector<double> ip_ms, greedy_ms, gap, nodes;
  int fallbacks = 0;
};

void solveAll(Figures& figures, const std::vector<planner::AllocationInstance>& instances,
              const planner::IpParams& params) {
  for (const planner::AllocationInstance& instance : instances) {
    const planner::Allocation ip = planner::solveIp(instance, params);
    const planner::Allocation greedy = planner::solveGreedy(instance);
    figures.ip_ms.push_back(ip.solve_ms);
    figures.nodes.push_back(ip.nodes);
    figures.greedy_ms.push_back(greedy.solve_ms);
    figures.fallbacks += ip.status != "optimal" && ip.status != "empty";
    const double best = planner::objective(instance, ip);
    if (best > 0.0) figures.gap.push_back(planner::objective(instance, greedy) / best);
    ++figures.instances;
    figures.agents = static_cast<int>(instance.agents.size());
    figures.targets = static_cast<int>(instance.targets.size());
  }
}

// Instances built from a scene mapped mid-exploration (the mapping benchmark's workload), with
// the scene's robots at scan poses, MAVs alternately active and passive.
planner::AllocationInstance recordedInstance(const LoadedScene& loaded, double* distances_ms) {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), loaded.scene);
  planner::TeamMap map(loaded.scene, mappingParams(loaded), world::Rng(1));
  const sensors::SensorSet& set = loaded.sensors.defaults;
  world::Rng rng(3);
  const sensors::Lrf lrf(set.lrf, rng);
  const sensors::Sonar sonar(set.sonar, rng);
  const sensors::DepthSensor depth(set.depth);
  const std::vector<Eigen::Vector3d> poses = scanPoses(loaded, 200);
  const std::size_t mapped = std::max<std::size_t>(1, poses.size() * 2 / 5);
  for (std::size_t i = 0; i < mapped; ++i) {
    const Eigen::Vector3d& pose = poses[i];
    const Eigen::Isometry3d X_WS =
        sensors::lrfPose(sensors::planarPose(pose.x(), pose.y(), 0.0, pose.z()), set.lrf);
    map.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
    const Eigen::Isometry3d X_WB = sensors::planarPose(pose.x(), pose.y(), 1.5, pose.z());
    map.addSonar(sonar.measure(*caster, X_WB, -1, rng), set.sonar, pose.head<2>());
    if (i % 3 == 0) {
      const Eigen::Isometry3d X_WC = sensors::depthOpticalPose(X_WB);
      map.addActiveDepth(depth.measure(*caster, X_WC, -1, rng), X_WC);
    }
  }
  std::vector<planner::AllocationAgent> agents;
  std::vector<Eigen::Vector2d> ugvs, mavs;
  int ugv_index = 0, mav_index = 0;
  for (const world::RobotSpec& robot : loaded.scene.robots) {
    if (robot.type != world::RobotType::Ugv) continue;
    const Eigen::Vector2d at =
        poses[mapped - 1 - static_cast<std::size_t>(ugv_index) % mapped].head<2>();
    agents.push_back({robot.name, planner::AgentRole::Ugv, at, -1, std::nullopt});
    ugvs.push_back(at);
    ++ugv_index;
  }
  const int ugv_count = ugv_index;
  if (ugv_count == 0) throw InputError(loaded.scene.name + ": a recorded instance needs a UGV");
  std::vector<char> followed(static_cast<std::size_t>(ugv_count), 0);
  for (const world::RobotSpec& robot : loaded.scene.robots) {
    if (robot.type != world::RobotType::Mav) continue;
    const int partner = mav_index % ugv_count;
    // Alternately passive, at most one passive MAV behind a UGV.
    const bool passive = mav_index % 2 == 1 && !followed[static_cast<std::size_t>(partner)];
    if (passive) followed[static_cast<std::size_t>(partner)] = 1;
    const Eigen::Vector2d at =
        passive ? agents[static_cast<std::size_t>(partner)].position
                : poses[mapped - 1 - static_cast<std::size_t>(mav_index + ugv_count) % mapped]
                      .head<2>();
    agents.push_back({robot.name,
                      passive ? planner::AgentRole::PassiveMav : planner::AgentRole::ActiveMav, at,
                      partner, std::nullopt});
    mavs.push_back(at);
    ++mav_index;
  }
  const planner::FrontierSet frontiers = map.frontiers(ugvs, mavs);
  const planner::VisibilityModel visibility(map, set.marker, world::kDefaultFlightAltitude,
                                            world::defaultBodyHeight(world::RobotType::Mav), 0.8);
  // The best of three builds: the distance fields' time with the least interference.
  planner::AllocationInstance instance;
  double best = std::numeric_limits<double>::infinity();
  for (int round = 0; round < 3; ++round) {
    planner::PlanningTimes times;
    instance =
        planner::buildInstance(map, agents, frontiers, visibility, loaded.planner.planning, &times);
    best = std::min(best, times.distances_ms);
  }
  if (distances_ms) *distances_ms = best;
  return instance;
}

}  // namespace

int runBenchAllocate(const BenchAllocateOptions& options) {
  if (options.instances < 1 || options.instances > 100000)
    throw InputError(fmt::format("--instances: must lie in [1, 100000] ({})", options.instances));
  planner::IpParams params;
  std::vector<Figures> rows;
  world::Rng rng(11);
  const std::vector<std::array<int, 3>> sizes = {{1, 1, 10}, {2, 2, 20}, {3, 3, 30},
                                                 {4, 4, 50}, {6, 6, 60}, {6, 6, 100}};
  for (const auto& [ugvs, mavs, per_kind] : sizes) {
    Figures figures;
    figures.name = fmt::format("random {}+{} x {}+{}", ugvs, mavs, per_kind, per_kind);
    std::vector<planner::AllocationInstance> instances;
    for (int k = 0; k < options.instances; ++k)
      instances.push_back(randomInstance(rng, ugvs, mavs, per_kind));
    solveAll(figures, instances, params);
    rows.push_back(std::move(figures));
  }
  nlohmann::json distance_fields = nlohmann::json::array();
  for (const std::string& file : options.scene_files) {
    const LoadedScene loaded = loadScene(file);
    Figures figures;
    figures.name = "recorded " + loaded.scene.name;
    double distances_ms = 0.0;
    const planner::AllocationInstance instance = recordedInstance(loaded, &distances_ms);
    solveAll(figures, {instance}, params);
    rows.push_back(std::move(figures));
    distance_fields.push_back({{"scene", loaded.scene.name},
                               {"agents", instance.agents.size()},
                               {"targets", instance.targets.size()},
                               {"distance_fields_ms", distances_ms}});
  }
  // Distance fields for 12 agents (6 UGVs, 6 MAVs) on the 40 m x 40 m office at 0.1 m.
  {
    const LoadedScene office = syntheticOffice(6);
    double distances_ms = 0.0;
    const planner::AllocationInstance instance = recordedInstance(office, &distances_ms);
    Figures figures;
    figures.name = "recorded bench_40x40";
    solveAll(figures, {instance}, params);
    rows.push_back(std::move(figures));
    distance_fields.push_back({{"scene", "bench_40x40"},
                               {"agents", instance.agents.size()},
                               {"targets", instance.targets.size()},
                               {"distance_fields_ms", distances_ms}});
  }
  nlohmann::json result = {{"allocation", nlohmann::json::array()},
                           {"distance_fields", distance_fields}};
  for (const Figures& f : rows) {
    result["allocation"].push_back({{"set", f.name},
                                    {"instances", f.instances},
                                    {"agents", f.agents},
                                    {"targets", f.targets},
                                    {"ip_median_ms", quantile(f.ip_ms, 0.5)},
                                    {"ip_p95_ms", quantile(f.ip_ms, 0.95)},
                                    {"greedy_median_ms", quantile(f.greedy_ms, 0.5)},
                                    {"greedy_p95_ms", quantile(f.greedy_ms, 0.95)},
                                    {"greedy_over_ip_median", quantile(f.gap, 0.5)},
                                    {"greedy_over_ip_min", quantile(f.gap, 0.0)},
                                    {"ip_nodes_median", quantile(f.nodes, 0.5)},
                                    {"ip_fallbacks", f.fallbacks}});
  }
  if (options.json) {
    std::cout << result.dump(2) << "\n";
    return kExitOk;
  }
  std::cout
      << "set                          inst agents targets | IP ms: median   p95 | greedy ms: "
         "median   p95 | greedy/IP: median   min | nodes | fallbacks\n";
  for (const auto& row : result["allocation"]) {
    std::cout << fmt::format(
        "{:<28} {:>4} {:>6} {:>7} |        {:>7.2f} {:>5.2f} |            {:>7.2f} {:>5.2f} |"
        "            {:>6.3f} {:>5.3f} | {:>5.0f} | {:>9}\n",
        row["set"].get<std::string>(), row["instances"].get<int>(), row["agents"].get<int>(),
        row["targets"].get<int>(), row["ip_median_ms"].get<double>(),
        row["ip_p95_ms"].get<double>(), row["greedy_median_ms"].get<double>(),
        row["greedy_p95_ms"].get<double>(), row["greedy_over_ip_median"].get<double>(),
        row["greedy_over_ip_min"].get<double>(), row["ip_nodes_median"].get<double>(),
        row["ip_fallbacks"].get<int>());
  }
  std::cout << "\ndistance fields (one per agent, 0.1 m cells):\n";
  for (const auto& row : distance_fields) {
    std::cout << fmt::format("  {:<20} {:>2} agents, {:>4} targets: {:.2f} ms\n",
                             row["scene"].get<std::string>(), row["agents"].get<std::size_t>(),
                             row["targets"].get<std::size_t>(),
                             row["distance_fields_ms"].get<double>());
  }
  return kExitOk;
}

}  // namespace ugvmav::tools
