#include "planner/allocation.hpp"

#include <catch2/catch.hpp>

#include "world/random.hpp"

namespace planner = ugvmav::planner;
using planner::AgentRole;

namespace {

constexpr double kInf = planner::AllocationInstance::kUnreachable;

// An instance with the given agents and targets, every distance the Euclidean one.
planner::AllocationInstance make(const std::vector<planner::AllocationAgent>& agents,
                                 const std::vector<planner::AllocationTarget>& targets) {
  planner::AllocationInstance instance;
  instance.agents = agents;
  instance.targets = targets;
  instance.min_distance_ugv = instance.min_distance_mav = 0.0;
  for (const auto& agent : agents) {
    std::vector<double> row;
    for (const auto& target : targets) row.push_back((target.position - agent.position).norm());
    instance.distance.push_back(row);
    std::vector<double> to_agents;
    for (const auto& other : agents) to_agents.push_back((other.position - agent.position).norm());
    instance.agent_distance.push_back(to_agents);
  }
  return instance;
}

planner::AllocationAgent agent(const std::string& name, AgentRole role, double x, double y,
                               int partner = -1) {
  return planner::AllocationAgent{name, role, Eigen::Vector2d(x, y), partner, std::nullopt};
}

planner::AllocationTarget target(bool mav, double x, double y, double gain) {
  return planner::AllocationTarget{mav, Eigen::Vector2d(x, y), gain};
}

// A random tiny instance: up to 4 agents (at least one UGV), up to 7 targets, random roles,
// partners, reachability, FF, CF and minimum distances.
planner::AllocationInstance randomInstance(ugvmav::world::Rng& rng) {
  const int ugvs = 1 + static_cast<int>(rng.uniform() * 2);
  const int mavs = static_cast<int>(rng.uniform() * (5 - ugvs));
  std::vector<planner::AllocationAgent> agents;
  for (int u = 0; u < ugvs; ++u)
    agents.push_back(
        agent("u" + std::to_string(u), AgentRole::Ugv, 10 * rng.uniform(), 10 * rng.uniform()));
  std::vector<char> followed(static_cast<std::size_t>(ugvs), 0);
  for (int m = 0; m < mavs; ++m) {
    const int partner = static_cast<int>(rng.uniform() * ugvs);
    const bool passive = rng.bernoulli(0.5) && !followed[static_cast<std::size_t>(partner)];
    if (passive) followed[static_cast<std::size_t>(partner)] = 1;
    agents.push_back(agent(
        "m" + std::to_string(m), passive ? AgentRole::PassiveMav : AgentRole::ActiveMav,
        10 * rng.uniform(), 10 * rng.uniform(), passive || rng.bernoulli(0.5) ? partner : -1));
  }
  const int count = 1 + static_cast<int>(rng.uniform() * 7);
  std::vector<planner::AllocationTarget> targets;
  for (int j = 0; j < count; ++j)
    targets.push_back(target(rng.bernoulli(0.5), 10 * rng.uniform(), 10 * rng.uniform(),
                             0.2 + 5 * rng.uniform()));
  planner::AllocationInstance instance = make(agents, targets);
  for (auto& row : instance.distance) {
    for (double& d : row) {
      if (rng.bernoulli(0.15))
        d = kInf;
      else
        d *= 1.0 + 0.5 * rng.uniform();  // paths are longer than straight lines
    }
  }
  for (auto& row : instance.agent_distance) {
    for (double& d : row) {
      if (rng.bernoulli(0.15)) d = kInf;
    }
  }
  for (int g = 0; g < count; ++g) {
    for (int q = 0; q < count; ++q) {
      if (!targets[static_cast<std::size_t>(g)].mav && targets[static_cast<std::size_t>(q)].mav &&
          rng.bernoulli(0.4))
        instance.ff.emplace_back(g, q);
    }
  }
  for (int u = 0; u < ugvs; ++u) {
    for (int q = 0; q < count; ++q) {
      if (targets[static_cast<std::size_t>(q)].mav && rng.bernoulli(0.3))
        instance.cf.emplace_back(u, q);
    }
  }
  instance.min_distance_ugv = 3.0 * rng.uniform();
  instance.min_distance_mav = 3.0 * rng.uniform();
  instance.relaxed = rng.bernoulli(0.2);
  return instance;
}

}  // namespace

