#include "planner/teams.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>

namespace planner = ugvmav::planner;

namespace {

constexpr double kResolution = 0.1;  // m

// A grid of `width` x `height` cells of 0.1 m from the origin, every cell free.
planner::OccupancyGrid freeGrid(int width, int height) {
  planner::OccupancyParams params;
  params.resolution = kResolution;
  planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), width, height, params);
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) grid.set(column, row, planner::CellState::Free);
  }
  return grid;
}

// The planning grid of `grid` at its own resolution: open where free.
planner::PlanningGrid spaceOf(const planner::OccupancyGrid& grid) {
  std::vector<char> open(grid.states().size());
  for (std::size_t i = 0; i < open.size(); ++i)
    open[i] = grid.states()[i] == planner::CellState::Free ? 1 : 0;
  return planner::coarsen(grid, open, grid.resolution());
}

// The world centre of cell (column, row).
Eigen::Vector2d centre(int column, int row) {
  return {(column + 0.5) * kResolution, (row + 0.5) * kResolution};
}

// A hand-made graph of these distances (positions unused by the partitioning).
planner::UgvGraph graphOf(const std::vector<std::vector<double>>& distance) {
  planner::UgvGraph graph;
  graph.positions.assign(distance.size(), Eigen::Vector2d::Zero());
  graph.distance = distance;
  graph.visible.assign(distance.size(), std::vector<char>(distance.size(), 1));
  return graph;
}

// Labels numbered 0.. in order of first appearance, and how many.
bool isNormalized(const std::vector<int>& part, int& count) {
  count = 0;
  for (const int p : part) {
    if (p > count) return false;
    if (p == count) ++count;
  }
  return true;
}

int distinctParts(const std::vector<int>& part) {
  return static_cast<int>(std::set<int>(part.begin(), part.end()).size());
}

// The least cut over all parts^n labellings with exactly `parts` non-empty parts.
std::int64_t bruteForceCut(const std::vector<std::vector<std::int64_t>>& weights, int parts) {
  const std::size_t n = weights.size();
  std::vector<int> label(n, 0);
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  while (true) {
    if (distinctParts(label) == parts) best = std::min(best, planner::cutWeight(weights, label));
    std::size_t digit = 0;
    while (digit < n && ++label[digit] == parts) label[digit++] = 0;
    if (digit == n) break;
  }
  return best;
}

// The 4-UGV layout: 10 m x 10 m, a wall of occupied cells in column 50 (x in [5.0, 5.1) m)
// with a one-cell gap in row 80 (y in [8.0, 8.1) m). UGVs 0 and 1 on the left at cells (20, 20)
// and (20, 80), 2 and 3 on the right at (80, 20) and (80, 80).
struct WallLayout {
  planner::OccupancyGrid grid = freeGrid(100, 100);
  std::vector<Eigen::Vector2d> positions{centre(20, 20), centre(20, 80), centre(80, 20),
                                         centre(80, 80)};
  explicit WallLayout(bool gap = true) {
    for (int row = 0; row < 100; ++row) {
      if (!(gap && row == 80)) grid.set(50, row, planner::CellState::Occupied);
    }
  }
};

}  // namespace

TEST_CASE("lineOfSight: free, occupied, unknown, outside, end clearance") {
  planner::OccupancyGrid grid = freeGrid(100, 20);
  const Eigen::Vector2d from = centre(10, 10), to = centre(90, 10);
  CHECK(planner::lineOfSight(grid, from, to));
  grid.set(50, 10, planner::CellState::Occupied);
  CHECK_FALSE(planner::lineOfSight(grid, from, to));
  grid.set(50, 10, planner::CellState::Unknown);
  CHECK_FALSE(planner::lineOfSight(grid, from, to));
  grid.set(50, 10, planner::CellState::Free);
  // Cells next to either end are not looked at (the robots' own cells), unless asked to.
  grid.set(11, 10, planner::CellState::Unknown);
  grid.set(89, 10, planner::CellState::Occupied);
  CHECK(planner::lineOfSight(grid, from, to, 0.3));
  CHECK_FALSE(planner::lineOfSight(grid, from, to, 0.0));
  // A segment shorter than twice the clearance is visible.
  CHECK(planner::lineOfSight(grid, centre(88, 10), centre(90, 10), 0.3));
  // Leaving the grid.
  CHECK_FALSE(planner::lineOfSight(grid, centre(10, 10), {20.0, 1.05}, 0.3));
}

