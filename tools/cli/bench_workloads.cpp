// Workloads shared by the benchmarks.
#include "tools/cli/bench_workloads.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "world/random.hpp"

namespace ugvmav::tools {

// A 40 m x 40 m office floor: 5 x 5 rooms of 8 m with doors, two desks, a table on legs and a
// cabinet in each, four UGV+MAV pairs in the south-west room.
std::string syntheticOfficeYaml(int pairs) {
  std::string yaml =
      "name: bench_40x40\nseed: 1\nworld:\n  size: [40.0, 40.0]\n  wall_height: 2.5\n"
      "  wall_thickness: 0.1\n  walls:\n";
  for (int k = 1; k < 5; ++k) {
    const double line = 8.0 * k;
    for (int room = 0; room < 5; ++room) {
      const double a = 8.0 * room, door = a + 3.5;
      yaml += fmt::format("    - [[{}, {}], [{}, {}]]\n", a, line, door, line);
      yaml += fmt::format("    - [[{}, {}], [{}, {}]]\n", door + 1.2, line, a + 8.0, line);
      yaml += fmt::format("    - [[{}, {}], [{}, {}]]\n", line, a, line, door);
      yaml += fmt::format("    - [[{}, {}], [{}, {}]]\n", line, door + 1.2, line, a + 8.0);
    }
  }
  yaml += "  objects:\n";
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const double x = 8.0 * i, y = 8.0 * j;
      yaml +=
          fmt::format("    - {{type: desk, center: [{}, {}], size: [1.6, 0.8], height: 0.75}}\n",
                      x + 2.0, y + 1.5);
      yaml +=
          fmt::format("    - {{type: desk, center: [{}, {}], size: [1.6, 0.8], height: 0.75}}\n",
                      x + 5.5, y + 1.5);
      yaml += fmt::format(
          "    - {{type: desk, center: [{}, {}], size: [1.4, 0.8], height: 0.74, legs: true}}\n",
          x + 2.5, y + 5.5);
      yaml += fmt::format("    - {{type: box, center: [{}, {}], size: [0.5, 0.6], height: 1.9}}\n",
                          x + 7.5, y + 7.4);
    }
  }
  yaml += "robots:\n";
  for (int k = 0; k < pairs; ++k) {
    yaml += fmt::format("  - {{name: ugv{}, type: ugv, pose: [{}, 4.0, 0]}}\n", k + 1, 1.0 + k);
    yaml += fmt::format("  - {{name: mav{}, type: mav, pose: [{}, 4.7, 0], partner: ugv{}}}\n",
                        k + 1, 1.0 + k, k + 1);
  }
  return yaml;
}

// Scan poses: free floor cells with room around them, drawn with a seeded generator, ordered
// by distance from the first robot (so the first ones map a connected part: mid-exploration).
std::vector<Eigen::Vector3d> scanPoses(const LoadedScene& loaded, std::size_t count) {
  const world::GroundTruth truth = groundTruth(loaded, 0.1);
  world::Rng rng(17);
  std::vector<Eigen::Vector3d> poses;
  for (int attempt = 0; attempt < 100000 && poses.size() < count; ++attempt) {
    const int column = static_cast<int>(rng.uniform() * truth.width());
    const int row = static_cast<int>(rng.uniform() * truth.height());
    bool clear = true;
    for (int dy = -4; dy <= 4 && clear; ++dy) {
      for (int dx = -4; dx <= 4 && clear; ++dx) {
        const int c = column + dx, r = row + dy;
        clear = c >= 0 && r >= 0 && c < truth.width() && r < truth.height() &&
                truth.surface(c, r) == world::Surface::Floor;
      }
    }
    if (!clear) continue;
    const Eigen::Vector2d at =
        truth.origin() + truth.resolution() * Eigen::Vector2d(column + 0.5, row + 0.5);
    poses.emplace_back(at.x(), at.y(), 2.0 * M_PI * rng.uniform());
  }
  const Eigen::Vector2d start = loaded.scene.robots.front().position;
  std::stable_sort(poses.begin(), poses.end(), [&](const auto& a, const auto& b) {
    return (a.template head<2>() - start).norm() < (b.template head<2>() - start).norm();
  });
  return poses;
}

LoadedScene syntheticOffice(int pairs) {
  LoadedScene synthetic;
  synthetic.scene = world::parseScene(syntheticOfficeYaml(pairs), "bench_40x40.yaml", ".");
  synthetic.sensors = sensors::readSensorConfig(synthetic.scene);
  return synthetic;
}

}  // namespace ugvmav::tools