TEST_CASE("on 600 random tiny instances the IP reaches the brute-force optimum, feasibly") {
  ugvmav::world::Rng rng(2024);
  int fallbacks = 0, nonempty = 0, greedy_worse = 0, role_changes = 0, mav_targets = 0;
  for (int k = 0; k < 600; ++k) {
    const planner::AllocationInstance instance = randomInstance(rng);
    const planner::Allocation ip = planner::solveIp(instance);
    const planner::Allocation brute = planner::solveBrute(instance);
    const planner::Allocation greedy = planner::solveGreedy(instance);
    INFO("instance " << k);
    CHECK(planner::violations(instance, ip).empty());
    CHECK(planner::violations(instance, brute).empty());
    CHECK(planner::violations(instance, greedy).empty());
    fallbacks += ip.status == "fallback";
    nonempty += ip.status == "optimal";
    CHECK(planner::objective(instance, ip) ==
          Approx(planner::objective(instance, brute)).margin(1e-9));
    CHECK(planner::objective(instance, greedy) <= planner::objective(instance, ip) + 1e-9);
    greedy_worse += planner::objective(instance, greedy) < planner::objective(instance, ip) - 1e-9;
    for (std::size_t a = 0; a < instance.agents.size(); ++a) {
      role_changes += ip.helper[a] >= 0;
      mav_targets += ip.target[a] >= 0 && instance.agents[a].role != AgentRole::Ugv;
    }
  }
  INFO("greedy worse on " << greedy_worse << ", role changes " << role_changes << ", MAV targets "
                          << mav_targets);
  CHECK(fallbacks == 0);
  CHECK(nonempty > 500);
  // The instances exercise the program: greedy falls short on some, role changes and held-back
  // UGVs occur.
  CHECK(greedy_worse > 10);
  CHECK(role_changes > 20);
  CHECK(mav_targets > 50);
}

TEST_CASE("without couplings and distances the IP is the optimal assignment, the LP is integral") {
  ugvmav::world::Rng rng(7);
  for (int k = 0; k < 50; ++k) {
    planner::AllocationInstance instance = randomInstance(rng);
    instance.relaxed = true;
    instance.min_distance_ugv = instance.min_distance_mav = 0.0;
    const planner::Allocation ip = planner::solveIp(instance);
    INFO("instance " << k);
    CHECK(planner::objective(instance, ip) ==
          Approx(planner::lpRelaxationBound(instance)).margin(1e-7));
    CHECK(planner::objective(instance, ip) ==
          Approx(planner::objective(instance, planner::solveBrute(instance))).margin(1e-9));
  }
}

TEST_CASE("one target per UGV and one agent per target bind") {
  // Two UGVs, one rich target both prefer, one poor one.
  auto instance = make({agent("u0", AgentRole::Ugv, 0, 0), agent("u1", AgentRole::Ugv, 1, 0)},
                       {target(false, 2, 0, 10.0), target(false, -4, 0, 1.0)});
  const auto ip = planner::solveIp(instance);
  CHECK(ip.target == std::vector<int>{1, 0});  // u1 is nearer the rich one; u0 takes the other
  CHECK(planner::objective(instance, ip) == Approx(1.0 / 4.0 + 10.0 / 1.0));
}

