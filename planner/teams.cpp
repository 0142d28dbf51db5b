#include "planner/teams.hpp"

#include <fmt/format.h>
#include <metis.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace ugvmav::planner {
namespace {

using Weights = std::vector<std::vector<std::int64_t>>;

constexpr std::int64_t kIdxMax = std::numeric_limits<idx_t>::max();

// Throws std::invalid_argument unless `weights` is square, symmetric, 0 on the diagonal and
// its off-diagonal entries lie in [minimum, kIdxMax].
void checkWeights(const Weights& weights, std::int64_t minimum) {
  const std::size_t n = weights.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (weights[i].size() != n) throw std::invalid_argument("teams: weights are not square");
    if (weights[i][i] != 0) throw std::invalid_argument("teams: weights not 0 on the diagonal");
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (weights[i][j] != weights[j][i])
        throw std::invalid_argument("teams: weights are not symmetric");
      if (weights[i][j] < minimum || weights[i][j] > kIdxMax)
        throw std::invalid_argument(
            fmt::format("teams: weight {} of ({}, {}) out of range", weights[i][j], i, j));
    }
  }
}

// `part` relabelled so that the parts are numbered 0, 1, ... in order of their first vertex.
std::vector<int> normalized(const std::vector<int>& part) {
  std::vector<int> result(part.size());
  std::vector<std::pair<int, int>> seen;  // (old label, new label)
  for (std::size_t i = 0; i < part.size(); ++i) {
    auto it = std::find_if(seen.begin(), seen.end(),
                           [&](const std::pair<int, int>& s) { return s.first == part[i]; });
    if (it == seen.end()) {
      seen.emplace_back(part[i], static_cast<int>(seen.size()));
      it = seen.end() - 1;
    }
    result[i] = it->second;
  }
  return result;
}

// How many parts a normalized labelling has.
int partCount(const std::vector<int>& part) {
  return part.empty() ? 0 : *std::max_element(part.begin(), part.end()) + 1;
}

// Depth-first enumeration of the restricted growth strings of `weights`' vertices with exactly
// `parts` blocks, keeping the first one of least cut (branches whose partial cut already reaches
// the best are cut off: the weights are non-negative, so the partial cut is a lower bound).
class Enumeration {
 public:
  Enumeration(const Weights& weights, int parts)
      : weights_(weights),
        parts_(parts),
        vertices_(static_cast<int>(weights.size())),
        label_(weights.size(), 0) {}

  std::vector<int> run() {
    label_[0] = 0;
    visit(1, 1, 0);
    return best_;
  }

 private:
  // Vertices [0, vertex) are labelled with `used` blocks and a cut of `cut` between them.
  void visit(int vertex, int used, std::int64_t cut) {
    if (have_best_ && cut >= best_cut_) return;
    if (vertex == vertices_) {
      if (used != parts_) return;
      best_ = label_;
      best_cut_ = cut;
      have_best_ = true;
      return;
    }
    // Each block still to open needs a vertex of its own.
    if (vertices_ - vertex < parts_ - used) return;
    const int highest = std::min(used, parts_ - 1);  // a new block is label `used`
    for (int label = 0; label <= highest; ++label) {
      std::int64_t added = 0;
      for (int other = 0; other < vertex; ++other) {
        if (label_[static_cast<std::size_t>(other)] != label)
          added += weights_[static_cast<std::size_t>(other)][static_cast<std::size_t>(vertex)];
      }
      label_[static_cast<std::size_t>(vertex)] = label;
      visit(vertex + 1, label == used ? used + 1 : used, cut + added);
    }
  }

  const Weights& weights_;
  int parts_, vertices_;
  std::vector<int> label_;
  std::vector<int> best_;
  std::int64_t best_cut_ = 0;
  bool have_best_ = false;
};

