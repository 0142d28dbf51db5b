// Unit tests of study plans: expansion, stable run ids, PLAN:LINE messages for bad plans.
#include "tools/study/plan.hpp"

#include <catch2/catch.hpp>
#include <set>

#include "world/scene.hpp"

namespace {

using namespace ugvmav::tools::study;

const std::filesystem::path kScenes = UGVMAV_SOURCE_DIR "/assets/scenes";

std::string messageOf(const std::string& text) {
  try {
    parsePlan(text, "plan.yaml", kScenes);
  } catch (const ugvmav::world::SceneError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a plan expands into every combination in plan order") {
  const Plan plan = parsePlan(
      "name: t\nscenes: [office_1.yaml, office_2.yaml]\nmax_sim_time: 15\n"
      "grid:\n  planner.allocator: [ip, greedy]\n  sensors.lrf.noise.stddev: [0, 0.01, 0.03]\n"
      "seeds: [1, 2]\ncompare: planner.allocator\n",
      "plan.yaml", kScenes);
  CHECK(plan.name == "t");
  CHECK(plan.max_sim_time == 15.0);
  CHECK(plan.compare == "planner.allocator");
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 2u * 2u * 3u * 2u);
  CHECK(runs[0].values[0].second == "ip");
  CHECK(runs[0].values[1].second == "0");
  CHECK(runs[0].seed == 1);
  CHECK(runs[1].seed == 2);
  CHECK(allocatorOf(runs[0]) == "ip");
  CHECK(setOptions(runs[0]) == std::vector<std::string>{"sensors.lrf.noise.stddev=0"});
  std::set<std::string> ids;
  for (const RunSpec& run : runs) {
    CHECK(run.id.size() == 16u);
    ids.insert(run.id);
  }
  CHECK(ids.size() == runs.size());
}

TEST_CASE("run ids are stable and ignore the order of the overrides") {
  CHECK(fnv1aHex("") == "cbf29ce484222325");
  CHECK(fnv1aHex("a") == "af63dc4c8601ec8c");
  const std::string id = runId("office_1.yaml", {{"b", "1"}, {"a", "2"}}, 0, 0, 1);
  CHECK(id == runId("office_1.yaml", {{"a", "2"}, {"b", "1"}}, 0, 0, 1));
  CHECK(id != runId("office_1.yaml", {{"a", "2"}, {"b", "1"}}, 0, 0, 2));
  CHECK(id != runId("office_1.yaml", {{"a", "2"}, {"b", "1"}}, 0, 1, 1));
  CHECK(id != runId("office_1.yaml", {{"a", "2"}, {"b", "1"}}, 2, 0, 1));
  CHECK(id != runId("office_2.yaml", {{"a", "2"}, {"b", "1"}}, 0, 0, 1));
  const Plan plan = parsePlan("scenes: [office_1.yaml]\ngrid:\n  planner.replan: [all_arrived]\n",
                              "plan.yaml", kScenes);
  CHECK(expandPlan(plan)[0].id == expandPlan(plan)[0].id);
  CHECK(expandPlan(plan)[0].id ==
        runId("office_1.yaml", {{"planner.replan", "all_arrived"}}, 0, 0, 1));
}

TEST_CASE("fleet sizes and start configurations multiply the runs") {
  const Plan plan = parsePlan(
      "scenes: [office_1.yaml]\nfleet_sizes: [2, 3]\nstarts: close\nstart_configurations: 4\n"
      "seeds: [7]\n",
      "plan.yaml", kScenes);
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 8u);
  CHECK(runs[0].fleet_size == 2);
  CHECK(runs[3].start == 3);
  CHECK(runs[4].fleet_size == 3);
}