TEST_CASE("the minimum distance keeps allotted targets apart") {
  auto instance =
      make({agent("u0", AgentRole::Ugv, 0, 0), agent("u1", AgentRole::Ugv, 0, 1)},
           {target(false, 3, 0, 5.0), target(false, 3, 0.5, 5.0), target(false, -6, 0, 1.0)});
  instance.min_distance_ugv = 0.0;
  auto free = planner::solveIp(instance);
  CHECK(free.target[0] >= 0);
  CHECK(free.target[0] <= 1);
  CHECK(free.target[1] <= 1);
  instance.min_distance_ugv = 1.0;
  const auto apart = planner::solveIp(instance);
  CHECK(planner::violations(instance, apart).empty());
  CHECK(std::count(apart.target.begin(), apart.target.end(), 2) == 1);  // one must go far
}

TEST_CASE("an active MAV goes only where a UGV will see it, and that can hold a UGV back") {
  // u0 could go to g0 (rich); the MAV's rich target q1 is seen only by u0 from where it stands.
  auto instance =
      make({agent("u0", AgentRole::Ugv, 0, 0), agent("m0", AgentRole::ActiveMav, 0, 1, 0)},
           {target(false, 3, 0, 3.0), target(true, 1, 2, 10.0)});
  instance.cf = {{0, 1}};
  auto ip = planner::solveIp(instance);
  CHECK(ip.target == std::vector<int>{-1, 1});  // u0 stays so that m0 can map q1
  // Relaxed: no coupling, both go.
  instance.relaxed = true;
  ip = planner::solveIp(instance);
  CHECK(ip.target == std::vector<int>{0, 1});
  // Full, and seen from g0 instead: both go, u0 to g0.
  instance.relaxed = false;
  instance.cf.clear();
  instance.ff = {{0, 1}};
  ip = planner::solveIp(instance);
  CHECK(ip.target == std::vector<int>{0, 1});
  // Seen by nobody: the MAV hovers, or becomes passive with u0 (1/D > 0): feasible either way.
  instance.ff.clear();
  ip = planner::solveIp(instance);
  CHECK(ip.status == "optimal");
  CHECK(ip.target == std::vector<int>{0, -1});
  CHECK(ip.helper[1] == 0);  // becoming u0's follower is worth 1/D
}

TEST_CASE("active MAV outcome and one transition per UGV bind") {
  // Two active MAVs near one UGV, no MAV target: both would like to become its follower.
  auto instance = make({agent("u0", AgentRole::Ugv, 0, 0), agent("m0", AgentRole::ActiveMav, 1, 0),
                        agent("m1", AgentRole::ActiveMav, 2, 0)},
                       {});
  auto ip = planner::solveIp(instance);
  CHECK(ip.helper == std::vector<int>{-1, 0, -1});  // only the nearer one joins u0
  // A MAV target seen from u0 where it stands: m0 takes the target or joins, not both.
  instance = make({agent("u0", AgentRole::Ugv, 0, 0), agent("m0", AgentRole::ActiveMav, 1, 0)},
                  {target(true, 1, 1, 5.0)});
  instance.cf = {{0, 0}};
  ip = planner::solveIp(instance);
  CHECK(ip.target == std::vector<int>{-1, 0});
  CHECK(ip.helper == std::vector<int>{-1, -1});
}

