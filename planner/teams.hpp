// Teams for distributed exploration (the paper's Section IV): the graph of the UGVs (edge weight
// w_ij = e^(-d_ij), Eqs. 9-10), the spread D = Σ d_ij (Eq. 11), the communication graph
// (d_ij <= comm_range) and its components, and the k-way partition of the UGVs into teams
// (METIS_PartGraphKway, checked against exhaustive enumeration on small graphs).
// METIS types stay in teams.cpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "planner/distance_field.hpp"
#include "planner/occupancy_grid.hpp"
#include "world/settings.hpp"

namespace ugvmav::planner {

/// Distributed-mode settings (the scene's planner keys distributed, comm_range,
/// partition_threshold, max_ugv_distance, merge_on_meet). Lengths in m.
struct TeamParams {
  /// Off: one team of every agent with one map (the paper's centralized formulation).
  bool distributed = false;
  /// Two UGVs can talk while d_ij <= comm_range.
  double comm_range = 8.0;
  /// The UGVs are partitioned when D = Σ_{i<j} d_ij exceeds this and the communication graph
  /// has two or more components.
  double partition_threshold = 8.0;
  /// d_ij of two UGVs with no known path between them on the map (it counts in D as well).
  double max_ugv_distance = 100.0;
  /// Teams whose UGVs come within comm_range of each other merge their maps and become one.
  bool merge_on_meet = true;
  /// Throws std::invalid_argument naming the setting.
  void validate() const;
};

/// The scene keys of distributed exploration (below planner:).
const world::KeyTable<TeamParams>& teamKeys();

/// The complete graph of the UGVs: d_ij (m) and whether i and j see each other on the map.
struct UgvGraph {
  std::vector<Eigen::Vector2d> positions;     ///< world, m
  std::vector<std::vector<double>> distance;  ///< d_ij, m (symmetric, 0 on the diagonal)
  std::vector<std::vector<char>> visible;     ///< vib_ij
  std::size_t size() const { return positions.size(); }
  /// D = Σ_{i<j} d_ij, m (each unordered pair once).
  double spread() const;
};

/// Whether the straight segment between two floor points crosses no occupied and no unknown
/// cell of `grid` (cells within `end_clearance` m of either end are not looked at: a robot's
/// body leaves its own cells unknown to the others' LRFs).
bool lineOfSight(const OccupancyGrid& grid, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                 double end_clearance = 0.3);

/// The UGV graph of these positions (world, m): d_ij = |v_i - v_j| when they see each other on
/// `grid` (lineOfSight), else the path length over `space` (a DistanceField from v_i), else
/// `max_distance` when `space` has no path (a path longer than `max_distance` counts as
/// `max_distance` too). d_ij is made symmetric with the smaller of the two directions' path
/// lengths. Throws std::invalid_argument unless max_distance is positive and finite.
UgvGraph ugvGraph(const OccupancyGrid& grid, const PlanningGrid& space,
                  const std::vector<Eigen::Vector2d>& positions, double max_distance);

/// The paper's edge weight of a distance: e^(-d).
double edgeWeight(double distance);

/// The connected components of the communication graph (an edge where d_ij <= comm_range):
/// per UGV its component, numbered 0, 1, ... in order of each component's first UGV.
std::vector<int> communicationComponents(const UgvGraph& graph, double comm_range);

/// The integer edge weights METIS gets (32-bit idx_t in Debian): w_ij = e^(-d_ij) scaled by
/// S = floor((2^31 - 1) / (2 · pairs)) (so that any sum of edge weights fits in 32 bits), rounded,
/// clamped to [1, S]. Symmetric, 0 on the diagonal.
std::vector<std::vector<std::int64_t>> integerWeights(const UgvGraph& graph);

/// Σ of weights[i][j] over the pairs i < j with part[i] != part[j].
std::int64_t cutWeight(const std::vector<std::vector<std::int64_t>>& weights,
                       const std::vector<int>& part);

/// METIS_PartGraphKway of the complete graph with these weights into `parts` parts (fixed METIS
/// seed: deterministic), parts numbered 0.. in order of their first vertex (fewer than `parts`
/// of them when METIS leaves a part empty, as 5.1's k-way often does when there are fewer than
/// about 2 · parts vertices). Throws std::invalid_argument when parts < 2 or parts > vertices
/// (METIS 5.1 crashes for one part; it is never called then) or the weights are not symmetric
/// with off-diagonal entries in [1, 2^31 - 1] summing to at most 2^31 - 1, std::runtime_error
/// when METIS fails.
std::vector<int> metisPartition(const std::vector<std::vector<std::int64_t>>& weights, int parts);

/// The partition into exactly `parts` non-empty parts with the least cut, by enumerating every
/// one (restricted growth strings; the first found wins ties), numbered 0.. in order of their
/// first vertex. Throws std::invalid_argument when parts < 1, parts > vertices, vertices >
/// kExhaustiveLimit or the weights are not symmetric and non-negative.
std::vector<int> exhaustivePartition(const std::vector<std::vector<std::int64_t>>& weights,
                                     int parts);
inline constexpr int kExhaustiveLimit = 10;

/// A partition of the UGVs into teams.
struct TeamPartition {
  std::vector<int> team;        ///< per UGV, teams numbered 0.. in order of their first UGV
  int teams = 1;                ///< how many (0 for no UGVs)
  std::int64_t cut = 0;         ///< cut weight of `team` (integer weights)
  bool metis_called = false;    ///< METIS ran (parts >= 2)
  std::int64_t metis_cut = -1;  ///< its cut (-1 when not called or it left a part empty)
  bool metis_worse = false;     ///< the exhaustive optimum had a lower cut and was kept
  /// splitTeams: the partition separated two UGVs that can talk, and the communication
  /// components were taken instead.
  bool from_components = false;
};

/// The UGVs in `parts` teams (clamped to the number of UGVs: at most one team per UGV): one team
/// (METIS not called) when that is <= 1; else METIS, and for at most kExhaustiveLimit UGVs also
/// the exhaustive optimum, keeping the lower cut (METIS's result when it is as good; a METIS
/// result with an empty part counts as worse). For more UGVs an empty METIS part gets the UGV
/// whose move there adds the least cut, so that there are always exactly that many teams.
TeamPartition partitionUgvs(const UgvGraph& graph, int parts);

/// The teams of dispersed UGVs: k = the number of communication components (d_ij <=
/// comm_range), partitionUgvs into k parts; when that least cut separates two UGVs that can talk
/// (they would merge again at once: a minimum cut need not follow the components), the
/// components themselves, with from_components set and their cut. One team when k = 1.
TeamPartition splitTeams(const UgvGraph& graph, double comm_range);

}  // namespace ugvmav::planner
