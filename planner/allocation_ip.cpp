// The integer program of the allocation, built and solved with GLPK (GLPK types stay here).
#include <fmt/format.h>
#include <glpk.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <system_error>

#include "planner/allocation.hpp"
#include "world/atomic_file.hpp"
#include "world/numeric.hpp"

namespace ugvmav::planner {
namespace {

enum class Family { X, Y, Z, Ha, Hp };

struct Column {
  Family family;
  int agent;  // the UGV for x; the MAV for y, z, ha, hp
  int other;  // the target for x, y, z (the route's first); the UGV for ha, hp
  double cost;
  std::vector<int> route;  // x, y, z: the targets it covers, `other` first
};

// The model in GLPK's sparse form, rows and columns 1-based.
class Model {
 public:
  Model() {
    problem_ = glp_create_prob();
    glp_set_obj_dir(problem_, GLP_MAX);
    glp_set_prob_name(problem_, "ugvmav_allocation");
  }
  ~Model() { glp_delete_prob(problem_); }
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  int addColumn(Family family, int agent, int other, double cost, const std::string& name,
                std::vector<int> route = {}) {
    const int j = glp_add_cols(problem_, 1);
    glp_set_col_name(problem_, j, name.c_str());
    glp_set_col_kind(problem_, j, GLP_BV);
    glp_set_obj_coef(problem_, j, cost);
    columns_.push_back(Column{family, agent, other, cost, std::move(route)});
    return j;
  }
  // A row: sum of coefficient * column <= upper (or == upper when equal).
  void addRow(const std::string& name, const std::vector<std::pair<int, double>>& terms,
              double upper, bool equal = false) {
    if (terms.empty()) return;
    const int i = glp_add_rows(problem_, 1);
    glp_set_row_name(problem_, i, name.c_str());
    glp_set_row_bnds(problem_, i, equal ? GLP_FX : GLP_UP, upper, upper);
    // Merge repeated columns.
    std::map<int, double> merged;
    for (const auto& [column, coefficient] : terms) merged[column] += coefficient;
    for (const auto& [column, coefficient] : merged) {
      if (coefficient == 0.0) continue;
      rows_.push_back(i);
      cols_.push_back(column);
      values_.push_back(coefficient);
    }
  }
  void load() {
    std::vector<int> ia(1, 0), ja(1, 0);
    std::vector<double> ar(1, 0.0);
    ia.insert(ia.end(), rows_.begin(), rows_.end());
    ja.insert(ja.end(), cols_.begin(), cols_.end());
    ar.insert(ar.end(), values_.begin(), values_.end());
    glp_load_matrix(problem_, static_cast<int>(rows_.size()), ia.data(), ja.data(), ar.data());
  }
  glp_prob* problem() { return problem_; }
  const std::vector<Column>& columns() const { return columns_; }