TEST_CASE("ugvGraph: d_ij, visibility, edge weights and D on a walled layout by hand") {
  const WallLayout layout;
  const planner::PlanningGrid space = spaceOf(layout.grid);
  const planner::UgvGraph graph = planner::ugvGraph(layout.grid, space, layout.positions, 100.0);
  REQUIRE(graph.size() == 4);
  // Same side, and 1-3 straight through the gap (both in row 80): Euclidean.
  // Through the wall: the path must pass the gap cell (50, 80) from (49, 80) to (51, 80), straight
  // (its diagonal neighbours are wall cells, and there is no corner cutting). Octile lengths in
  // cells, diagonal steps 1.4:
  //   (20, 20) -> (49, 80): 29 diagonal + 31 straight = 71.6; the gap: 2.
  //   0-2: 71.6 + 2 + 71.6 = 145.2 cells; 0-3 and 1-2: 71.6 + 2 + 29 = 102.6 cells.
  const std::vector<std::vector<double>> expected{{0.0, 6.0, 14.52, 10.26},
                                                  {6.0, 0.0, 10.26, 6.0},
                                                  {14.52, 10.26, 0.0, 6.0},
                                                  {10.26, 6.0, 6.0, 0.0}};
  const std::vector<std::vector<char>> visible{
      {1, 1, 0, 0}, {1, 1, 0, 1}, {0, 0, 1, 1}, {0, 1, 1, 1}};
  double spread = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = 0; j < 4; ++j) {
      INFO("i = " << i << ", j = " << j);
      CHECK(graph.distance[i][j] == Approx(expected[i][j]).margin(1e-9));
      if (i != j) {
        CHECK(graph.visible[i][j] == visible[i][j]);
        CHECK(planner::edgeWeight(graph.distance[i][j]) ==
              Approx(std::exp(-expected[i][j])).epsilon(1e-9));
      }
      if (i < j) spread += expected[i][j];
    }
  }
  CHECK(spread == Approx(53.04).margin(1e-9));
  CHECK(graph.spread() == Approx(53.04).margin(1e-9));
  CHECK(planner::edgeWeight(0.0) == 1.0);
  CHECK(planner::edgeWeight(1.0) == Approx(0.36787944117144233));

  // Within 8 m or just over 6 m: all connected (0-1, 1-3, 3-2); within 5 m: nobody.
  CHECK(planner::communicationComponents(graph, 8.0) == std::vector<int>{0, 0, 0, 0});
  CHECK(planner::communicationComponents(graph, 5.0) == std::vector<int>{0, 1, 2, 3});
  CHECK(planner::communicationComponents(graph, 6.01) == std::vector<int>{0, 0, 0, 0});
  CHECK(planner::communicationComponents(graph, 5.99) == std::vector<int>{0, 1, 2, 3});
}

TEST_CASE("ugvGraph: no path counts as max_distance, and so does a longer path") {
  const WallLayout closed(false);
  const planner::PlanningGrid space = spaceOf(closed.grid);
  const planner::UgvGraph graph = planner::ugvGraph(closed.grid, space, closed.positions, 100.0);
  CHECK(graph.distance[0][1] == Approx(6.0));
  CHECK(graph.distance[2][3] == Approx(6.0));
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{0, 2}, {0, 3}, {1, 2}, {1, 3}}) {
    CHECK(graph.distance[i][j] == 100.0);
    CHECK(graph.distance[j][i] == 100.0);
    CHECK(graph.visible[i][j] == 0);
  }
  CHECK(graph.spread() == Approx(412.0));
  CHECK(planner::communicationComponents(graph, 8.0) == std::vector<int>{0, 0, 1, 1});

  const WallLayout open;
  const planner::UgvGraph capped =
      planner::ugvGraph(open.grid, spaceOf(open.grid), open.positions, 12.0);
  CHECK(capped.distance[0][2] == 12.0);                        // 14.52 m path
  CHECK(capped.distance[0][3] == Approx(10.26).margin(1e-9));  // under the cap
  CHECK_THROWS_AS(planner::ugvGraph(open.grid, spaceOf(open.grid), open.positions, 0.0),
                  std::invalid_argument);
}

