#include "planner/allocation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <tuple>

#include "world/numeric.hpp"

namespace ugvmav::planner {
namespace {

// Index structures of an instance, built once per solve.
struct Structure {
  std::vector<std::vector<int>> ff_by_target;  // q -> the g with (g, q) in FF
  std::vector<std::vector<int>> cf_by_target;  // q -> the u with (u, q) in CF
  std::vector<std::vector<char>> cf;           // [u][q]
  std::vector<std::vector<int>> conflicts;     // j -> same-set targets closer than C
  std::vector<char> has_follower;              // per UGV: a passive MAV follows it now

  explicit Structure(const AllocationInstance& instance) {
    const std::size_t targets = instance.targets.size(), agents = instance.agents.size();
    ff_by_target.resize(targets);
    cf_by_target.resize(targets);
    cf.assign(agents, std::vector<char>(targets, 0));
    for (const auto& [g, q] : instance.ff) ff_by_target[static_cast<std::size_t>(q)].push_back(g);
    for (const auto& [u, q] : instance.cf) {
      if (!cf[static_cast<std::size_t>(u)][static_cast<std::size_t>(q)]) {
        cf[static_cast<std::size_t>(u)][static_cast<std::size_t>(q)] = 1;
        cf_by_target[static_cast<std::size_t>(q)].push_back(u);
      }
    }
    for (auto& list : ff_by_target) {
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    conflicts.resize(targets);
    for (std::size_t j = 0; j < targets; ++j) {
      for (std::size_t l = j + 1; l < targets; ++l) {
        const AllocationTarget &a = instance.targets[j], &b = instance.targets[l];
        if (a.mav != b.mav) continue;
        const double limit = a.mav ? instance.min_distance_mav : instance.min_distance_ugv;
        if ((a.position - b.position).norm() < limit) {
          conflicts[j].push_back(static_cast<int>(l));
          conflicts[l].push_back(static_cast<int>(j));
        }
      }
    }
    has_follower.assign(agents, 0);
    for (const AllocationAgent& agent : instance.agents) {
      if (agent.role == AgentRole::PassiveMav && agent.partner >= 0)
        has_follower[static_cast<std::size_t>(agent.partner)] = 1;
    }
  }
};

bool isMav(AgentRole role) { return role != AgentRole::Ugv; }

// Whether some UGV sees MAV target q: a UGV sent to a g with (g, q) in FF, or a UGV with (u, q)
// in CF that stays.
bool targetSeen(const AllocationInstance& instance, const Structure& structure,
                const std::vector<int>& target_agent, const Allocation& allocation, int q) {
  for (const int g : structure.ff_by_target[static_cast<std::size_t>(q)]) {
    if (target_agent[static_cast<std::size_t>(g)] >= 0) return true;
  }
  for (const int u : structure.cf_by_target[static_cast<std::size_t>(q)]) {
    if (allocation.target[static_cast<std::size_t>(u)] < 0) return true;
  }
  (void)instance;
  return false;
}

// Whether helper UGV u sees MAV target q (constraint 8).
bool helperSees(const AllocationInstance& instance, const Structure& structure,
                const Allocation& allocation, int u, int q) {
  const int g = allocation.target[static_cast<std::size_t>(u)];
  if (g < 0) return structure.cf[static_cast<std::size_t>(u)][static_cast<std::size_t>(q)] != 0;
  const auto& list = structure.ff_by_target[static_cast<std::size_t>(q)];
  (void)instance;
  return std::binary_search(list.begin(), list.end(), g);
}

std::vector<std::string> check(const AllocationInstance& instance, const Structure& structure,
                               const Allocation& allocation, bool stop_at_first) {
  std::vector<std::string> problems;
  auto fail = [&](std::string text) {
    problems.push_back(std::move(text));
    return stop_at_first;
  };
  const int agents = static_cast<int>(instance.agents.size());
  const int targets = static_cast<int>(instance.targets.size());
  if (static_cast<int>(allocation.target.size()) != agents ||
      static_cast<int>(allocation.helper.size()) != agents) {
    problems.push_back("allocation sizes differ from the agents");
    return problems;
  }
  std::vector<int> target_agent(static_cast<std::size_t>(targets), -1);
  std::vector<int> helps(static_cast<std::size_t>(agents), 0);
  for (int a = 0; a < agents; ++a) {
    const AllocationAgent& agent = instance.agents[static_cast<std::size_t>(a)];
    const int j = allocation.target[static_cast<std::size_t>(a)];
    const int h = allocation.helper[static_cast<std::size_t>(a)];
    if (j >= targets || j < -1) {
      if (fail(fmt::format("{}: target {} out of range", agent.name, j))) return problems;
      continue;
    }
    if (j >= 0) {
      if (instance.targets[static_cast<std::size_t>(j)].mav != isMav(agent.role) &&
          fail(fmt::format("{}: target {} is of the other kind", agent.name, j)))
        return problems;
      if (!std::isfinite(instance.clampedDistance(a, j)) &&
          fail(fmt::format("{}: target {} is unreachable", agent.name, j)))
        return problems;
      if (target_agent[static_cast<std::size_t>(j)] >= 0 &&
          fail(fmt::format("(2) target {} allotted twice", j)))
        return problems;
      target_agent[static_cast<std::size_t>(j)] = a;
    }
    if (h < -1 || h >= agents) {
      if (fail(fmt::format("{}: helper {} out of range", agent.name, h))) return problems;
      continue;
    }
    if (h >= 0) {
      if (instance.relaxed && fail(fmt::format("{}: role changes are off (relaxed)", agent.name)))
        return problems;
      if (agent.role == AgentRole::Ugv && fail(fmt::format("{}: a UGV has no helper", agent.name)))
        return problems;
      if (instance.agents[static_cast<std::size_t>(h)].role != AgentRole::Ugv &&
          fail(fmt::format("{}: helper {} is not a UGV", agent.name, h)))
        return problems;
      ++helps[static_cast<std::size_t>(h)];
    }
    if (agent.role == AgentRole::ActiveMav && h >= 0) {
      if (j >= 0 && fail(fmt::format("(3) {}: both a target and becoming passive", agent.name)))
        return problems;
      if (!std::isfinite(
              instance.agent_distance[static_cast<std::size_t>(a)][static_cast<std::size_t>(h)]) &&
          fail(fmt::format("{}: cannot reach UGV {}", agent.name, h)))
        return problems;
      if (structure.has_follower[static_cast<std::size_t>(h)] &&
          fail(fmt::format("(5) {}: UGV {} already has a passive MAV", agent.name, h)))
        return problems;
    }
    if (agent.role == AgentRole::PassiveMav && !instance.relaxed && (j >= 0) != (h >= 0) &&
        fail(fmt::format("(4) {}: a target needs exactly one helping UGV", agent.name)))
      return problems;
  }
  for (int u = 0; u < agents; ++u) {
    if (helps[static_cast<std::size_t>(u)] > 1 &&
        fail(fmt::format("(5) UGV {} helps {} transitions", u, helps[static_cast<std::size_t>(u)])))
      return problems;
  }
  if (!instance.relaxed) {
    for (int m = 0; m < agents; ++m) {
      if (!isMav(instance.agents[static_cast<std::size_t>(m)].role)) continue;
      const int q = allocation.target[static_cast<std::size_t>(m)];
      if (q < 0 || q >= targets) continue;  // out of range: reported above
      if (!targetSeen(instance, structure, target_agent, allocation, q) &&
          fail(fmt::format("(6/7) {}: no UGV sees target {}",
                           instance.agents[static_cast<std::size_t>(m)].name, q)))
        return problems;
      const int h = allocation.helper[static_cast<std::size_t>(m)];
      if (h >= agents ||
          (h >= 0 && instance.agents[static_cast<std::size_t>(h)].role != AgentRole::Ugv))
        continue;  // reported above
      if (instance.agents[static_cast<std::size_t>(m)].role == AgentRole::PassiveMav && h >= 0 &&
          !helperSees(instance, structure, allocation, h, q) &&
          fail(fmt::format("(8) {}: helper {} does not see target {}",
                           instance.agents[static_cast<std::size_t>(m)].name, h, q)))
        return problems;
    }
  }
  for (int j = 0; j < targets; ++j) {
    if (target_agent[static_cast<std::size_t>(j)] < 0) continue;
    for (const int l : structure.conflicts[static_cast<std::size_t>(j)]) {
      if (l > j && target_agent[static_cast<std::size_t>(l)] >= 0 &&
          fail(fmt::format("(9) targets {} and {} closer than the minimum distance", j, l)))
        return problems;
    }
  }
  return problems;
}

// One move of the greedy: agent takes target (or -1) with helper (or -1); for the routes
// heuristic, the route (index into the agent's routes, -1: the target alone) it takes.
struct Move {
  double utility;
  int agent, target, helper;
  int route = -1;
};

// The greedy over `moves` (sorted best first here, stably): repeatedly the first move of a free
// agent that keeps every constraint and whose route (routes[agent][move.route], when given)
// has no target on a route taken before, until no move remains.
Allocation greedyOverMoves(const AllocationInstance& instance, const Structure& structure,
                           std::vector<Move> moves,
                           const std::vector<std::vector<std::vector<int>>>* routes) {
  const int agents = static_cast<int>(instance.agents.size());
  std::stable_sort(moves.begin(), moves.end(),
                   [](const Move& a, const Move& b) { return a.utility > b.utility; });
  Allocation allocation = emptyAllocation(instance);
  if (routes) allocation.route.assign(static_cast<std::size_t>(agents), {});
  std::vector<char> allotted(static_cast<std::size_t>(agents), 0);
  std::vector<char> covered(instance.targets.size(), 0);
  auto routeOf = [&](const Move& move) -> const std::vector<int>* {
    if (!routes || move.route < 0) return nullptr;
    return &(*routes)[static_cast<std::size_t>(move.agent)][static_cast<std::size_t>(move.route)];
  };
  while (true) {
    bool taken = false;
    for (const Move& move : moves) {
      if (allotted[static_cast<std::size_t>(move.agent)] || move.utility <= 0.0) continue;
      const std::vector<int>* route = routeOf(move);
      if (route && std::any_of(route->begin(), route->end(),
                               [&](int j) { return covered[static_cast<std::size_t>(j)] != 0; }))
        continue;
      allocation.target[static_cast<std::size_t>(move.agent)] = move.target;
      allocation.helper[static_cast<std::size_t>(move.agent)] = move.helper;
      if (check(instance, structure, allocation, true).empty()) {
        allotted[static_cast<std::size_t>(move.agent)] = 1;
        if (route) {
          for (const int j : *route) covered[static_cast<std::size_t>(j)] = 1;
          allocation.route[static_cast<std::size_t>(move.agent)] = *route;
        } else if (move.target >= 0) {
          covered[static_cast<std::size_t>(move.target)] = 1;
        }
        taken = true;
        break;
      }
      allocation.target[static_cast<std::size_t>(move.agent)] = -1;
      allocation.helper[static_cast<std::size_t>(move.agent)] = -1;
    }
    if (!taken) break;
  }
  return allocation;
}

// Every move of the greedy with its utility (agent, then target, then helper order): with
// `routes`, each route of an agent (its value, first target and index) instead of each target.
std::vector<Move> allMoves(const AllocationInstance& instance, const Structure& structure,
                           const std::vector<std::vector<std::vector<int>>>* routes,
                           const RoutesParams& params = {}) {
  const int agents = static_cast<int>(instance.agents.size());
  const int targets = static_cast<int>(instance.targets.size());
  std::vector<Move> moves;
  for (int a = 0; a < agents; ++a) {
    const AllocationAgent& agent = instance.agents[static_cast<std::size_t>(a)];
    // (utility, first target, route index) of each way of the agent to a target.
    std::vector<std::tuple<double, int, int>> ways;
    if (routes) {
      const auto& list = (*routes)[static_cast<std::size_t>(a)];
      for (std::size_t k = 0; k < list.size(); ++k)
        ways.emplace_back(committedRouteValue(instance, a, list[k], params), list[k].front(),
                          static_cast<int>(k));
    } else {
      for (int j = 0; j < targets; ++j) {
        if (instance.targets[static_cast<std::size_t>(j)].mav != isMav(agent.role)) continue;
        const double d = instance.clampedDistance(a, j);
        if (!std::isfinite(d)) continue;
        ways.emplace_back(instance.targets[static_cast<std::size_t>(j)].gain / d, j, -1);
      }
    }
    for (const auto& [utility, j, route] : ways) {
      if (agent.role == AgentRole::PassiveMav && !instance.relaxed) {
        for (int u = 0; u < agents; ++u) {
          if (instance.agents[static_cast<std::size_t>(u)].role == AgentRole::Ugv)
            moves.push_back(Move{utility, a, j, u, route});
        }
      } else {
        moves.push_back(Move{utility, a, j, -1, route});
      }
    }
    if (agent.role == AgentRole::ActiveMav && !instance.relaxed) {
      for (int u = 0; u < agents; ++u) {
        const double d =
            instance.agent_distance[static_cast<std::size_t>(a)][static_cast<std::size_t>(u)];
        if (instance.agents[static_cast<std::size_t>(u)].role != AgentRole::Ugv ||
            !std::isfinite(d) || structure.has_follower[static_cast<std::size_t>(u)])
          continue;
        moves.push_back(Move{instance.joinUtility(a, u), a, -1, u});
      }
    }
  }
  return moves;
}

}  // namespace

const char* toString(AgentRole role) {
  switch (role) {
    case AgentRole::Ugv:
      return "ugv";
    case AgentRole::ActiveMav:
      return "active_mav";
    case AgentRole::PassiveMav:
      return "passive_mav";
  }
  return "?";
}

void AllocationInstance::validate() const {
  const std::size_t n = agents.size(), t = targets.size();
  if (distance.size() != n)
    throw std::invalid_argument(fmt::format("distance: {} rows for {} agents", distance.size(), n));
  for (std::size_t a = 0; a < n; ++a) {
    if (distance[a].size() != t)
      throw std::invalid_argument(
          fmt::format("distance[{}]: {} values for {} targets", a, distance[a].size(), t));
    for (const double d : distance[a]) {
      if (d < 0.0 || std::isnan(d))
        throw std::invalid_argument(fmt::format("distance[{}]: negative or NaN value", a));
    }
  }
  if (agent_distance.size() != n)
    throw std::invalid_argument(
        fmt::format("agent_distance: {} rows for {} agents", agent_distance.size(), n));
  for (std::size_t a = 0; a < n; ++a) {
    if (agent_distance[a].size() != n)
      throw std::invalid_argument(fmt::format("agent_distance[{}]: {} values for {} agents", a,
                                              agent_distance[a].size(), n));
    for (const double d : agent_distance[a]) {
      if (d < 0.0 || std::isnan(d))
        throw std::invalid_argument(fmt::format("agent_distance[{}]: negative or NaN value", a));
    }
  }
  for (std::size_t a = 0; a < n; ++a) {
    const AllocationAgent& agent = agents[a];
    if (agent.role == AgentRole::Ugv && agent.partner != -1)
      throw std::invalid_argument(
          fmt::format("agent {} ({}): a UGV has no partner", a, agent.name));
    if (agent.partner < -1 || agent.partner >= static_cast<int>(n) ||
        (agent.partner >= 0 &&
         agents[static_cast<std::size_t>(agent.partner)].role != AgentRole::Ugv))
      throw std::invalid_argument(
          fmt::format("agent {} ({}): partner must be a UGV's index", a, agent.name));
    if (agent.role == AgentRole::PassiveMav && agent.partner < 0)
      throw std::invalid_argument(
          fmt::format("agent {} ({}): a passive MAV follows a partner UGV", a, agent.name));
  }
  std::vector<int> followers(n, 0);
  for (const AllocationAgent& agent : agents) {
    if (agent.role == AgentRole::PassiveMav &&
        ++followers[static_cast<std::size_t>(agent.partner)] > 1)
      throw std::invalid_argument(
          fmt::format("agent {}: two passive MAVs follow one UGV",
                      agents[static_cast<std::size_t>(agent.partner)].name));
  }
  for (std::size_t j = 0; j < t; ++j) {
    if (!(targets[j].gain >= 0.0) || !std::isfinite(targets[j].gain))
      throw std::invalid_argument(fmt::format("target {}: gain must be finite and >= 0", j));
  }
  for (const auto& [g, q] : ff) {
    if (g < 0 || q < 0 || g >= static_cast<int>(t) || q >= static_cast<int>(t) ||
        targets[static_cast<std::size_t>(g)].mav || !targets[static_cast<std::size_t>(q)].mav)
      throw std::invalid_argument(
          fmt::format("ff ({}, {}): must pair a UGV target with a MAV target", g, q));
  }
  for (const auto& [u, q] : cf) {
    if (u < 0 || q < 0 || u >= static_cast<int>(n) || q >= static_cast<int>(t) ||
        agents[static_cast<std::size_t>(u)].role != AgentRole::Ugv ||
        !targets[static_cast<std::size_t>(q)].mav)
      throw std::invalid_argument(
          fmt::format("cf ({}, {}): must pair a UGV with a MAV target", u, q));
  }
  if (!(min_distance_ugv >= 0.0) || !(min_distance_mav >= 0.0) ||
      !std::isfinite(min_distance_ugv) || !std::isfinite(min_distance_mav))
    throw std::invalid_argument("min_distance: must be finite and >= 0");
  if (!(distance_floor > 0.0) || !std::isfinite(distance_floor))
    throw std::invalid_argument("distance_floor: must be finite and > 0");
  if (!(join_gain > 0.0) || !std::isfinite(join_gain))
    throw std::invalid_argument("join_gain: must be finite and > 0");
}

double AllocationInstance::clampedDistance(int agent, int target) const {
  const double d = distance[static_cast<std::size_t>(agent)][static_cast<std::size_t>(target)];
  if (!std::isfinite(d)) return kUnreachable;
  return std::max(d, distance_floor);
}

double AllocationInstance::joinUtility(int mav, int ugv) const {
  const double d = agent_distance[static_cast<std::size_t>(mav)][static_cast<std::size_t>(ugv)];
  if (!std::isfinite(d)) return 0.0;
  return join_gain / std::max(d, distance_floor);
}

Allocation emptyAllocation(const AllocationInstance& instance) {
  Allocation allocation;
  allocation.target.assign(instance.agents.size(), -1);
  allocation.helper.assign(instance.agents.size(), -1);
  allocation.status = "empty";
  return allocation;
}

double objective(const AllocationInstance& instance, const Allocation& allocation) {
  double value = 0.0;
  for (std::size_t a = 0; a < instance.agents.size(); ++a) {
    const int j = allocation.target[a];
    if (j >= 0) {
      value += instance.targets[static_cast<std::size_t>(j)].gain /
               instance.clampedDistance(static_cast<int>(a), j);
    } else if (instance.agents[a].role == AgentRole::ActiveMav && allocation.helper[a] >= 0) {
      value += instance.joinUtility(static_cast<int>(a), allocation.helper[a]);
    }
  }
  return value;
}

std::vector<std::string> violations(const AllocationInstance& instance,
                                    const Allocation& allocation) {
  instance.validate();
  const Structure structure(instance);
  return check(instance, structure, allocation, false);
}

const world::KeyTable<IpParams>& ipKeys() {
  using K = world::KeyMaker<IpParams>;
  using world::Range;
  static const world::KeyTable<IpParams> keys = {
      K::count("node_limit", Range::closed(1, 1e8),
               "the integer program's deterministic budget of branch-and-bound nodes",
               [](auto& s) -> auto& { return s.node_limit; }),
      K::number("time_limit", Range::closed(0.001, 3600), "s", "its wall-clock safety limit",
                [](auto& s) -> auto& { return s.time_limit; }),
  };
  return keys;
}

void IpParams::validate() const { world::checkKeyRanges(ipKeys(), *this, "planner.ip"); }

Allocation solveGreedy(const AllocationInstance& instance) {
  const auto start = std::chrono::steady_clock::now();
  instance.validate();
  const Structure structure(instance);
  Allocation allocation =
      greedyOverMoves(instance, structure, allMoves(instance, structure, nullptr), nullptr);
  allocation.status = "greedy";
  allocation.solve_ms = world::millisecondsSince(start);
  return allocation;
}

const world::KeyTable<RoutesParams>& routesKeys() {
  using K = world::KeyMaker<RoutesParams>;
  using world::Range;
  static const world::KeyTable<RoutesParams> keys = {
      K::choice(
          "value", {"latency", "rate"},
          "how a route is valued: latency (the sum over its targets of V over the path "
          "length to each) or rate (its targets' summed V over its whole length)",
          [](auto& s) -> auto& { return s.value; }),
      K::count(
          "length", Range::closed(1, 4),
          "targets per route of the routes allocator, the first included (1: no look-ahead)",
          [](auto& s) -> auto& { return s.length; }),
      K::count(
          "first_legs", Range::closed(1, 1000),
          "per agent, the best first targets (by V/D) that longer routes start from",
          [](auto& s) -> auto& { return s.first_legs; }),
      K::count(
          "branches", Range::closed(1, 10),
          "routes per first target: the best second targets each branches to",
          [](auto& s) -> auto& { return s.branches; }),
      K::count(
          "node_limit", Range::closed(1, 1e8),
          "branch-and-bound nodes the routes' program may use before the routing "
          "heuristic decides",
          [](auto& s) -> auto& { return s.node_limit; }),
      K::number(
          "commitment", Range::closed(0, 1e6), "",
          "a route that continues its agent's previous route (its first target within the "
          "minimum distance of that route's next target) has its value multiplied by 1 + "
          "this (0: off)",
          [](auto& s) -> auto& { return s.commitment; }),
      K::number(
          "balance", Range::closed(0, 1e6), "",
          "a route's claim (the sum of its targets' gains) may exceed its first target's "
          "gain only up to this times the fair share (its kind's total gain over its "
          "kind's agents)",
          [](auto& s) -> auto& { return s.balance; }),
  };
  return keys;
}

void RoutesParams::validate() const {
  world::checkKeyRanges(routesKeys(), *this, "planner.routes");
}

double legLength(const AllocationInstance& instance, int j, int l) {
  const AllocationTarget &a = instance.targets[static_cast<std::size_t>(j)],
                         &b = instance.targets[static_cast<std::size_t>(l)];
  bool reached = false;
  double length = (a.position - b.position).norm();
  for (std::size_t agent = 0; agent < instance.agents.size(); ++agent) {
    const double dj = instance.distance[agent][static_cast<std::size_t>(j)];
    const double dl = instance.distance[agent][static_cast<std::size_t>(l)];
    if (!std::isfinite(dj) || !std::isfinite(dl)) continue;
    reached = true;
    length = std::max(length, std::abs(dj - dl));
  }
  return reached ? length : AllocationInstance::kUnreachable;
}

double routeValue(const AllocationInstance& instance, int agent, const std::vector<int>& route,
                  RouteValue kind) {
  double value = 0.0, along = 0.0, claim = 0.0;
  for (std::size_t i = 0; i < route.size(); ++i) {
    const double next = along + (i == 0 ? instance.distance[static_cast<std::size_t>(agent)]
                                                           [static_cast<std::size_t>(route[0])]
                                        : legLength(instance, route[i - 1], route[i]));
    if (!std::isfinite(next)) break;
    along = next;
    const double gain = instance.targets[static_cast<std::size_t>(route[i])].gain;
    claim += gain;
    value += gain / std::max(along, instance.distance_floor);
  }
  return kind == RouteValue::Latency ? value : claim / std::max(along, instance.distance_floor);
}

double committedRouteValue(const AllocationInstance& instance, int agent,
                           const std::vector<int>& route, const RoutesParams& params) {
  const double value = routeValue(instance, agent, route, params.value);
  const AllocationAgent& self = instance.agents[static_cast<std::size_t>(agent)];
  if (params.commitment <= 0.0 || !self.continuation || route.empty()) return value;
  const AllocationTarget& first = instance.targets[static_cast<std::size_t>(route.front())];
  const double near = first.mav ? instance.min_distance_mav : instance.min_distance_ugv;
  return (first.position - *self.continuation).norm() <= near ? value * (1.0 + params.commitment)
                                                              : value;
}

std::vector<std::vector<int>> agentRoutes(const AllocationInstance& instance, int agent,
                                          const RoutesParams& params) {
  params.validate();
  const AllocationAgent& self = instance.agents[static_cast<std::size_t>(agent)];
  const bool mav = isMav(self.role);
  const int targets = static_cast<int>(instance.targets.size());
  const double spacing = mav ? instance.min_distance_mav : instance.min_distance_ugv;
  // The agent's reachable targets and its kind's fair share of the gain.
  std::vector<int> reachable;
  double total_gain = 0.0;
  for (int j = 0; j < targets; ++j) {
    const AllocationTarget& target = instance.targets[static_cast<std::size_t>(j)];
    if (target.mav != mav) continue;
    total_gain += target.gain;
    if (std::isfinite(instance.clampedDistance(agent, j))) reachable.push_back(j);
  }
  int kind_agents = 0;
  for (const AllocationAgent& other : instance.agents) kind_agents += isMav(other.role) == mav;
  const double fair_share = total_gain / std::max(kind_agents, 1);
  std::vector<std::vector<int>> routes;
  for (const int j : reachable) routes.push_back({j});
  if (params.length < 2) return routes;
  // The first legs, best V/D first (ties: index).
  std::vector<int> first = reachable;
  auto utility = [&](int j) {
    return instance.targets[static_cast<std::size_t>(j)].gain / instance.clampedDistance(agent, j);
  };
  std::stable_sort(first.begin(), first.end(),
                   [&](int a, int b) { return utility(a) > utility(b); });
  if (static_cast<int>(first.size()) > params.first_legs)
    first.resize(static_cast<std::size_t>(params.first_legs));
  // The targets that may follow `route` (arrival distance `along`), best V / arrival first.
  auto followers = [&](const std::vector<int>& route, double along, double claim) {
    std::vector<std::pair<double, int>> next;
    const double cap = std::max(instance.targets[static_cast<std::size_t>(route.front())].gain,
                                params.balance * fair_share);
    for (const int l : reachable) {
      const AllocationTarget& target = instance.targets[static_cast<std::size_t>(l)];
      if (target.gain <= 0.0 || claim + target.gain > cap) continue;
      bool apart = true;
      for (const int member : route) {
        apart =
            apart && (instance.targets[static_cast<std::size_t>(member)].position - target.position)
                             .norm() >= spacing;
      }
      if (!apart) continue;
      const double leg = legLength(instance, route.back(), l);
      if (!std::isfinite(leg)) continue;
      next.emplace_back(target.gain / std::max(along + leg, instance.distance_floor), l);
    }
    std::stable_sort(next.begin(), next.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    return next;
  };
  auto claimOf = [&](const std::vector<int>& route) {
    double claim = 0.0;
    for (const int j : route) claim += instance.targets[static_cast<std::size_t>(j)].gain;
    return claim;
  };
  auto alongOf = [&](const std::vector<int>& route) {
    double along =
        instance.distance[static_cast<std::size_t>(agent)][static_cast<std::size_t>(route.front())];
    for (std::size_t i = 1; i < route.size(); ++i)
      along += legLength(instance, route[i - 1], route[i]);
    return along;
  };
  for (const int j : first) {
    const std::vector<int> start = {j};
    const auto seconds = followers(start, alongOf(start), claimOf(start));
    const std::size_t branches =
        std::min(seconds.size(), static_cast<std::size_t>(params.branches));
    for (std::size_t b = 0; b < branches; ++b) {
      std::vector<int> route = {j, seconds[b].second};
      while (static_cast<int>(route.size()) < params.length) {
        const auto next = followers(route, alongOf(route), claimOf(route));
        if (next.empty()) break;
        route.push_back(next.front().second);
      }
      routes.push_back(std::move(route));
    }
  }
  return routes;
}

Allocation routesGreedy(const AllocationInstance& instance, const RoutesParams& params) {
  const auto start = std::chrono::steady_clock::now();
  instance.validate();
  params.validate();
  std::vector<std::vector<std::vector<int>>> routes;
  for (int a = 0; a < static_cast<int>(instance.agents.size()); ++a)
    routes.push_back(agentRoutes(instance, a, params));
  Allocation allocation = routesGreedy(instance, params, routes);
  allocation.solve_ms = world::millisecondsSince(start);
  return allocation;
}

Allocation routesGreedy(const AllocationInstance& instance, const RoutesParams& params,
                        const std::vector<std::vector<std::vector<int>>>& routes) {
  const auto start = std::chrono::steady_clock::now();
  const Structure structure(instance);
  Allocation allocation =
      greedyOverMoves(instance, structure, allMoves(instance, structure, &routes, params), &routes);
  allocation.status = "routes";
  allocation.solve_ms = world::millisecondsSince(start);
  return allocation;
}

Allocation solveBrute(const AllocationInstance& instance, double max_allocations) {
  const auto start = std::chrono::steady_clock::now();
  instance.validate();
  const Structure structure(instance);
  const int agents = static_cast<int>(instance.agents.size());
  const int targets = static_cast<int>(instance.targets.size());
  // Options per agent: (target, helper) pairs, "stay" first.
  std::vector<std::vector<std::pair<int, int>>> options(static_cast<std::size_t>(agents));
  double total = 1.0;
  for (int a = 0; a < agents; ++a) {
    const AllocationAgent& agent = instance.agents[static_cast<std::size_t>(a)];
    auto& list = options[static_cast<std::size_t>(a)];
    list.emplace_back(-1, -1);
    for (int j = 0; j < targets; ++j) {
      if (instance.targets[static_cast<std::size_t>(j)].mav != isMav(agent.role) ||
          !std::isfinite(instance.clampedDistance(a, j)))
        continue;
      if (agent.role == AgentRole::PassiveMav && !instance.relaxed) {
        for (int u = 0; u < agents; ++u) {
          if (instance.agents[static_cast<std::size_t>(u)].role == AgentRole::Ugv)
            list.emplace_back(j, u);
        }
      } else {
        list.emplace_back(j, -1);
      }
    }
    if (agent.role == AgentRole::ActiveMav && !instance.relaxed) {
      for (int u = 0; u < agents; ++u) {
        if (instance.agents[static_cast<std::size_t>(u)].role == AgentRole::Ugv &&
            std::isfinite(
                instance.agent_distance[static_cast<std::size_t>(a)][static_cast<std::size_t>(u)]))
          list.emplace_back(-1, u);
      }
    }
    total *= static_cast<double>(list.size());
  }
  if (total > max_allocations)
    throw std::invalid_argument(
        fmt::format("brute force: {:.3g} allocations, more than {:.3g}", total, max_allocations));
  Allocation current = emptyAllocation(instance), best = current;
  double best_value = -1.0;
  std::vector<char> taken(static_cast<std::size_t>(targets), 0);
  std::function<void(int)> visit = [&](int a) {
    if (a == agents) {
      if (!check(instance, structure, current, true).empty()) return;
      const double value = objective(instance, current);
      if (value > best_value + 1e-12) {
        best_value = value;
        best = current;
      }
      return;
    }
    for (const auto& [j, h] : options[static_cast<std::size_t>(a)]) {
      // Prune what can only get worse: a taken target or a conflict with one.
      if (j >= 0) {
        if (taken[static_cast<std::size_t>(j)]) continue;
        bool conflict = false;
        for (const int l : structure.conflicts[static_cast<std::size_t>(j)])
          conflict = conflict || taken[static_cast<std::size_t>(l)];
        if (conflict) continue;
        taken[static_cast<std::size_t>(j)] = 1;
      }
      current.target[static_cast<std::size_t>(a)] = j;
      current.helper[static_cast<std::size_t>(a)] = h;
      visit(a + 1);
      if (j >= 0) taken[static_cast<std::size_t>(j)] = 0;
    }
    current.target[static_cast<std::size_t>(a)] = -1;
    current.helper[static_cast<std::size_t>(a)] = -1;
  };
  visit(0);
  best.status = "brute";
  best.solve_ms = world::millisecondsSince(start);
  return best;
}

}  // namespace ugvmav::planner