TEST_CASE("join_gain scales the ha term: a small one makes joining the last resort") {
  // An active MAV 0.6 m from u0, a small MAV target (0.3 m², 2 m away) seen from where u0 stands.
  auto instance =
      make({agent("u0", AgentRole::Ugv, 0, 0), agent("m0", AgentRole::ActiveMav, 0.6, 0)},
           {target(true, 0.6, 2.0, 0.3)});
  instance.cf = {{0, 0}};
  // The paper's gain: joining (1/0.6) outweighs mapping (0.3/2), in both allocators.
  for (const auto& allocation : {planner::solveIp(instance), planner::solveGreedy(instance)}) {
    CHECK(allocation.target == std::vector<int>{-1, -1});
    CHECK(allocation.helper == std::vector<int>{-1, 0});
  }
  CHECK(planner::objective(instance, planner::solveIp(instance)) == Approx(1.0 / 0.6));
  // A gain of 0.001 m²: the MAV maps the target; u0 stays to watch it.
  instance.join_gain = 0.001;
  for (const auto& allocation : {planner::solveIp(instance), planner::solveGreedy(instance)}) {
    CHECK(allocation.target == std::vector<int>{-1, 0});
    CHECK(allocation.helper == std::vector<int>{-1, -1});
  }
  // With nothing it could map it still joins rather than hover, worth 0.001/0.6.
  instance.cf.clear();
  const planner::Allocation ip = planner::solveIp(instance);
  CHECK(ip.helper == std::vector<int>{-1, 0});
  CHECK(planner::objective(instance, ip) == Approx(0.001 / 0.6));
  CHECK(planner::objective(instance, planner::solveBrute(instance)) == Approx(0.001 / 0.6));
  instance.join_gain = 0.0;
  CHECK_THROWS_AS(instance.validate(), std::invalid_argument);
}

TEST_CASE("a passive MAV becomes active only with a helper that sees its target") {
  auto instance = make({agent("u0", AgentRole::Ugv, 0, 0), agent("u1", AgentRole::Ugv, 5, 0),
                        agent("m0", AgentRole::PassiveMav, 0, 0.5, 0)},
                       {target(true, 5, 2, 8.0)});
  instance.cf = {{1, 0}};  // only u1 sees the target
  auto ip = planner::solveIp(instance);
  CHECK(ip.target[2] == 0);
  CHECK(ip.helper[2] == 1);
  CHECK(planner::violations(instance, ip).empty());
  // A helper that does not see the target is a violation.
  planner::Allocation wrong = ip;
  wrong.helper[2] = 0;
  CHECK(!planner::violations(instance, wrong).empty());
  // A target without a helper is a violation too.
  wrong.helper[2] = -1;
  CHECK(!planner::violations(instance, wrong).empty());
  // (7): with nobody seeing the target the passive MAV stays with its partner.
  instance.cf.clear();
  ip = planner::solveIp(instance);
  CHECK(ip.target[2] == -1);
  CHECK(ip.helper[2] == -1);
}

TEST_CASE("an exhausted node budget falls back to the greedy allocation, deterministically") {
  ugvmav::world::Rng rng(99);
  int fallbacks = 0;
  for (int k = 0; k < 200 && fallbacks == 0; ++k) {
    const planner::AllocationInstance instance = randomInstance(rng);
    planner::IpParams budget;
    budget.node_limit = 1;
    const planner::Allocation ip = planner::solveIp(instance, budget);
    if (ip.status != "fallback") continue;
    ++fallbacks;
    const planner::Allocation greedy = planner::solveGreedy(instance);
    CHECK(ip.target == greedy.target);
    CHECK(ip.helper == greedy.helper);
    CHECK(planner::violations(instance, ip).empty());
    const planner::Allocation again = planner::solveIp(instance, budget);
    CHECK(again.status == "fallback");
    CHECK(again.nodes == ip.nodes);
  }
  CHECK(fallbacks == 1);
}

TEST_CASE("greedy is never better than the IP, and the checker names what is wrong") {
  auto instance =
      make({agent("u0", AgentRole::Ugv, 0, 0), agent("u1", AgentRole::Ugv, 0, 2)},
           {target(false, 1, 1, 4.0), target(false, 1, -1, 3.9), target(false, 1, 3, 1.0)});
  const auto greedy = planner::solveGreedy(instance);
  const auto ip = planner::solveIp(instance);
  CHECK(planner::objective(instance, greedy) <= planner::objective(instance, ip) + 1e-12);
  planner::Allocation twice = planner::emptyAllocation(instance);
  twice.target = {0, 0};
  const auto problems = planner::violations(instance, twice);
  REQUIRE(problems.size() == 1);
  CHECK_THAT(problems[0], Catch::Contains("(2)"));
}