TEST_CASE("two far-apart pairs of UGVs split into those two teams") {
  const planner::OccupancyGrid grid = freeGrid(320, 40);
  const std::vector<Eigen::Vector2d> positions{{1.0, 1.0}, {1.5, 2.5}, {30.0, 1.0}, {30.5, 2.5}};
  const planner::UgvGraph graph = planner::ugvGraph(grid, spaceOf(grid), positions, 100.0);
  CHECK(graph.distance[0][2] == Approx(29.0));
  CHECK(planner::communicationComponents(graph, 8.0) == std::vector<int>{0, 0, 1, 1});
  const auto weights = planner::integerWeights(graph);
  CHECK(planner::metisPartition(weights, 2) == std::vector<int>{0, 0, 1, 1});
  CHECK(planner::exhaustivePartition(weights, 2) == std::vector<int>{0, 0, 1, 1});
  const planner::TeamPartition teams = planner::partitionUgvs(graph, 2);
  CHECK(teams.team == std::vector<int>{0, 0, 1, 1});
  CHECK(teams.teams == 2);
  CHECK(teams.metis_called);
  CHECK_FALSE(teams.metis_worse);
  CHECK(teams.metis_cut == teams.cut);
  CHECK(teams.cut == 4);  // four cross pairs, each e^-29 S rounded up to 1

  // Listed interleaved: the teams are still the pairs, numbered by their first UGV.
  const std::vector<Eigen::Vector2d> mixed{positions[2], positions[0], positions[3], positions[1]};
  const planner::TeamPartition mixed_teams =
      planner::partitionUgvs(planner::ugvGraph(grid, spaceOf(grid), mixed, 100.0), 2);
  CHECK(mixed_teams.team == std::vector<int>{0, 1, 0, 1});
}

TEST_CASE("three far-apart clusters of twelve UGVs: METIS alone (more than the exhaustive limit)") {
  const planner::OccupancyGrid grid = freeGrid(320, 40);
  std::vector<Eigen::Vector2d> positions;
  for (int i = 0; i < 12; ++i) {
    const double x = (i % 3 == 0 ? 1.0 : i % 3 == 1 ? 15.0 : 29.0) + 0.4 * (i / 3);
    positions.emplace_back(x, 1.0 + 0.5 * (i / 3));
  }
  const planner::UgvGraph graph = planner::ugvGraph(grid, spaceOf(grid), positions, 100.0);
  const planner::TeamPartition teams = planner::partitionUgvs(graph, 3);
  std::vector<int> expected;
  for (int i = 0; i < 12; ++i) expected.push_back(i % 3);
  CHECK(teams.team == expected);
  CHECK(teams.teams == 3);
  CHECK(teams.metis_called);
  CHECK_FALSE(teams.metis_worse);
  CHECK(planner::communicationComponents(graph, 8.0) == expected);
  CHECK_THROWS_AS(planner::exhaustivePartition(planner::integerWeights(graph), 3),
                  std::invalid_argument);
}

TEST_CASE("one team never reaches METIS") {
  const planner::UgvGraph graph =
      graphOf({{0, 1, 20, 20}, {1, 0, 20, 20}, {20, 20, 0, 1}, {20, 20, 1, 0}});
  for (const int parts : {1, 0, -3}) {
    const planner::TeamPartition one = planner::partitionUgvs(graph, parts);
    CHECK(one.team == std::vector<int>{0, 0, 0, 0});
    CHECK(one.teams == 1);
    CHECK(one.cut == 0);
    CHECK_FALSE(one.metis_called);
    CHECK(one.metis_cut == -1);
    CHECK_FALSE(one.metis_worse);
  }
  const auto weights = planner::integerWeights(graph);
  CHECK_THROWS_AS(planner::metisPartition(weights, 1), std::invalid_argument);
  CHECK_THROWS_AS(planner::metisPartition(weights, 0), std::invalid_argument);
  CHECK_THROWS_AS(planner::metisPartition(weights, 5), std::invalid_argument);
  CHECK_THROWS_AS(planner::exhaustivePartition(weights, 0), std::invalid_argument);
  CHECK_THROWS_AS(planner::exhaustivePartition(weights, 5), std::invalid_argument);
  // One UGV: one team, whatever is asked; none: no team.
  const planner::TeamPartition single =
      planner::partitionUgvs(graphOf(std::vector<std::vector<double>>(1, {0.0})), 3);
  CHECK(single.team == std::vector<int>{0});
  CHECK_FALSE(single.metis_called);
  CHECK(planner::partitionUgvs(planner::UgvGraph{}, 2).teams == 0);
  // More teams than UGVs: one per UGV.
  const planner::TeamPartition each = planner::partitionUgvs(graph, 9);
  CHECK(each.team == std::vector<int>{0, 1, 2, 3});
  CHECK(each.teams == 4);
}

