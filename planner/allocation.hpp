// Frontier allocation (the paper's Section III-C): one planning iteration's instance — agents,
// candidate targets, gains V, path lengths D, visibility pairs FF and CF, minimum distances — and
// its solvers: the integer program (GLPK, in allocation_ip.cpp), the greedy incremental baseline
// and a brute-force enumerator for tiny instances, with a checker of every constraint.
// docs/formulation.md writes out the program.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "world/settings.hpp"

namespace ugvmav::planner {

/// An agent's role this iteration.
enum class AgentRole { Ugv, ActiveMav, PassiveMav };

/// "ugv", "active_mav", "passive_mav".
const char* toString(AgentRole role);

/// One agent of the instance.
struct AllocationAgent {
  std::string name;
  AgentRole role = AgentRole::Ugv;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world, m
  /// A MAV's current partner (index into the agents, a UGV), or -1; a passive MAV follows it.
  int partner = -1;
  /// The routes allocator's commitment: the next target of the route this agent was given at
  /// its last iteration (world, m), when it had one.
  std::optional<Eigen::Vector2d> continuation;
};

/// One candidate target: a UGV target (set G) or a MAV target (set Q).
struct AllocationTarget {
  bool mav = false;  ///< false: G (UGV frontier); true: Q (passive MAV or MAV frontier)
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world, m
  double gain = 0.0;                                   ///< V(j), m²
};

/// One allocation instance. Distances in m; infinity (or any non-finite value) = unreachable,
/// and no variable exists for it.
struct AllocationInstance {
  std::vector<AllocationAgent> agents;
  std::vector<AllocationTarget> targets;
  /// D(a, j): path length of agent a to target j, agents x targets.
  std::vector<std::vector<double>> distance;
  /// D(u, m): path length of MAV m to UGV u, indexed [m][u] over the agents (only MAV rows and
  /// UGV columns are used: the cost of an active MAV joining u as its passive follower).
  std::vector<std::vector<double>> agent_distance;
  /// FF: (g, q) target pairs: a MAV at MAV target q is visible to a UGV standing at UGV target g.
  std::vector<std::pair<int, int>> ff;
  /// CF: (u, q): a MAV at MAV target q is visible to UGV u where it stands now.
  std::vector<std::pair<int, int>> cf;
  double min_distance_ugv = 1.0;  ///< C_G: allotted UGV targets at least this far apart, m
  double min_distance_mav = 1.0;  ///< C_Q: allotted MAV targets at least this far apart, m
  double distance_floor = 0.5;    ///< D is clamped below to this, m
  /// The gain of an active MAV's joining a UGV (the ha term is join_gain / D(u, m)), m²; the
  /// paper's objective has 1.
  double join_gain = 1.0;
  /// Relaxed (the paper's Fig. 4h-i): no heterogeneous couplings (no visibility constraints, no
  /// role changes), at most one target per agent, one agent per target, minimum distances.
  bool relaxed = false;