// Gives each empty part of a normalized labelling (parts 0 .. have-1 in use, `parts` wanted) a
// vertex: repeatedly the vertex of a part of two or more whose move adds the least cut.
void fillEmptyParts(const Weights& weights, int parts, std::vector<int>& part) {
  const std::size_t n = part.size();
  for (int next = partCount(part); next < parts; ++next) {
    std::vector<int> size(static_cast<std::size_t>(next), 0);
    for (const int p : part) ++size[static_cast<std::size_t>(p)];
    std::size_t best_vertex = n;
    std::int64_t best_increase = std::numeric_limits<std::int64_t>::max();
    for (std::size_t v = 0; v < n; ++v) {
      if (size[static_cast<std::size_t>(part[v])] < 2) continue;
      // Moving v alone into a new part cuts its edges to its own part.
      std::int64_t increase = 0;
      for (std::size_t u = 0; u < n; ++u) {
        if (u != v && part[u] == part[v]) increase += weights[v][u];
      }
      if (increase < best_increase) {
        best_increase = increase;
        best_vertex = v;
      }
    }
    if (best_vertex == n) break;  // cannot happen while parts <= n
    part[best_vertex] = next;
  }
  part = normalized(part);
}

}  // namespace

const world::KeyTable<TeamParams>& teamKeys() {
  using K = world::KeyMaker<TeamParams>;
  using world::Range;
  static const world::KeyTable<TeamParams> keys = {
      K::flag("distributed",
              "distributed exploration (the paper's Section IV): UGVs that disperse are "
              "partitioned into teams, each with its own maps",
              [](auto& s) -> auto& { return s.distributed; }),
      K::number("comm_range", Range::closed(0.1, 1e4), "m",
                "two UGVs can talk while their distance d_ij (straight line in sight, else path "
                "length) is at most this",
                [](auto& s) -> auto& { return s.comm_range; }),
      K::number("partition_threshold", Range::closed(0, 1e6), "m",
                "a team is partitioned when D = sum of d_ij of its UGVs exceeds this and its "
                "communication graph has 2 or more components",
                [](auto& s) -> auto& { return s.partition_threshold; }),
      K::number("max_ugv_distance", Range::closed(0.1, 1e6), "m",
                "d_ij of two UGVs with no known path between them; at least comm_range",
                [](auto& s) -> auto& { return s.max_ugv_distance; }),
      K::flag("merge_on_meet",
              "teams whose UGVs come within comm_range again merge their maps and become one",
              [](auto& s) -> auto& { return s.merge_on_meet; }),
  };
  return keys;
}

void TeamParams::validate() const {
  world::checkKeyRanges(teamKeys(), *this, "planner");
  // Else two UGVs with no known path between them would count as in range of each other.
  if (max_ugv_distance < comm_range)
    throw std::invalid_argument(
        fmt::format("planner.max_ugv_distance: below planner.comm_range ({} < {})",
                    max_ugv_distance, comm_range));
}

double UgvGraph::spread() const {
  double total = 0.0;
  for (std::size_t i = 0; i < distance.size(); ++i) {
    for (std::size_t j = i + 1; j < distance[i].size(); ++j) total += distance[i][j];
  }
  return total;
}

bool lineOfSight(const OccupancyGrid& grid, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                 double end_clearance) {
  const double length = (to - from).norm();
  if (length < 2.0 * end_clearance) return true;
  const int samples = std::max(1, static_cast<int>(std::ceil(length / (0.25 * grid.resolution()))));
  for (int s = 0; s <= samples; ++s) {
    const double along = length * static_cast<double>(s) / samples;
    if (along < end_clearance || length - along < end_clearance) continue;
    int column = 0, row = 0;
    if (!grid.cellOf(from + (to - from) * (static_cast<double>(s) / samples), column, row))
      return false;
    if (grid.state(column, row) != CellState::Free) return false;
  }
  return true;
}