TEST_CASE("integerWeights: in [1, S], symmetric, and every sum fits in 32 bits") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(0.0, 8.0);
  for (std::size_t n = 0; n <= 12; ++n) {
    for (const bool together : {false, true}) {
      std::vector<std::vector<double>> distance(n, std::vector<double>(n, 0.0));
      std::vector<Eigen::Vector2d> points(n);
      for (auto& p : points) p = {coordinate(rng), coordinate(rng)};
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j)
          distance[i][j] = together ? 0.0 : (points[i] - points[j]).norm();
      }
      const auto weights = planner::integerWeights(graphOf(distance));
      REQUIRE(weights.size() == n);
      if (n < 2) continue;
      const std::int64_t pairs = static_cast<std::int64_t>(n * (n - 1) / 2);
      const std::int64_t scale = 2147483647 / (2 * pairs);
      std::int64_t total = 0;
      bool in_range = true, symmetric = true;
      for (std::size_t i = 0; i < n; ++i) {
        CHECK(weights[i][i] == 0);
        for (std::size_t j = 0; j < n; ++j) {
          total += weights[i][j];
          if (i == j) continue;
          in_range = in_range && weights[i][j] >= 1 && weights[i][j] <= scale;
          symmetric = symmetric && weights[i][j] == weights[j][i];
          if (together) {
            CHECK(weights[i][j] == scale);
          } else {
            CHECK(weights[i][j] ==
                  std::clamp<std::int64_t>(
                      std::llround(static_cast<double>(scale) * std::exp(-distance[i][j])), 1,
                      scale));
          }
        }
      }
      CHECK(in_range);
      CHECK(symmetric);
      CHECK(total <= std::numeric_limits<std::int32_t>::max());
    }
  }
  CHECK(planner::integerWeights(graphOf({{0, 50}, {50, 0}}))[0][1] == 1);  // e^-50 S rounds to 0
  CHECK(planner::integerWeights(graphOf({{0, 0}, {0, 0}}))[0][1] == 1073741823);
}

TEST_CASE("partitions of random tiny graphs: METIS, the exhaustive optimum, brute force") {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> size(2, 8);
  std::uniform_real_distribution<double> length(0.0, 12.0);
  int metis_worse = 0, metis_kept = 0, metis_short = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = size(rng);
    const int parts = std::uniform_int_distribution<int>(2, n)(rng);
    std::vector<std::vector<double>> distance(n, std::vector<double>(n, 0.0));
    if (trial % 2 == 0) {
      // Random distances.
      for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) distance[i][j] = distance[j][i] = length(rng);
      }
    } else {
      // Random positions: Euclidean distances.
      std::vector<Eigen::Vector2d> points(n);
      for (auto& p : points) p = {length(rng), length(rng)};
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) distance[i][j] = (points[i] - points[j]).norm();
      }
    }
    INFO("trial " << trial << ": n = " << n << ", parts = " << parts);
    const planner::UgvGraph graph = graphOf(distance);
    const auto weights = planner::integerWeights(graph);
    const std::vector<int> metis = planner::metisPartition(weights, parts);
    const std::vector<int> best = planner::exhaustivePartition(weights, parts);
    const planner::TeamPartition teams = planner::partitionUgvs(graph, parts);
    int count = 0;
    CHECK(isNormalized(metis, count));
    CHECK(isNormalized(best, count));
    CHECK(count == parts);
    CHECK(isNormalized(teams.team, count));
    CHECK(count == parts);
    CHECK(teams.teams == parts);
    CHECK(teams.metis_called);
    CHECK(teams.cut == planner::cutWeight(weights, teams.team));
    CHECK(teams.cut == planner::cutWeight(weights, best));
    if (distinctParts(metis) == parts) {
      CHECK(teams.cut <= planner::cutWeight(weights, metis));
      CHECK(teams.metis_cut == planner::cutWeight(weights, metis));
      CHECK(teams.metis_worse == (teams.cut < teams.metis_cut));
      CHECK(teams.team == (teams.metis_worse ? best : metis));
    } else {
      ++metis_short;
      CHECK(teams.metis_cut == -1);
      CHECK(teams.metis_worse);
      CHECK(teams.team == best);
    }
    (teams.metis_worse ? metis_worse : metis_kept) += 1;
    if (n <= 6) CHECK(planner::cutWeight(weights, best) == bruteForceCut(weights, parts));
  }
  // Both branches ran. METIS 5.1's k-way leaves parts empty on most of these (when the UGVs are
  // fewer than about twice the parts; on K4 with equal weights it puts all four in one part), and
  // it balances the part sizes where the exhaustive optimum does not.
  CHECK(metis_worse > 0);
  CHECK(metis_kept > 0);
  CHECK(metis_short > 0);
}