TEST_CASE("a bad instance is refused with what is wrong") {
  auto instance = make({agent("u0", AgentRole::Ugv, 0, 0)}, {target(false, 1, 1, 1.0)});
  instance.distance[0].push_back(1.0);
  CHECK_THROWS_WITH(planner::solveIp(instance), Catch::Contains("distance[0]"));
  instance = make({agent("m0", AgentRole::PassiveMav, 0, 0)}, {});
  CHECK_THROWS_WITH(planner::solveIp(instance), Catch::Contains("partner"));
}

namespace {

// The routes allocator's own objective at an allocation: Σ of the chosen routes' values plus the
// ha terms of the MAVs that join a UGV.
double routesObjective(const planner::AllocationInstance& instance,
                       const planner::Allocation& allocation,
                       planner::RouteValue kind = planner::RouteValue::Latency) {
  double value = 0.0;
  for (std::size_t a = 0; a < instance.agents.size(); ++a) {
    if (allocation.target[a] >= 0) {
      value += planner::routeValue(instance, static_cast<int>(a), allocation.route[a], kind);
    } else if (instance.agents[a].role == AgentRole::ActiveMav && allocation.helper[a] >= 0) {
      value += instance.joinUtility(static_cast<int>(a), allocation.helper[a]);
    }
  }
  return value;
}

// Every route of `allocation` starts at its agent's target, holds targets of the agent's kind
// it reaches, and no target lies on two routes.
void checkRoutes(const planner::AllocationInstance& instance,
                 const planner::Allocation& allocation) {
  REQUIRE(allocation.route.size() == instance.agents.size());
  std::vector<int> on(instance.targets.size(), 0);
  for (std::size_t a = 0; a < instance.agents.size(); ++a) {
    const auto& route = allocation.route[a];
    if (allocation.target[a] < 0) {
      CHECK(route.empty());
      continue;
    }
    REQUIRE(!route.empty());
    CHECK(route.front() == allocation.target[a]);
    for (const int j : route) {
      CHECK(instance.targets[static_cast<std::size_t>(j)].mav ==
            (instance.agents[a].role != AgentRole::Ugv));
      CHECK(std::isfinite(instance.distance[a][static_cast<std::size_t>(j)]));
      ++on[static_cast<std::size_t>(j)];
    }
  }
  for (const int count : on) CHECK(count <= 1);
}

}  // namespace

TEST_CASE(
    "routes: on 600 random tiny instances feasible, each target on one route at most, at "
    "least the IP's and the routing heuristic's value") {
  ugvmav::world::Rng rng(77);
  int optimal = 0, longer = 0, heuristic_worse = 0;
  for (int k = 0; k < 600; ++k) {
    const planner::AllocationInstance instance = randomInstance(rng);
    INFO("instance " << k);
    const planner::Allocation routes = planner::solveRoutes(instance);
    const planner::Allocation heuristic = planner::routesGreedy(instance);
    const planner::Allocation ip = planner::solveIp(instance);
    CHECK(planner::violations(instance, routes).empty());
    CHECK(planner::violations(instance, heuristic).empty());
    if (routes.status == "empty") continue;
    checkRoutes(instance, routes);
    checkRoutes(instance, heuristic);
    optimal += routes.status == "optimal";
    for (const auto& route : routes.route) longer += route.size() > 1;
    // One-target routes are the IP's columns: the routes optimum is at least the IP's.
    CHECK(routesObjective(instance, routes) >= planner::objective(instance, ip) - 1e-9);
    CHECK(routesObjective(instance, routes) >= routesObjective(instance, heuristic) - 1e-9);
    heuristic_worse +=
        routesObjective(instance, heuristic) < routesObjective(instance, routes) - 1e-9;
    // With one target per route it is the paper's program.
    planner::RoutesParams single;
    single.length = 1;
    CHECK(planner::objective(instance, planner::solveRoutes(instance, single)) ==
          Approx(planner::objective(instance, ip)).margin(1e-9));
  }
  INFO("longer routes " << longer << ", heuristic worse on " << heuristic_worse);
  CHECK(optimal > 500);
  CHECK(longer > 100);
  CHECK(heuristic_worse > 5);
}