UgvGraph ugvGraph(const OccupancyGrid& grid, const PlanningGrid& space,
                  const std::vector<Eigen::Vector2d>& positions, double max_distance) {
  if (!(max_distance > 0.0) || !std::isfinite(max_distance))
    throw std::invalid_argument(
        fmt::format("ugvGraph: max_distance out of range ({})", max_distance));
  const std::size_t n = positions.size();
  UgvGraph graph;
  graph.positions = positions;
  graph.distance.assign(n, std::vector<double>(n, 0.0));
  graph.visible.assign(n, std::vector<char>(n, 1));
  // Distance fields only for the UGVs with an occluded partner, each made once.
  std::vector<std::optional<DistanceField>> fields(n);
  auto field = [&](std::size_t i) -> const DistanceField& {
    if (!fields[i]) {
      std::vector<Eigen::Vector2d> others;
      for (std::size_t j = 0; j < n; ++j) {
        if (j != i) others.push_back(positions[j]);
      }
      fields[i].emplace(space, positions[i], others);
    }
    return *fields[i];
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool visible = lineOfSight(grid, positions[i], positions[j]);
      double d = 0.0;
      if (visible) {
        d = (positions[j] - positions[i]).norm();
      } else {
        d = std::min(field(i).at(positions[j]), field(j).at(positions[i]));
        // No known path, or one longer than the cap: the cap.
        d = std::min(d, max_distance);
      }
      graph.distance[i][j] = graph.distance[j][i] = d;
      graph.visible[i][j] = graph.visible[j][i] = visible ? 1 : 0;
    }
  }
  return graph;
}

double edgeWeight(double distance) { return std::exp(-distance); }

std::vector<int> communicationComponents(const UgvGraph& graph, double comm_range) {
  const std::size_t n = graph.size();
  std::vector<int> component(n, -1);
  int next = 0;
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < n; ++start) {
    if (component[start] >= 0) continue;
    component[start] = next;
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      for (std::size_t j = 0; j < n; ++j) {
        if (component[j] < 0 && j != i && graph.distance[i][j] <= comm_range) {
          component[j] = next;
          stack.push_back(j);
        }
      }
    }
    ++next;
  }
  return component;
}

Weights integerWeights(const UgvGraph& graph) {
  const std::size_t n = graph.size();
  if (graph.distance.size() != n)
    throw std::invalid_argument("integerWeights: distance matrix does not match the positions");
  for (const auto& row : graph.distance) {
    if (row.size() != n)
      throw std::invalid_argument("integerWeights: distance matrix does not match the positions");
  }
  Weights weights(n, std::vector<std::int64_t>(n, 0));
  if (n < 2) return weights;
  const std::int64_t pairs = static_cast<std::int64_t>(n) * static_cast<std::int64_t>(n - 1) / 2;
  const std::int64_t scale = kIdxMax / (2 * pairs);
  if (scale < 1) throw std::invalid_argument(fmt::format("integerWeights: too many UGVs ({})", n));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = graph.distance[i][j];
      if (std::isnan(d) || d < 0.0)
        throw std::invalid_argument(
            fmt::format("integerWeights: distance ({}, {}) out of range ({})", i, j, d));
      const std::int64_t w = std::llround(static_cast<double>(scale) * edgeWeight(d));
      weights[i][j] = weights[j][i] = std::clamp<std::int64_t>(w, 1, scale);
    }
  }
  return weights;
}

std::int64_t cutWeight(const Weights& weights, const std::vector<int>& part) {
  if (part.size() != weights.size())
    throw std::invalid_argument("cutWeight: partition does not match the weights");
  std::int64_t cut = 0;
  for (std::size_t i = 0; i < part.size(); ++i) {
    if (weights[i].size() != part.size())
      throw std::invalid_argument("cutWeight: weights are not square");
    for (std::size_t j = i + 1; j < part.size(); ++j) {
      if (part[i] != part[j]) cut += weights[i][j];
    }
  }
  return cut;
}