TEST_CASE("more UGVs than the exhaustive limit: empty METIS parts are filled") {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> length(0.0, 12.0);
  int filled = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = std::uniform_int_distribution<int>(planner::kExhaustiveLimit + 1, 16)(rng);
    const int parts = std::uniform_int_distribution<int>(2, n)(rng);
    INFO("trial " << trial << ": n = " << n << ", parts = " << parts);
    std::vector<std::vector<double>> distance(n, std::vector<double>(n, 0.0));
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) distance[i][j] = distance[j][i] = length(rng);
    }
    const planner::UgvGraph graph = graphOf(distance);
    const auto weights = planner::integerWeights(graph);
    const std::vector<int> metis = planner::metisPartition(weights, parts);
    const planner::TeamPartition teams = planner::partitionUgvs(graph, parts);
    int count = 0;
    CHECK(isNormalized(teams.team, count));
    CHECK(count == parts);
    CHECK(teams.teams == parts);
    CHECK(teams.metis_called);
    CHECK_FALSE(teams.metis_worse);
    CHECK(teams.cut == planner::cutWeight(weights, teams.team));
    if (distinctParts(metis) == parts) {
      CHECK(teams.team == metis);
      CHECK(teams.metis_cut == teams.cut);
    } else {
      ++filled;
      CHECK(teams.metis_cut == -1);
    }
  }
  CHECK(filled > 0);
}

TEST_CASE("exhaustivePartition: the first optimum wins ties, and bad weights are rejected") {
  // All equal: every 2-partition of 3 vertices cuts 2 edges; the first is {0, 0, 1}.
  const std::vector<std::vector<std::int64_t>> equal{{0, 5, 5}, {5, 0, 5}, {5, 5, 0}};
  CHECK(planner::exhaustivePartition(equal, 2) == std::vector<int>{0, 0, 1});
  CHECK(planner::exhaustivePartition(equal, 3) == std::vector<int>{0, 1, 2});
  CHECK(planner::exhaustivePartition(equal, 1) == std::vector<int>{0, 0, 0});
  CHECK(planner::cutWeight(equal, {0, 0, 1}) == 10);
  CHECK(planner::cutWeight(equal, {0, 1, 2}) == 15);
  const std::vector<std::vector<std::int64_t>> asymmetric{{0, 5, 5}, {4, 0, 5}, {5, 5, 0}};
  CHECK_THROWS_AS(planner::exhaustivePartition(asymmetric, 2), std::invalid_argument);
  CHECK_THROWS_AS(planner::metisPartition(asymmetric, 2), std::invalid_argument);
  const std::vector<std::vector<std::int64_t>> zero{{0, 0, 5}, {0, 0, 5}, {5, 5, 0}};
  // 0-1 weighs nothing: {0, 1, 0} and {0, 1, 1} cut 5, the first wins.
  CHECK(planner::exhaustivePartition(zero, 2) == std::vector<int>{0, 1, 0});
  CHECK_THROWS_AS(planner::metisPartition(zero, 2), std::invalid_argument);  // METIS gets >= 1
  const std::vector<std::vector<std::int64_t>> eleven(11, std::vector<std::int64_t>(11, 1));
  CHECK_THROWS_AS(planner::exhaustivePartition(eleven, 2), std::invalid_argument);
}