 private:
  glp_prob* problem_;
  std::vector<Column> columns_;
  std::vector<int> rows_, cols_;
  std::vector<double> values_;
};

struct Budget {
  int node_limit = 0;
  int nodes = 0;
  bool stopped = false;
};

void budgetCallback(glp_tree* tree, void* info) {
  auto* budget = static_cast<Budget*>(info);
  int active = 0, current = 0, total = 0;
  glp_ios_tree_size(tree, &active, &current, &total);
  budget->nodes = total;
  if (total > budget->node_limit && !budget->stopped) {
    budget->stopped = true;
    glp_ios_terminate(tree);
  }
}

// Builds the columns and rows of the program into `model`; false when it has no column. With
// `routes` (per agent, its routes: agentRoutes), the assignment columns are the agents' routes,
// each target on at most one chosen route; without, one column per agent and target (the
// paper's program).
bool buildModel(const AllocationInstance& instance, Model& model,
                const std::vector<std::vector<std::vector<int>>>* routes = nullptr,
                const RoutesParams& params = {}) {
  const int agents = static_cast<int>(instance.agents.size());
  const int targets = static_cast<int>(instance.targets.size());
  const bool full = !instance.relaxed;
  auto role = [&](int a) { return instance.agents[static_cast<std::size_t>(a)].role; };
  auto mavTarget = [&](int j) { return instance.targets[static_cast<std::size_t>(j)].mav; };
  // Columns. assign[a][j]: the x/y/z columns of agent a whose (first) target is j.
  std::vector<std::vector<std::vector<int>>> assign(
      static_cast<std::size_t>(agents),
      std::vector<std::vector<int>>(static_cast<std::size_t>(targets)));
  // cover[j]: the columns whose route holds target j.
  std::vector<std::vector<int>> cover(static_cast<std::size_t>(targets));
  std::vector<std::vector<int>> ha(static_cast<std::size_t>(agents),
                                   std::vector<int>(static_cast<std::size_t>(agents), 0));
  std::vector<std::vector<int>> hp = ha;  // [m][u]
  std::vector<char> has_follower(static_cast<std::size_t>(agents), 0);
  for (int a = 0; a < agents; ++a) {
    if (role(a) == AgentRole::PassiveMav)
      has_follower[static_cast<std::size_t>(instance.agents[static_cast<std::size_t>(a)].partner)] =
          1;
  }
  for (int a = 0; a < agents; ++a) {
    const bool mav = role(a) != AgentRole::Ugv;
    const Family family = role(a) == AgentRole::Ugv         ? Family::X
                          : role(a) == AgentRole::ActiveMav ? Family::Y
                                                            : Family::Z;
    const char* letter = family == Family::X ? "x" : family == Family::Y ? "y" : "z";
    if (routes) {
      const auto& list = (*routes)[static_cast<std::size_t>(a)];
      for (std::size_t k = 0; k < list.size(); ++k) {
        const std::vector<int>& route = list[k];
        const int j = route.front();
        const int col =
            model.addColumn(family, a, j, committedRouteValue(instance, a, route, params),
                            fmt::format("{}_a{}_t{}_r{}", letter, a, j, k), route);
        assign[static_cast<std::size_t>(a)][static_cast<std::size_t>(j)].push_back(col);
        for (const int l : route) cover[static_cast<std::size_t>(l)].push_back(col);
      }
      continue;
    }
    for (int j = 0; j < targets; ++j) {
      if (mavTarget(j) != mav) continue;
      const double d = instance.clampedDistance(a, j);
      if (!std::isfinite(d)) continue;
      const int col =
          model.addColumn(family, a, j, instance.targets[static_cast<std::size_t>(j)].gain / d,
                          fmt::format("{}_a{}_t{}", letter, a, j), {j});
      assign[static_cast<std::size_t>(a)][static_cast<std::size_t>(j)].push_back(col);
      cover[static_cast<std::size_t>(j)].push_back(col);
    }
  }
  if (full) {
    for (int m = 0; m < agents; ++m) {
      for (int u = 0; u < agents; ++u) {
        if (role(u) != AgentRole::Ugv) continue;
        if (role(m) == AgentRole::ActiveMav) {
          const double d =
              instance.agent_distance[static_cast<std::size_t>(m)][static_cast<std::size_t>(u)];
          if (!std::isfinite(d) || has_follower[static_cast<std::size_t>(u)]) continue;
          ha[static_cast<std::size_t>(m)][static_cast<std::size_t>(u)] = model.addColumn(
              Family::Ha, m, u, instance.joinUtility(m, u), fmt::format("ha_u{}_m{}", u, m));
        } else if (role(m) == AgentRole::PassiveMav) {
          hp[static_cast<std::size_t>(m)][static_cast<std::size_t>(u)] =
              model.addColumn(Family::Hp, m, u, 0.0, fmt::format("hp_u{}_m{}", u, m));
        }
      }
    }
  }
  if (model.columns().empty()) return false;

  using Terms = std::vector<std::pair<int, double>>;
  // The x/y/z columns of agent a with (first) target j.
  auto column = [&](int a, int j) -> const std::vector<int>& {
    return assign[static_cast<std::size_t>(a)][static_cast<std::size_t>(j)];
  };
  auto addIf = [](Terms& terms, int col, double coefficient) {
    if (col != 0) terms.emplace_back(col, coefficient);
  };
  auto addAll = [](Terms& terms, const std::vector<int>& cols, double coefficient) {
    for (const int col : cols) terms.emplace_back(col, coefficient);
  };
  // (1) one target per UGV; (3) active MAV outcome; (4) passive MAV outcome.
  for (int a = 0; a < agents; ++a) {
    Terms terms;
    for (int j = 0; j < targets; ++j) addAll(terms, column(a, j), 1.0);
    if (role(a) == AgentRole::Ugv) {
      model.addRow(fmt::format("one_target_a{}", a), terms, 1.0);
    } else if (role(a) == AgentRole::ActiveMav) {
      for (int u = 0; u < agents; ++u)
        addIf(terms, ha[static_cast<std::size_t>(a)][static_cast<std::size_t>(u)], 1.0);
      model.addRow(fmt::format("active_outcome_a{}", a), terms, 1.0);
    } else {
      model.addRow(fmt::format("passive_target_a{}", a), terms, 1.0);
      if (full) {
        Terms balance;
        for (int u = 0; u < agents; ++u)
          addIf(balance, hp[static_cast<std::size_t>(a)][static_cast<std::size_t>(u)], 1.0);
        for (const auto& [col, coefficient] : terms) balance.emplace_back(col, -coefficient);
        model.addRow(fmt::format("passive_helper_a{}", a), balance, 0.0, true);
      }
    }
  }
  // (2) one agent per target (Eq. 8); with routes, each target on at most one chosen route.
  for (int j = 0; j < targets; ++j) {
    Terms terms;
    addAll(terms, cover[static_cast<std::size_t>(j)], 1.0);
    model.addRow(fmt::format("one_agent_t{}", j), terms, 1.0);
  }
  // Sum of x[u, g] over g, per UGV, as terms with a coefficient.
  auto ugvMoves = [&](int u, double coefficient, Terms& terms) {
    for (int g = 0; g < targets; ++g) addAll(terms, column(u, g), coefficient);
  };
  std::vector<std::vector<int>> ff_by_target(static_cast<std::size_t>(targets));
  for (const auto& [g, q] : instance.ff) ff_by_target[static_cast<std::size_t>(q)].push_back(g);
  std::vector<std::vector<char>> cf(static_cast<std::size_t>(agents),
                                    std::vector<char>(static_cast<std::size_t>(targets), 0));
  for (const auto& [u, q] : instance.cf)
    cf[static_cast<std::size_t>(u)][static_cast<std::size_t>(q)] = 1;
  if (full) {
    // (5) a UGV helps at most one transition.
    for (int u = 0; u < agents; ++u) {
      if (role(u) != AgentRole::Ugv) continue;
      Terms terms;
      for (int m = 0; m < agents; ++m) {
        addIf(terms, ha[static_cast<std::size_t>(m)][static_cast<std::size_t>(u)], 1.0);
        addIf(terms, hp[static_cast<std::size_t>(m)][static_cast<std::size_t>(u)], 1.0);
      }
      model.addRow(fmt::format("one_transition_u{}", u), terms, 1.0);
    }
    // (6) and (7): a MAV takes q only if some UGV sees it there. Moving the constant of
    // Σ_{(u,q)∈CF} (1 − Σ_g x[u,g]) to the right side.
    for (int q = 0; q < targets; ++q) {
      if (!mavTarget(q)) continue;
      for (const AgentRole mav_role : {AgentRole::ActiveMav, AgentRole::PassiveMav}) {
        Terms terms;
        for (int m = 0; m < agents; ++m) {
          if (role(m) == mav_role) addAll(terms, column(m, q), 1.0);
        }
        if (terms.empty()) continue;
        for (const int g : ff_by_target[static_cast<std::size_t>(q)]) {
          for (int u = 0; u < agents; ++u) addAll(terms, column(u, g), -1.0);
        }
        double constant = 0.0;
        for (int u = 0; u < agents; ++u) {
          if (!cf[static_cast<std::size_t>(u)][static_cast<std::size_t>(q)]) continue;
          constant += 1.0;
          ugvMoves(u, 1.0, terms);
        }
        model.addRow(fmt::format("{}_visible_t{}",
                                 mav_role == AgentRole::ActiveMav ? "active" : "passive", q),
                     terms, constant);
      }
    }
    // (8) the helper sees the MAV it helps: hp[u,m] + z[m,q] <= 1 + Σ_{(g,q)∈FF} x[u,g] +
    // [(u,q)∈CF] (1 − Σ_g x[u,g]).
    for (int m = 0; m < agents; ++m) {
      if (role(m) != AgentRole::PassiveMav) continue;
      for (int u = 0; u < agents; ++u) {
        const int help = hp[static_cast<std::size_t>(m)][static_cast<std::size_t>(u)];
        if (help == 0) continue;
        bool u_moves = false;
        for (int g = 0; g < targets; ++g) u_moves = u_moves || !column(u, g).empty();
        for (int q = 0; q < targets; ++q) {
          const std::vector<int>& go = column(m, q);
          if (go.empty()) continue;
          const bool sees_now = cf[static_cast<std::size_t>(u)][static_cast<std::size_t>(q)] != 0;
          if (sees_now && !u_moves) continue;  // the right side is 2: never binds
          Terms terms = {{help, 1.0}};
          addAll(terms, go, 1.0);  // one route per agent: at most one of them is 1
          for (const int g : ff_by_target[static_cast<std::size_t>(q)])
            addAll(terms, column(u, g), -1.0);
          if (sees_now) ugvMoves(u, 1.0, terms);
          model.addRow(fmt::format("helper_sees_u{}_m{}_t{}", u, m, q), terms,
                       sees_now ? 2.0 : 1.0);
        }
      }
    }
  }
  // (9) minimum distance between allotted targets: every conflicting pair (closer than C, same
  // set) is covered by a clique row — at most one allotted target in a set of mutually
  // conflicting ones — which says the same for binary variables as the pair rows and gives a
  // tighter LP relaxation. Cliques are grown greedily in index order.
  std::vector<std::vector<char>> conflict(static_cast<std::size_t>(targets),
                                          std::vector<char>(static_cast<std::size_t>(targets), 0));
  for (int j = 0; j < targets; ++j) {
    for (int l = j + 1; l < targets; ++l) {
      const AllocationTarget &a = instance.targets[static_cast<std::size_t>(j)],
                             &b = instance.targets[static_cast<std::size_t>(l)];
      if (a.mav != b.mav) continue;
      const double limit = a.mav ? instance.min_distance_mav : instance.min_distance_ugv;
      if ((a.position - b.position).norm() >= limit) continue;
      conflict[static_cast<std::size_t>(j)][static_cast<std::size_t>(l)] = 1;
      conflict[static_cast<std::size_t>(l)][static_cast<std::size_t>(j)] = 1;
    }
  }
  std::vector<std::vector<char>> uncovered = conflict;  // pairs no clique row covers yet
  int cliques = 0;
  for (int j = 0; j < targets; ++j) {
    for (int l = j + 1; l < targets; ++l) {
      if (!uncovered[static_cast<std::size_t>(j)][static_cast<std::size_t>(l)]) continue;
      std::vector<int> clique = {j, l};
      for (int k = 0; k < targets; ++k) {
        if (k == j || k == l) continue;
        bool joins = true;
        for (const int member : clique)
          joins = joins && conflict[static_cast<std::size_t>(k)][static_cast<std::size_t>(member)];
        if (joins) clique.push_back(k);
      }
      Terms terms;
      for (const int member : clique) {
        for (const int other : clique)
          uncovered[static_cast<std::size_t>(member)][static_cast<std::size_t>(other)] = 0;
        for (int agent = 0; agent < agents; ++agent) addAll(terms, column(agent, member), 1.0);
      }
      model.addRow(fmt::format("apart_c{}", cliques++), terms, 1.0);
    }
  }
  model.load();
  return true;
}

}  // namespace

namespace {

// Solves the program (over `routes` when given) under `params`' budgets; on failure the
// `fallback` allocation with its status replaced.
Allocation solveModel(const AllocationInstance& instance, const IpParams& params,
                      const std::string& lp_file,
                      const std::vector<std::vector<std::vector<int>>>* routes,
                      const RoutesParams& routes_params,
                      const std::function<Allocation()>& fallback_allocation) {
  const auto start = std::chrono::steady_clock::now();
  glp_term_out(GLP_OFF);
  Model model;
  Allocation allocation = emptyAllocation(instance);
  if (routes) allocation.route.assign(instance.agents.size(), {});
  if (!buildModel(instance, model, routes, routes_params)) {
    allocation.solve_ms = world::millisecondsSince(start);
    return allocation;  // status "empty"
  }
  if (!lp_file.empty()) {
    world::writeFileAtomicallyWith(lp_file, [&](const std::filesystem::path& temporary) {
      return glp_write_lp(model.problem(), nullptr, temporary.c_str()) == 0;
    });
  }

  glp_iocp parameters;
  glp_init_iocp(&parameters);
  parameters.presolve = GLP_ON;
  parameters.msg_lev = GLP_MSG_OFF;
  parameters.tm_lim = static_cast<int>(std::ceil(params.time_limit * 1000.0));
  Budget budget;
  budget.node_limit = params.node_limit;
  parameters.cb_func = budgetCallback;
  parameters.cb_info = &budget;
  // The routes' program has many overlapping columns and a weak LP relaxation; Gomory's mixed
  // integer cuts close most of it at the root (on 48 office_2 instances of 4 pairs: p95 of the
  // solve 302 -> 46 ms).
  if (routes) parameters.gmi_cuts = GLP_ON;
  const int result = glp_intopt(model.problem(), &parameters);
  const int status = glp_mip_status(model.problem());
  if (result != 0 || status != GLP_OPT) {
    Allocation fallback = fallback_allocation();
    // Staying is always feasible, so GLPK calling the program infeasible is a failure of its
    // own; it is reported as such (and the greedy allocation used all the same).
    fallback.status = (result == GLP_ENOPFS || status == GLP_NOFEAS) ? "infeasible" : "fallback";
    fallback.nodes = budget.nodes;
    fallback.solve_ms = world::millisecondsSince(start);
    return fallback;
  }
  const std::vector<Column>& columns = model.columns();
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (glp_mip_col_val(model.problem(), static_cast<int>(k) + 1) < 0.5) continue;
    const Column& c = columns[k];
    switch (c.family) {
      case Family::X:
      case Family::Y:
      case Family::Z:
        allocation.target[static_cast<std::size_t>(c.agent)] = c.other;
        if (routes) allocation.route[static_cast<std::size_t>(c.agent)] = c.route;
        break;
      case Family::Ha:
      case Family::Hp:
        allocation.helper[static_cast<std::size_t>(c.agent)] = c.other;
        break;
    }
  }
  allocation.status = "optimal";
  allocation.nodes = budget.nodes;
  allocation.solve_ms = world::millisecondsSince(start);
  return allocation;
}

}  // namespace