std::vector<int> metisPartition(const Weights& weights, int parts) {
  const std::size_t n = weights.size();
  if (parts < 2 || static_cast<std::size_t>(parts) > n)
    throw std::invalid_argument(
        fmt::format("metisPartition: {} parts of {} vertices (2 .. vertices)", parts, n));
  checkWeights(weights, 1);
  std::int64_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) total += weights[i][j];
  }
  if (total > kIdxMax || static_cast<std::int64_t>(n) * static_cast<std::int64_t>(n - 1) > kIdxMax)
    throw std::invalid_argument("metisPartition: the graph's edge weights overflow METIS's idx_t");
  // The complete graph in CSR form, no self loops.
  std::vector<idx_t> xadj, adjncy, adjwgt;
  xadj.reserve(n + 1);
  adjncy.reserve(n * (n - 1));
  adjwgt.reserve(n * (n - 1));
  xadj.push_back(0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      adjncy.push_back(static_cast<idx_t>(j));
      adjwgt.push_back(static_cast<idx_t>(weights[i][j]));
    }
    xadj.push_back(static_cast<idx_t>(adjncy.size()));
  }
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_NUMBERING] = 0;
  options[METIS_OPTION_SEED] = 1;  // deterministic
  idx_t vertices = static_cast<idx_t>(n), constraints = 1, nparts = static_cast<idx_t>(parts);
  idx_t objective = 0;
  std::vector<idx_t> part(n, 0);
  const int status = METIS_PartGraphKway(&vertices, &constraints, xadj.data(), adjncy.data(),
                                         nullptr, nullptr, adjwgt.data(), &nparts, nullptr, nullptr,
                                         options, &objective, part.data());
  if (status != METIS_OK)
    throw std::runtime_error(fmt::format("METIS_PartGraphKway failed ({})", status));
  std::vector<int> result(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (part[i] < 0 || part[i] >= nparts)
      throw std::runtime_error(fmt::format("METIS_PartGraphKway: bad part {}", part[i]));
    result[i] = static_cast<int>(part[i]);
  }
  return normalized(result);
}

std::vector<int> exhaustivePartition(const Weights& weights, int parts) {
  const std::size_t n = weights.size();
  if (parts < 1 || static_cast<std::size_t>(parts) > n || n > kExhaustiveLimit)
    throw std::invalid_argument(fmt::format(
        "exhaustivePartition: {} parts of {} vertices (1 .. vertices, at most {} vertices)", parts,
        n, kExhaustiveLimit));
  checkWeights(weights, 0);
  return Enumeration(weights, parts).run();
}

TeamPartition partitionUgvs(const UgvGraph& graph, int parts) {
  const std::size_t n = graph.size();
  const Weights weights = integerWeights(graph);
  TeamPartition result;
  // More teams than UGVs cannot all be manned: at most one team per UGV.
  parts = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(parts, 0)), n));
  if (parts <= 1) {
    result.team.assign(n, 0);
    result.teams = n == 0 ? 0 : 1;
    return result;
  }
  std::vector<int> team = metisPartition(weights, parts);
  result.metis_called = true;
  const bool metis_full = partCount(team) == parts;
  if (metis_full) result.metis_cut = cutWeight(weights, team);
  if (n <= static_cast<std::size_t>(kExhaustiveLimit)) {
    std::vector<int> best = exhaustivePartition(weights, parts);
    const std::int64_t best_cut = cutWeight(weights, best);
    if (!metis_full || best_cut < result.metis_cut) {
      team = std::move(best);
      result.metis_worse = true;
    }
  } else if (!metis_full) {
    fillEmptyParts(weights, parts, team);
  }
  result.cut = cutWeight(weights, team);
  result.teams = partCount(team);
  result.team = std::move(team);
  return result;
}

TeamPartition splitTeams(const UgvGraph& graph, double comm_range) {
  const std::vector<int> components = communicationComponents(graph, comm_range);
  const int parts =
      components.empty() ? 0 : *std::max_element(components.begin(), components.end()) + 1;
  TeamPartition result = partitionUgvs(graph, parts);
  if (result.teams < 2) return result;
  const std::size_t n = graph.size();
  bool separates = false;
  for (std::size_t i = 0; i < n && !separates; ++i) {
    for (std::size_t j = i + 1; j < n && !separates; ++j)
      separates = result.team[i] != result.team[j] && graph.distance[i][j] <= comm_range;
  }
  if (!separates) return result;
  result.team = components;
  result.teams = parts;
  result.cut = cutWeight(integerWeights(graph), components);
  result.from_components = true;
  return result;
}

}  // namespace ugvmav::planner