TEST_CASE("TeamParams::validate names the bad setting") {
  planner::TeamParams params;
  CHECK_NOTHROW(params.validate());
  auto rejects = [](planner::TeamParams bad, const std::string& name) {
    INFO(name);
    CHECK_THROWS_WITH(bad.validate(), Catch::Contains("planner." + name));
    CHECK_THROWS_AS(bad.validate(), std::invalid_argument);
  };
  for (const double value : {0.0, -1.0, 2e4, std::nan("")}) {
    planner::TeamParams bad;
    bad.comm_range = value;
    rejects(bad, "comm_range");
  }
  for (const double value : {-0.1, 2e6, std::nan("")}) {
    planner::TeamParams bad;
    bad.partition_threshold = value;
    rejects(bad, "partition_threshold");
  }
  for (const double value : {0.0, -5.0, 2e6, std::nan("")}) {
    planner::TeamParams bad;
    bad.max_ugv_distance = value;
    rejects(bad, "max_ugv_distance");
  }
  planner::TeamParams below;
  below.comm_range = 20.0;
  below.max_ugv_distance = 10.0;
  rejects(below, "max_ugv_distance");
  planner::TeamParams edge;
  edge.partition_threshold = 0.0;
  edge.comm_range = 1e4;
  edge.max_ugv_distance = 1e4;
  CHECK_NOTHROW(edge.validate());
}

TEST_CASE("splitTeams keeps UGVs that can talk together when the least cut would separate them") {
  // An open hall, everyone in sight: A (0, 0) and B (7.9, 0) can talk, C (3.95, 7.1) and
  // D (3.95, 8.1) can, the pairs cannot. The least 2-cut leaves A alone (its links are the
  // weakest), which would merge with B's team again at once.
  planner::OccupancyGrid grid = freeGrid(200, 200);
  const planner::PlanningGrid space = spaceOf(grid);
  const std::vector<Eigen::Vector2d> positions = {{1.0, 1.0}, {8.9, 1.0}, {4.95, 8.1}, {4.95, 9.1}};
  const planner::UgvGraph graph = planner::ugvGraph(grid, space, positions, 100.0);
  REQUIRE(planner::communicationComponents(graph, 8.0) == std::vector<int>{0, 0, 1, 1});
  const planner::TeamPartition cut = planner::partitionUgvs(graph, 2);
  const planner::TeamPartition split = planner::splitTeams(graph, 8.0);
  CHECK(split.team == std::vector<int>{0, 0, 1, 1});
  CHECK(split.teams == 2);
  CHECK(split.from_components == (cut.team != split.team));
  // The least cut leaves A or B alone (they tie by symmetry): it separates two UGVs in range.
  CHECK(cut.team[0] != cut.team[1]);
  CHECK(split.from_components);
  CHECK(split.cut == planner::cutWeight(planner::integerWeights(graph), split.team));
  CHECK(split.cut >= cut.cut);
  // Everyone within range of someone: one team, METIS not called.
  const planner::UgvGraph close =
      planner::ugvGraph(grid, space, {{1.0, 1.0}, {5.0, 1.0}, {9.0, 1.0}}, 100.0);
  const planner::TeamPartition one = planner::splitTeams(close, 8.0);
  CHECK(one.teams == 1);
  CHECK_FALSE(one.metis_called);
  // Two far pairs: the least cut is the components, nothing to correct.
  const planner::UgvGraph pairs =
      planner::ugvGraph(grid, space, {{1.0, 1.0}, {2.0, 1.0}, {18.0, 1.0}, {19.0, 1.0}}, 100.0);
  const planner::TeamPartition apart = planner::splitTeams(pairs, 8.0);
  CHECK(apart.team == std::vector<int>{0, 0, 1, 1});
  CHECK_FALSE(apart.from_components);
}
