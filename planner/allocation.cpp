#include "planner/allocation.hpp"
#include "world/numeric.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>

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

// One move of the greedy: agent takes target (or -1) with helper (or -1).
struct Move {
  double utility;
  int agent, target, helper;
};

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
  const int agents = static_cast<int>(instance.agents.size());
  const int targets = static_cast<int>(instance.targets.size());
  // Every move with its utility, best first (ties: agent, then target, then helper order).
  std::vector<Move> moves;
  for (int a = 0; a < agents; ++a) {
    const AllocationAgent& agent = instance.agents[static_cast<std::size_t>(a)];
    for (int j = 0; j < targets; ++j) {
      if (instance.targets[static_cast<std::size_t>(j)].mav != isMav(agent.role)) continue;
      const double d = instance.clampedDistance(a, j);
      if (!std::isfinite(d)) continue;
      const double utility = instance.targets[static_cast<std::size_t>(j)].gain / d;
      if (agent.role == AgentRole::PassiveMav && !instance.relaxed) {
        for (int u = 0; u < agents; ++u) {
          if (instance.agents[static_cast<std::size_t>(u)].role == AgentRole::Ugv)
            moves.push_back(Move{utility, a, j, u});
        }
      } else {
        moves.push_back(Move{utility, a, j, -1});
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
  std::stable_sort(moves.begin(), moves.end(),
                   [](const Move& a, const Move& b) { return a.utility > b.utility; });
  Allocation allocation = emptyAllocation(instance);
  std::vector<char> allotted(static_cast<std::size_t>(agents), 0);
  while (true) {
    bool taken = false;
    for (const Move& move : moves) {
      if (allotted[static_cast<std::size_t>(move.agent)] || move.utility <= 0.0) continue;
      allocation.target[static_cast<std::size_t>(move.agent)] = move.target;
      allocation.helper[static_cast<std::size_t>(move.agent)] = move.helper;
      if (check(instance, structure, allocation, true).empty()) {
        allotted[static_cast<std::size_t>(move.agent)] = 1;
        taken = true;
        break;
      }
      allocation.target[static_cast<std::size_t>(move.agent)] = -1;
      allocation.helper[static_cast<std::size_t>(move.agent)] = -1;
    }
    if (!taken) break;
  }
  allocation.status = "greedy";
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