Allocation solveIp(const AllocationInstance& instance, const IpParams& params,
                   const std::string& lp_file) {
  instance.validate();
  params.validate();
  return solveModel(instance, params, lp_file, nullptr, RoutesParams{},
                    [&] { return solveGreedy(instance); });
}

Allocation solveRoutes(const AllocationInstance& instance, const RoutesParams& params,
                       const IpParams& ip, const std::string& lp_file) {
  // (ip's node limit is not used: the routes have their own, params.node_limit.)
  instance.validate();
  params.validate();
  ip.validate();
  std::vector<std::vector<std::vector<int>>> routes;
  for (int a = 0; a < static_cast<int>(instance.agents.size()); ++a)
    routes.push_back(agentRoutes(instance, a, params));
  IpParams budget = ip;
  budget.node_limit = params.node_limit;
  return solveModel(instance, budget, lp_file, &routes, params,
                    [&] { return routesGreedy(instance, params, routes); });
}

double lpRelaxationBound(const AllocationInstance& instance) {
  instance.validate();
  glp_term_out(GLP_OFF);
  Model model;
  if (!buildModel(instance, model)) return 0.0;
  const int columns = static_cast<int>(model.columns().size());
  for (int j = 1; j <= columns; ++j) {
    glp_set_col_kind(model.problem(), j, GLP_CV);
    glp_set_col_bnds(model.problem(), j, GLP_DB, 0.0, 1.0);
  }
  glp_smcp parameters;
  glp_init_smcp(&parameters);
  parameters.msg_lev = GLP_MSG_OFF;
  parameters.presolve = GLP_ON;
  if (glp_simplex(model.problem(), &parameters) != 0 || glp_get_status(model.problem()) != GLP_OPT)
    throw std::runtime_error("LP relaxation: GLPK found no optimum");
  return glp_get_obj_val(model.problem());
}

}  // namespace ugvmav::planner
