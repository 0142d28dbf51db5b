// Statistics for paired comparisons of two arms of an experiment (for example the distance
// travelled by allocator A and by allocator B over the same start configurations and seeds):
// summaries, a percentile bootstrap of the mean, the Wilcoxon signed-rank test, per-pair ratios
// and the number of pairs a paired test needs. Values keep the units of the metric they measure.
// Bad input (empty samples, mismatched lengths, non-finite values, parameters out of range)
// throws std::invalid_argument.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "world/random.hpp"

namespace ugvmav::tools::study {

/// The largest number of non-zero differences for which the automatic Wilcoxon method computes
/// the exact null distribution; above it the normal approximation is used.
constexpr int kExactWilcoxonLimit = 50;

/// Descriptive statistics of one sample, in the units of the sample.
struct Summary {
  int count = 0;                    ///< n
  double mean = 0.0;                ///< arithmetic mean
  double standard_deviation = 0.0;  ///< sample standard deviation (n - 1 divisor; 0 for n = 1)
  double median = 0.0;              ///< middle value (mean of the two middle ones for even n)
  double minimum = 0.0;
  double maximum = 0.0;
};

/// A confidence interval of a mean, in the units of the sample.
struct ConfidenceInterval {
  double mean = 0.0;   ///< the sample mean (the point estimate)
  double lower = 0.0;  ///< lower bound
  double upper = 0.0;  ///< upper bound
};

/// How wilcoxonSignedRank computes its p-value.
enum class WilcoxonMethod {
  Automatic,  ///< exact when at most kExactWilcoxonLimit differences are used, else normal
  Exact,      ///< exact null distribution (dynamic programming over the ranks)
  Normal,     ///< normal approximation with tie and continuity corrections
};

/// The paired two-sided Wilcoxon signed-rank test of differences d = first - second. Zero
/// differences are dropped (Wilcoxon's method); tied |d| (exactly equal) get average ranks.
struct WilcoxonResult {
  int n_used = 0;                ///< non-zero differences, the ones ranked
  int zero_differences = 0;      ///< pairs dropped because their difference is exactly 0
  double positive_rank_sum = 0;  ///< W+: sum of the ranks of the positive differences
  double negative_rank_sum = 0;  ///< W-: sum of the ranks of the negative differences
  double p_value = 1.0;          ///< two-sided p-value, at most 1 (1 when n_used = 0)
  std::string method;            ///< "exact" or "normal": how p_value was computed
};

/// Paired comparison of a positive metric where lower is better (for example distance, m).
struct PairedComparison {
  int pairs = 0;                   ///< number of pairs given
  int ratio_pairs = 0;             ///< pairs whose ratio was taken (second != 0)
  int zero_denominator_pairs = 0;  ///< pairs skipped for ratios because second is 0
  std::vector<double> ratios;      ///< first[i] / second[i] for the ratio pairs, in order
  ConfidenceInterval mean_ratio;   ///< mean ratio, 95% percentile bootstrap (NaN if none)
  double median_ratio = 0.0;       ///< median ratio (NaN if no ratio pairs)
  int first_wins = 0;              ///< pairs with first < second (over all pairs)
  int second_wins = 0;             ///< pairs with second < first (over all pairs)
  int ties = 0;                    ///< pairs with first == second
  WilcoxonResult wilcoxon;         ///< signed-rank test on the raw paired values
};

/// n, mean, sample standard deviation, median, minimum and maximum of values (units of values).
Summary summarize(const std::vector<double>& values);

/// The median of values (mean of the two middle values for even n), units of values.
double median(std::vector<double> values);

/// Percentile bootstrap interval of the mean of values (units of values): `resamples` resamples
/// of size n drawn with replacement with ugvmav::world::Rng(seed), so the same seed gives the
/// same interval; bounds are the (1 - confidence) / 2 and (1 + confidence) / 2 quantiles
/// (linear interpolation) of the resampled means. For n = 1, lower = upper = mean. confidence
/// must lie in (0, 1) and resamples be at least 1.
ConfidenceInterval bootstrapMeanInterval(const std::vector<double>& values,
                                         double confidence = 0.95, int resamples = 10000,
                                         std::uint64_t seed = 0);

/// The paired two-sided Wilcoxon signed-rank test of first against second (same length,
/// pair i is (first[i], second[i])). See WilcoxonResult.
WilcoxonResult wilcoxonSignedRank(const std::vector<double>& first,
                                  const std::vector<double>& second,
                                  WilcoxonMethod method = WilcoxonMethod::Automatic);

/// The same test given the paired differences first - second directly.
WilcoxonResult wilcoxonSignedRankOfDifferences(const std::vector<double>& differences,
                                               WilcoxonMethod method = WilcoxonMethod::Automatic);

/// Compares a positive metric (values >= 0, lower is better) between two arms over the same
/// pairs: per-pair ratios first / second with their mean (95% bootstrap, 10000 resamples, this
/// seed) and median, wins and ties, and the Wilcoxon test on the raw values.
PairedComparison comparePaired(const std::vector<double>& first, const std::vector<double>& second,
                               std::uint64_t seed = 0);

/// The standard normal CDF and quantile (world/random.hpp), here too.
using world::normalCdf;
using world::normalQuantile;

/// Number of pairs a two-sided paired test at level alpha needs to detect mean_difference with
/// this power, given the standard deviation of the differences (same units as the difference):
/// ceil(((z_{1 - alpha / 2} + z_power) * sd / |mean_difference|)^2), at least 1. Returns
/// std::numeric_limits<int>::max() when mean_difference is 0 or the count does not fit an int.
int pairsNeeded(double mean_difference, double standard_deviation_of_differences,
                double alpha = 0.05, double power = 0.8);

}  // namespace ugvmav::tools::study