TEST_CASE("routes: a route looks ahead where the paper's program takes the nearest target") {
  // One UGV between an isolated target 2 m to its left and three 1.5 m apart from 2.5 m to its
  // right, all of one gain.
  auto instance = make({agent("u0", AgentRole::Ugv, 0, 0)},
                       {target(false, -2, 0, 1.0), target(false, 2.5, 0, 1.0),
                        target(false, 4, 0, 1.0), target(false, 5.5, 0, 1.0)});
  instance.min_distance_ugv = 1.0;
  CHECK(planner::solveIp(instance).target[0] == 0);
  // Latency: 1/2.5 + 1/4 + 1/5.5 into the row beats 1/2 + 1/6.5 + 1/8 by the isolated one.
  const planner::Allocation latency = planner::solveRoutes(instance);
  CHECK(latency.status == "optimal");
  CHECK(latency.route[0] == std::vector<int>{1, 2, 3});
  // Rate: a route's gain per metre, so the isolated target alone (1 / 2 m) beats the row
  // (3 / 5.5 m) and the four in a tour (4 / 9.5 m by the isolated one first, 4 / 13 m back).
  planner::RoutesParams rate;
  rate.value = planner::RouteValue::Rate;
  rate.length = 4;
  CHECK(planner::solveRoutes(instance, rate).route[0] == std::vector<int>{0});
  CHECK(planner::routeValue(instance, 0, {0, 1, 2, 3}, planner::RouteValue::Rate) ==
        Approx(4.0 / 9.5));
  CHECK(planner::routeValue(instance, 0, {1, 2, 3, 0}, planner::RouteValue::Rate) ==
        Approx(4.0 / 13.0));
}

TEST_CASE(
    "routes: commitment keeps an agent on its previous route unless another is clearly "
    "better") {
  auto instance = make({agent("u0", AgentRole::Ugv, 0, 0)},
                       {target(false, -2, 0, 1.0), target(false, 2.5, 0, 1.0),
                        target(false, 4, 0, 1.0), target(false, 5.5, 0, 1.0)});
  instance.min_distance_ugv = 1.0;
  // Its previous route went on to the isolated target (0.3 m from it): the row is worth 0.832,
  // the route by the isolated target 0.779.
  instance.agents[0].continuation = Eigen::Vector2d(-2.3, 0.0);
  planner::RoutesParams params;
  CHECK(planner::solveRoutes(instance, params).target[0] == 1);  // off by default
  params.commitment = 0.05;  // 0.818: the row is still better by more than 5 %
  CHECK(planner::solveRoutes(instance, params).target[0] == 1);
  params.commitment = 0.25;
  CHECK(planner::solveRoutes(instance, params).target[0] == 0);
  CHECK(planner::committedRouteValue(instance, 0, {0, 1, 2}, params) ==
        Approx(1.25 * planner::routeValue(instance, 0, {0, 1, 2})));
  CHECK(planner::routesGreedy(instance, params).target[0] == 0);
}

TEST_CASE("routes: two agents do not share a route's targets, and balance caps a route's claim") {
  // Two UGVs 1 m apart, a row of targets to the right: one takes the row's start and its
  // continuation, the other cannot take the continuation as its own first target's neighbour.
  auto instance = make({agent("u0", AgentRole::Ugv, 0, 0), agent("u1", AgentRole::Ugv, 0, 1)},
                       {target(false, 2, 0, 1.0), target(false, 4, 0, 1.0),
                        target(false, 6, 0, 1.0), target(false, 8, 0, 1.0)});
  instance.min_distance_ugv = 1.0;
  const planner::Allocation routes = planner::solveRoutes(instance);
  checkRoutes(instance, routes);
  std::size_t covered = 0;
  for (const auto& route : routes.route) covered += route.size();
  CHECK(covered == 4);
  // balance 0: a route claims no more than its first target.
  planner::RoutesParams capped;
  capped.balance = 0.0;
  for (const auto& route : planner::agentRoutes(instance, 0, capped)) CHECK(route.size() == 1);
  capped.balance = 1.0;  // fair share: 4 m² over two UGVs, so two targets per route
  for (const auto& route : planner::agentRoutes(instance, 0, capped)) CHECK(route.size() <= 2);
}

