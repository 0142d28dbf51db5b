// report.md of a study: the plan and its run counts, then per cell (everything but the compared
// key, start and seed) each arm's mean ± standard deviation of the main metrics and the paired
// comparison of each arm B with the reference arm A, then the failed and missing runs.
#pragma once

#include <string>
#include <vector>

#include "tools/study/plan.hpp"
#include "tools/study/results.hpp"

namespace ugvmav::tools::study {

/// The metrics report.md summarises, in table order (coverage and the elevated map's precision
/// and recall: higher is better; the others, distances in m and times in s, collisions, safety
/// stops, map error: lower is better).
const std::vector<std::string>& reportMetrics();

/// Whether a higher value of this metric is the better one (coverage, elevated precision and
/// recall); for every other metric the lower is.
bool higherIsBetter(const std::string& metric);

/// A figure in report.md: 4 significant digits, "n/a" for NaN.
std::string reportNumber(double value);

/// The Markdown text of report.md for the runs and their results (as gatherResults gives them).
std::string reportMarkdown(const Plan& plan, const std::vector<RunSpec>& runs,
                           const StudyResults& results);

}  // namespace ugvmav::tools::study