  static constexpr double kUnreachable = std::numeric_limits<double>::infinity();
  /// Throws std::invalid_argument naming the first inconsistency (sizes, indices, roles,
  /// partners, negative values).
  void validate() const;
  /// D(a, j) clamped below to distance_floor; infinity when unreachable.
  double clampedDistance(int agent, int target) const;
  /// The ha term's utility of active MAV `mav` joining UGV `ugv`: join_gain over their clamped
  /// path length, m² / m; 0 when unreachable.
  double joinUtility(int mav, int ugv) const;
};

/// What each agent does this iteration.
struct Allocation {
  /// Per agent: the target it goes to (index into targets), or -1 (stays: hovers, waits or
  /// follows its partner).
  std::vector<int> target;
  /// Per agent: for an active MAV, the UGV it joins as a passive follower (ha), or -1; for a
  /// passive MAV, the UGV that will observe it as it becomes active and flies to its target
  /// (hp), or -1; -1 for UGVs.
  std::vector<int> helper;
  /// The solver's outcome: "optimal", "fallback" (the IP ran out of budget or failed; this is
  /// the greedy allocation), "infeasible" (GLPK found the program infeasible, which staying
  /// everywhere rules out: a solver failure; also the greedy allocation), "greedy", "brute",
  /// "empty" (no variable at all).
  std::string status;
  double solve_ms = 0.0;  ///< wall-clock
  int nodes = 0;          ///< branch-and-bound nodes the IP used
  /// The routes allocator: per agent, the route it was given (indices into targets, the first
  /// one its target; empty when it has no target). Empty for the other allocators.
  std::vector<std::vector<int>> route;
};

/// An allocation where every agent stays.
Allocation emptyAllocation(const AllocationInstance& instance);

/// Eq. 6 at an allocation: Σ V/D over the agents sent to targets + Σ 1/D(u, m) over the MAVs that
/// become passive.
double objective(const AllocationInstance& instance, const Allocation& allocation);

/// Every constraint the allocation violates, one line each (empty: feasible). Throws
/// std::invalid_argument when the instance itself is invalid.
std::vector<std::string> violations(const AllocationInstance& instance,
                                    const Allocation& allocation);

/// Budgets of the integer program.
struct IpParams {
  int node_limit = 20000;   ///< branch-and-bound nodes, deterministic
  double time_limit = 2.0;  ///< s, wall-clock safety limit
  void validate() const;
};

/// The scene keys of the integer program (planner.ip).
const world::KeyTable<IpParams>& ipKeys();

/// The integer program, solved with GLPK (presolve on, messages off); on budget exhaustion or
/// failure the greedy allocation with status "fallback". `lp_file` (when not empty) receives the
/// model in CPLEX LP format.
Allocation solveIp(const AllocationInstance& instance, const IpParams& params = {},
                   const std::string& lp_file = "");

/// The optimum of the program's LP relaxation (every variable in [0, 1]): an upper bound of the
/// IP's objective, equal to it where the relaxation is integral (the relaxed program without
/// minimum distances is an assignment problem).
double lpRelaxationBound(const AllocationInstance& instance);

/// The greedy incremental baseline (Burgard et al. 2005): repeatedly the best remaining move
/// (agent to target, or role change) by the same utilities that keeps every constraint
/// satisfied, until no move remains.
Allocation solveGreedy(const AllocationInstance& instance);

/// How a route is valued: latency, Σ V(j_i) / D_i over its targets (D_i the path length to the
/// i-th along the route: gain early counts most); rate, Σ V(j_i) / D_k (the route's gain per
/// metre of its whole length). Both are the paper's V / D for a one-target route.
enum class RouteValue { Latency, Rate };

/// Settings of the routes allocator (planner.routes).
struct RoutesParams {
  RouteValue value = RouteValue::Latency;
  /// Targets per route, the first included (1: the paper's program, with no look-ahead).
  int length = 3;
  /// Per agent, routes of more than one target start at its this many best first targets (by
  /// V/D); every reachable target stays a one-target route of its own.
  int first_legs = 6;
  /// Routes per first target: the best second targets each route branches to.
  int branches = 2;
  /// A route's claim (the sum of its targets' V, m²) may exceed its first target's V only up to
  /// this times the fair share: the sum of V over the instance's targets of its kind (UGV or
  /// MAV) over the agents of that kind (work balance, as RACER's capacity).
  double balance = 1.0;
  /// Branch-and-bound nodes the routes' program may use before the routing heuristic decides
  /// (deterministic; small, so that an iteration's allocation stays within ~0.1 s).
  int node_limit = 50;
  /// Commitment: a route whose first target lies within the minimum distance of its agent's
  /// continuation (the next target of the route it was given before) has its value multiplied
  /// by 1 + commitment, so another route replaces it only when clearly better (0: off).
  double commitment = 0.0;
  void validate() const;
};

/// The scene keys of the routes allocator (planner.routes).
const world::KeyTable<RoutesParams>& routesKeys();

/// The estimated path length between targets j and l, m: the straight line or, where longer,
/// the difference of their path lengths from an agent that reaches both (a lower bound of the
/// path between them by the triangle inequality); infinity when no agent reaches both.
double legLength(const AllocationInstance& instance, int j, int l);

/// The routes of agent `agent` over its kind's targets, each a list of target indices (the first
/// its target this iteration): every reachable target alone, and from its `first_legs` best
/// first targets, `branches` routes each, extended one target at a time by the best V / arrival
/// distance among the targets it reaches that lie at least the minimum distance from every
/// target of the route so far, up to `length` targets and the balance cap. Deterministic order.
std::vector<std::vector<int>> agentRoutes(const AllocationInstance& instance, int agent,
                                          const RoutesParams& params);

/// A route's value for `agent` (RouteValue; path lengths along the route: to the first target
/// D(a, j_1), then legLength between targets, each clamped below to distance_floor); for a
/// one-target route the paper's V / D.
double routeValue(const AllocationInstance& instance, int agent, const std::vector<int>& route,
                  RouteValue kind = RouteValue::Latency);

/// The value the routes allocator gives the route: routeValue by params.value, times
/// 1 + params.commitment when the route continues the agent's previous one.
double committedRouteValue(const AllocationInstance& instance, int agent,
                           const std::vector<int>& route, const RoutesParams& params);

/// The routes allocator: the paper's program with its assignment variables over routes instead
/// of single targets (agentRoutes): one route per agent, each target on at most one chosen route,
/// the heterogeneous constraints and minimum distances over the routes' first targets, solved
/// with GLPK (Gomory cuts on) within params.node_limit nodes and ip.time_limit; when the budget
/// runs out, routesGreedy (status "fallback").
/// docs/formulation.md writes it out.
Allocation solveRoutes(const AllocationInstance& instance, const RoutesParams& params = {},
                       const IpParams& ip = {}, const std::string& lp_file = "");

/// The routing heuristic alone: greedy over the agents' routes by value, a route taken when its
/// agent is free, none of its targets is on a taken route and its first target keeps every
/// constraint; then the greedy allocation's role changes for the MAVs left (status "routes").
Allocation routesGreedy(const AllocationInstance& instance, const RoutesParams& params = {});
/// routesGreedy over routes already built (per agent, agentRoutes(instance, agent, params)).
Allocation routesGreedy(const AllocationInstance& instance, const RoutesParams& params,
                        const std::vector<std::vector<std::vector<int>>>& routes);

/// Enumerates every allocation of a tiny instance and returns a best one. Throws
/// std::invalid_argument when the instance has more than `max_allocations` allocations.
Allocation solveBrute(const AllocationInstance& instance, double max_allocations = 5e6);

}  // namespace ugvmav::planner
