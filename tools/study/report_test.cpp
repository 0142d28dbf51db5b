// Unit tests of report.md: counts, the per-arm tables, paired comparisons with their win
// counts, and the failed and missing runs.
#include "tools/study/report.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

namespace {

using namespace ugvmav::tools::study;

const std::filesystem::path kScenes = UGVMAV_SOURCE_DIR "/assets/scenes";

// Results where every run is ok with the given distance and coverage.
StudyResults okResults(const std::vector<RunSpec>& runs,
                       const std::function<std::pair<double, double>(const RunSpec&)>& values) {
  StudyResults results;
  for (const RunSpec& run : runs) {
    RunOutcome outcome;
    outcome.status = "ok";
    outcome.exit_code = 0;
    results.outcomes.push_back(outcome);
    const auto [distance, coverage] = values(run);
    results.metrics.push_back({{"distance_m.total", std::to_string(distance)},
                               {"coverage_F", std::to_string(coverage)},
                               {"collisions", "0"},
                               {"map_error_F", "-1"}});
  }
  return results;
}

std::string lineWith(const std::string& text, const std::string& start) {
  const std::size_t at = text.find("\n" + start);
  if (at == std::string::npos) return "";
  return text.substr(at + 1, text.find('\n', at + 1) - at - 1);
}

TEST_CASE("report numbers have four significant digits") {
  CHECK(reportNumber(std::nan("")) == "n/a");
  CHECK(reportNumber(1234.56) == "1235");
  CHECK(reportNumber(0.000123456) == "0.0001235");
  CHECK(reportNumber(2.0) == "2");
  CHECK(reportMetrics().front() == "distance_per_agent_at_99_m");
  CHECK(reportMetrics().size() == 18u);
}

TEST_CASE("coverage and the elevated map's precision and recall are better higher") {
  CHECK(higherIsBetter("coverage_F"));
  CHECK(higherIsBetter("coverage_A"));
  CHECK(higherIsBetter("elevated_precision"));
  CHECK(higherIsBetter("elevated_recall"));
  CHECK(higherIsBetter("work_balance"));
  CHECK_FALSE(higherIsBetter("idle_time_s.mean"));
  CHECK_FALSE(higherIsBetter("collisions_static"));
  CHECK_FALSE(higherIsBetter("safety_stops"));
  CHECK_FALSE(higherIsBetter("distance_m.total"));
}

TEST_CASE("a comparison reports each arm and the pairs of B against A") {
  const Plan plan = parsePlan(
      "name: cmp\nscenes: [office_1.yaml]\nmax_sim_time: 20\ngrid:\n  planner.allocator: [ip, "
      "greedy]\nseeds: [1, 2, 3, 4]\ncompare: planner.allocator\n",
      "plan.yaml", kScenes);
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 8u);
  // greedy drives twice as far and covers less in every pair.
  const StudyResults results = okResults(runs, [](const RunSpec& run) {
    const double base = 10.0 * static_cast<double>(run.seed);
    return allocatorOf(run) == "ip" ? std::make_pair(base, 0.9) : std::make_pair(2 * base, 0.8);
  });
  const std::string report = reportMarkdown(plan, runs, results);
  CHECK(report.rfind("# Study cmp\n\nPlan: `" + plan.file.string() +
                         "`. Runs: 8 (8 ok, 0 failed, 0 missing). Simulated time at most 20 s "
                         "per run.\n\nCompared: `planner.allocator`; reference arm A = `ip`",
                     0) == 0);
  CHECK(report.find("\n## office_1.yaml\n\n| metric | ip (n, mean ± std) | greedy (n, mean ± std) "
                    "|\n|---|---|---|\n") != std::string::npos);
  CHECK(lineWith(report, "| distance_m.total |") ==
        "| distance_m.total | 4, 25 ± 12.91 | 4, 50 ± 25.82 |");
  CHECK(lineWith(report, "| t99_s |") == "| t99_s | 0 | 0 |");
  CHECK(report.find("Paired, B = `greedy` vs A = `ip`:") != std::string::npos);
  // Distance: A (lower) wins every pair; coverage: A (higher) too.
  const std::string paired = report.substr(report.find("Paired"));
  CHECK(lineWith(paired, "| distance_m.total |")
            .rfind("| distance_m.total | 4 | 2 [2, 2] | 2 | 4 | 0 | 0 |", 0) == 0);
  CHECK(lineWith(paired, "| coverage_F |")
            .rfind("| coverage_F | 4 | 0.8889 [0.8889, 0.8889] | 0.8889 | 4 | 0 | 0 |", 0) == 0);
  // Zero in every pair: no ratios, every pair a tie.
  CHECK(lineWith(paired, "| collisions |")
            .rfind("| collisions | 4 | n/a [n/a, n/a] | n/a | 0 | 0 | 4 | 1 |", 0) == 0);
  // Values the comparison refuses: it says why.
  CHECK(lineWith(paired, "| map_error_F |")
            .rfind("| map_error_F | 4 | (comparePaired: the metric must be non-negative", 0) == 0);
  CHECK(report.find("Failed and missing") == std::string::npos);
}

TEST_CASE("failed and missing runs are listed with their overrides and stderr") {
  const Plan plan = parsePlan(
      "name: f\nscenes: [office_1.yaml]\narms:\n  plain: {}\n  relaxed: {planner.constraints: "
      "relaxed}\n",
      "plan.yaml", kScenes);
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 2u);
  StudyResults results;
  results.outcomes.resize(2);
  results.metrics.resize(2);
  results.outcomes[0].status = "failed";
  results.outcomes[0].exit_code = 2;
  results.outcomes[0].stderr_tail = "first\nsecond";
  const std::string report = reportMarkdown(plan, runs, results);
  CHECK(report.find("Runs: 2 (0 ok, 1 failed, 1 missing)") != std::string::npos);
  CHECK(report.find("- arm `plain`: the scene as it is\n- arm `relaxed`: "
                    "planner.constraints=relaxed\n\n") != std::string::npos);
  CHECK(report.find("Paired") == std::string::npos);
  const std::string failed = report.substr(report.find("## Failed and missing runs\n\n"));
  CHECK(failed == "## Failed and missing runs\n\n- `" + runs[0].id +
                      "` (failed, exit code 2): arm plain\n\n  ```\n  first\n  second\n  ```\n"
                      "- `" +
                      runs[1].id +
                      "` (missing, exit code -1): arm relaxed, planner.constraints=relaxed\n\n");
}

}  // namespace