TEST_CASE("bad plans are refused with PLAN:LINE messages") {
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nseed: [1]\n"),
             Catch::Contains("plan.yaml:2:") && Catch::Contains("seeds"));
  CHECK_THAT(messageOf("name: x\nscenes: [nowhere.yaml]\n"),
             Catch::Contains("plan.yaml:2:") && Catch::Contains("nowhere.yaml"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\ngrid:\n  planner.allocator: [ip, best]\n"),
             Catch::Contains("plan.yaml:3:") && Catch::Contains("ip, greedy or routes"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\ngrid:\n  a: [1]\ncompare: b\n"),
             Catch::Contains("plan.yaml:4:") && Catch::Contains("not a grid key"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nfleet_sizes: [2]\n"),
             Catch::Contains("plan.yaml:2:") && Catch::Contains("starts"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nstarts: near\nfleet_sizes: [2]\n"),
             Catch::Contains("plan.yaml:2:") && Catch::Contains("scene, close or far"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nmax_sim_time: -1\n"),
             Catch::Contains("plan.yaml:2:"));
  CHECK_THAT(messageOf("grid: {}\n"), Catch::Contains("scenes: missing"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nseeds: [1]\nseeds: [2]\n"),
             Catch::Contains("plan.yaml:3:") && Catch::Contains("given twice"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml, ../scenes/office_1.yaml]\n"),
             Catch::Contains("plan.yaml:1:") && Catch::Contains("two scene files"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\ngrid:\n  robots: [[]]\n"),
             Catch::Contains("plan.yaml:3:") && Catch::Contains("fleet_sizes"));
}

TEST_CASE("sweeps vary one key at a time and share their common cells") {
  const Plan plan = parsePlan(
      "scenes: [office_1.yaml]\ngrid:\n  planner.allocator: [ip]\nsweeps:\n"
      "  - sensors.lrf.noise.stddev: [0, 0.01]\n"
      "  - sensors.sonar.noise.stddev: [0.02, 0.05]\n"
      "  - sensors.lrf.noise.stddev: [0.01]\n",
      "plan.yaml", kScenes);
  REQUIRE(plan.sweeps.size() == 3u);
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 4u);  // the third sweep's cell is the first sweep's second
  CHECK(valueOf(runs[0], "sensors.lrf.noise.stddev") == "0");
  CHECK(valueOf(runs[0], "sensors.sonar.noise.stddev").empty());
  CHECK(valueOf(runs[2], "sensors.sonar.noise.stddev") == "0.02");
  CHECK(valueOf(runs[2], "planner.allocator") == "ip");
  CHECK(setOptions(runs[3]) == std::vector<std::string>{"sensors.sonar.noise.stddev=0.05"});
  CHECK(overrideKeys(plan) == std::vector<std::string>{"planner.allocator",
                                                       "sensors.lrf.noise.stddev",
                                                       "sensors.sonar.noise.stddev"});
  CHECK(lineOfKey(plan, "sensors.sonar.noise.stddev") == 6);
}

TEST_CASE("arms are named configurations compared against the first") {
  const Plan plan = parsePlan(
      "scenes: [office_1.yaml]\nfleet_sizes: [2]\nstarts: close\nstart_configurations: 2\n"
      "grid:\n  planner.replan: [all_arrived]\n"
      "arms:\n  ip: {}\n  greedy: {planner.allocator: greedy}\n"
      "  relaxed: {planner.constraints: relaxed, planner.allocator: ip}\n",
      "plan.yaml", kScenes);
  REQUIRE(plan.arms.size() == 3u);
  CHECK(armNames(plan) == std::vector<std::string>{"ip", "greedy", "relaxed"});
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 6u);
  CHECK(runs[0].arm == "ip");
  CHECK(runs[2].arm == "greedy");
  CHECK(armOf(plan, runs[2]) == "greedy");
  CHECK(allocatorOf(runs[0]) == "ip");
  CHECK(allocatorOf(runs[2]) == "greedy");
  CHECK(setOptions(runs[4]) ==
        std::vector<std::string>{"planner.replan=all_arrived", "planner.constraints=relaxed"});
  // An arm's name is not in its id: the reference arm {} is the plain run.
  CHECK(runs[0].id == runId("office_1.yaml", {{"planner.replan", "all_arrived"}}, 2, 0, 1));
  CHECK(runs[0].start == 0);
  CHECK(runs[1].start == 1);
  CHECK(lineOfKey(plan, "planner.constraints") == 10);
  // With compare instead of arms, the arms are the compared key's values.
  const Plan compared = parsePlan(
      "scenes: [office_1.yaml]\ngrid:\n  planner.allocator: [greedy, ip]\n"
      "compare: planner.allocator\n",
      "plan.yaml", kScenes);
  CHECK(armNames(compared) == std::vector<std::string>{"greedy", "ip"});
  CHECK(armOf(compared, expandPlan(compared)[1]) == "ip");
}

TEST_CASE("bad sweeps and arms are refused with PLAN:LINE messages") {
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\narms:\n  ip: {}\n"),
             Catch::Contains("plan.yaml:2:") && Catch::Contains("at least two"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\narms:\n  a: {}\n  b: {}\n"),
             Catch::Contains("plan.yaml:4:") && Catch::Contains("same runs as a"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\narms:\n  a: {}\n  b c: {planner.allocator: ip}\n"),
             Catch::Contains("plan.yaml:4:") && Catch::Contains("arm names"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\narms:\n  a: {}\n  b: {planner.allocator: x}\n"),
             Catch::Contains("plan.yaml:4:") && Catch::Contains("ip, greedy or routes"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\narms:\n  a: {}\n  b: [1]\n"),
             Catch::Contains("plan.yaml:4:") && Catch::Contains("single values"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\ngrid:\n  planner.allocator: [ip, greedy]\n"
                       "arms:\n  a: {}\n  b: {planner.constraints: relaxed}\ncompare: "
                       "planner.allocator\n"),
             Catch::Contains("plan.yaml:7:") && Catch::Contains("not with arms"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\ngrid:\n  planner.replan: [all_arrived]\n"
                       "arms:\n  a: {}\n  b: {planner.replan: any_arrived}\n"),
             Catch::Contains("plan.yaml:6:") && Catch::Contains("which the grid or a sweep"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\ngrid:\n  planner.replan: [all_arrived]\n"
                       "sweeps:\n  - planner.replan: [any_arrived]\n"),
             Catch::Contains("plan.yaml:5:") && Catch::Contains("in the grid too"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\narms:\n  a: {}\n  b:\n"
                       "    planner.replan: all_arrived\n    planner.replan: any_arrived\n"),
             Catch::Contains("plan.yaml:6:") && Catch::Contains("given twice"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nsweeps: {a: [1]}\n"),
             Catch::Contains("plan.yaml:2:") && Catch::Contains("list of grids"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nsweeps:\n  - robots: [[]]\n"),
             Catch::Contains("plan.yaml:3:") && Catch::Contains("fleet_sizes"));
  CHECK_THAT(messageOf("scenes: [office_1.yaml]\nsweeps:\n  - a: []\n"),
             Catch::Contains("plan.yaml:3:") && Catch::Contains("non-empty list"));
}