TEST_CASE(
    "routes: the leg between targets is at least the straight line and the agents' "
    "difference of path lengths") {
  auto instance =
      make({agent("u0", AgentRole::Ugv, 0, 0), agent("u1", AgentRole::Ugv, 0, 5)},
           {target(false, 1, 0, 1.0), target(false, 2, 0, 1.0), target(false, 3, 0, 1.0)});
  CHECK(planner::legLength(instance, 0, 1) == Approx(1.0));
  instance.distance[1][1] = 12.0;  // a wall between: u1 goes round to target 1
  CHECK(planner::legLength(instance, 0, 1) == Approx(12.0 - std::hypot(1.0, 5.0)));
  instance.distance[0][2] = kInf;
  instance.distance[1][2] = kInf;
  CHECK(planner::legLength(instance, 0, 2) == kInf);
}

TEST_CASE("routes: an exhausted node budget falls back to the routing heuristic") {
  // Instances the size of a 4-pair aerial phase: 4 UGVs with passive MAVs, 30 UGV and 30 MAV
  // targets over 20 m x 10 m, paths up to 1.5 times the straight line, dense visibility.
  ugvmav::world::Rng rng(5);
  int fallbacks = 0;
  for (int k = 0; k < 20 && fallbacks == 0; ++k) {
    std::vector<planner::AllocationAgent> agents;
    for (int u = 0; u < 4; ++u)
      agents.push_back(
          agent("u" + std::to_string(u), AgentRole::Ugv, 20 * rng.uniform(), 10 * rng.uniform()));
    for (int m = 0; m < 4; ++m)
      agents.push_back(agent("m" + std::to_string(m), AgentRole::PassiveMav,
                             agents[static_cast<std::size_t>(m)].position.x(),
                             agents[static_cast<std::size_t>(m)].position.y(), m));
    std::vector<planner::AllocationTarget> targets;
    for (int j = 0; j < 60; ++j)
      targets.push_back(
          target(j >= 30, 20 * rng.uniform(), 10 * rng.uniform(), 0.5 + 5 * rng.uniform()));
    planner::AllocationInstance instance = make(agents, targets);
    for (auto& row : instance.distance)
      for (double& d : row) d *= 1.0 + 0.5 * rng.uniform();
    for (int g = 0; g < 30; ++g)
      for (int q = 30; q < 60; ++q)
        if (rng.bernoulli(0.2)) instance.ff.emplace_back(g, q);
    instance.min_distance_ugv = instance.min_distance_mav = 1.0;
    planner::RoutesParams budget;
    budget.node_limit = 1;
    const planner::Allocation routes = planner::solveRoutes(instance, budget);
    if (routes.status != "fallback") continue;
    ++fallbacks;
    const planner::Allocation heuristic = planner::routesGreedy(instance, budget);
    CHECK(routes.target == heuristic.target);
    CHECK(routes.route == heuristic.route);
    CHECK(planner::violations(instance, routes).empty());
    // With the default budget the program is solved, at least as well as the heuristic.
    const planner::Allocation solved = planner::solveRoutes(instance);
    CHECK(solved.status == "optimal");
    CHECK(routesObjective(instance, solved) >= routesObjective(instance, heuristic) - 1e-9);
  }
  CHECK(fallbacks == 1);
}
