#include "tools/study/statistics.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "world/random.hpp"

namespace study = ugvmav::tools::study;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Exact two-sided signed-rank p-value by enumerating all 2^n sign assignments of these doubled
// ranks (twice the average ranks, so halves stay whole); observed_doubled_plus is 2 W+.
double bruteForcePValue(const std::vector<long long>& doubled_ranks,
                        long long observed_doubled_plus) {
  const std::size_t n = doubled_ranks.size();
  const std::uint64_t assignments = std::uint64_t{1} << n;
  std::uint64_t at_most = 0;
  std::uint64_t at_least = 0;
  for (std::uint64_t mask = 0; mask < assignments; ++mask) {
    long long plus = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (mask & (std::uint64_t{1} << k)) plus += doubled_ranks[k];
    }
    if (plus <= observed_doubled_plus) ++at_most;
    if (plus >= observed_doubled_plus) ++at_least;
  }
  const double tail = static_cast<double>(std::min(at_most, at_least));
  return std::min(1.0, 2.0 * tail / static_cast<double>(assignments));
}

// Doubled ranks of |d| for differences with no ties in |d| (test-side ranking by sorting), and
// 2 W+.
std::pair<std::vector<long long>, long long> distinctDoubledRanks(
    const std::vector<double>& differences) {
  std::vector<double> magnitudes;
  for (const double d : differences) magnitudes.push_back(std::fabs(d));
  std::vector<double> sorted = magnitudes;
  std::sort(sorted.begin(), sorted.end());
  std::vector<long long> doubled;
  long long plus = 0;
  for (std::size_t i = 0; i < differences.size(); ++i) {
    const auto position = std::lower_bound(sorted.begin(), sorted.end(), magnitudes[i]);
    const long long rank = static_cast<long long>(position - sorted.begin()) + 1;
    doubled.push_back(2 * rank);
    if (differences[i] > 0) plus += 2 * rank;
  }
  return {doubled, plus};
}

// n differences drawn from a normal of this mean and unit standard deviation.
std::vector<double> normalDifferences(std::uint64_t seed, int n, double mean) {
  ugvmav::world::Rng rng(seed);
  std::vector<double> values(static_cast<std::size_t>(n));
  for (double& value : values) value = rng.gaussian(mean, 1.0);
  return values;
}

// Darwin's Zea mays data (cross- minus self-fertilised height, eighths of an inch), the
// textbook example of the signed-rank test: W- = 24, exact two-sided p = 0.041259765625.
const std::vector<double> kDarwin = {6, 8, 14, 16, 23, 24, 28, 29, 41, -48, 49, 56, 60, -67, 75};

// Differences with ties in |d|; ranks by hand: |1| -> 1.5, |2| -> 4, 3 -> 6, |4| -> 8, 5 -> 10,
// 6 -> 11, |7| -> 12. W+ = 52.5, W- = 25.5.
const std::vector<double> kTied = {1, -1, 2, 2, -2, 3, 4, -4, 4, 5, 6, -7};
const std::vector<long long> kTiedDoubledRanks = {3, 3, 8, 8, 8, 12, 16, 16, 16, 20, 22, 24};
constexpr long long kTiedDoubledPlus = 3 + 8 + 8 + 12 + 16 + 16 + 20 + 22;  // 105 = 2 * 52.5

}  // namespace

TEST_CASE("summarize and median of small hand-computed samples", "[statistics]") {
  SECTION("odd n") {
    const study::Summary summary = study::summarize({3, 1, 4, 1, 5});
    CHECK(summary.count == 5);
    CHECK_THAT(summary.mean, WithinAbs(2.8, 1e-12));
    CHECK_THAT(summary.standard_deviation, WithinAbs(std::sqrt(3.2), 1e-12));  // 12.8 / 4
    CHECK(summary.median == 3.0);
    CHECK(summary.minimum == 1.0);
    CHECK(summary.maximum == 5.0);
  }
  SECTION("even n") {
    const study::Summary summary = study::summarize({4, 8, 15, 16, 23, 42});
    CHECK(summary.count == 6);
    CHECK_THAT(summary.mean, WithinAbs(18.0, 1e-12));
    CHECK_THAT(summary.standard_deviation, WithinAbs(std::sqrt(182.0), 1e-12));  // 910 / 5
    CHECK(summary.median == 15.5);
    CHECK(summary.minimum == 4.0);
    CHECK(summary.maximum == 42.0);
  }
  SECTION("one value") {
    const study::Summary summary = study::summarize({7.5});
    CHECK(summary.count == 1);
    CHECK(summary.mean == 7.5);
    CHECK(summary.standard_deviation == 0.0);
    CHECK(summary.median == 7.5);
  }
  CHECK(study::median({5}) == 5.0);
  CHECK(study::median({2, 1}) == 1.5);
  CHECK(study::median({9, 2, 7}) == 7.0);
  CHECK(study::median({10, 1, 3, 2}) == 2.5);
}

TEST_CASE("Wilcoxon exact p matches brute-force enumeration without ties", "[statistics]") {
  // |d| ranks by hand: 6, 2, 7, 3, 5, 9, 1, 8, 10, 4; negatives have ranks 2, 5, 8.
  const std::vector<double> differences = {1.5, -0.3, 2.2, 0.7, -1.1, 3.4, 0.2, -2.8, 4.1, 0.9};
  const std::vector<double> second(differences.size(), 10.0);
  std::vector<double> first;
  for (const double d : differences) first.push_back(10.0 + d);
  const study::WilcoxonResult result = study::wilcoxonSignedRank(first, second);
  CHECK(result.method == "exact");
  CHECK(result.n_used == 10);
  CHECK(result.negative_rank_sum == 15.0);
  CHECK(result.positive_rank_sum == 40.0);
  const std::vector<long long> doubled = {12, 4, 14, 6, 10, 18, 2, 16, 20, 8};
  CHECK_THAT(result.p_value, WithinAbs(bruteForcePValue(doubled, 80), 1e-12));

  // Random samples of n = 8 .. 14 with a shift, ranked test-side.
  for (int n = 8; n <= 14; ++n) {
    const std::vector<double> sample = normalDifferences(100 + n, n, 0.4);
    const auto [ranks, plus] = distinctDoubledRanks(sample);
    const study::WilcoxonResult random = study::wilcoxonSignedRankOfDifferences(sample);
    CHECK(random.positive_rank_sum * 2 == static_cast<double>(plus));
    CHECK_THAT(random.p_value, WithinAbs(bruteForcePValue(ranks, plus), 1e-12));
  }
}

TEST_CASE("Wilcoxon reproduces textbook values", "[statistics]") {
  const study::WilcoxonResult darwin = study::wilcoxonSignedRankOfDifferences(kDarwin);
  CHECK(darwin.n_used == 15);
  CHECK(darwin.negative_rank_sum == 24.0);
  CHECK(darwin.positive_rank_sum == 96.0);
  CHECK_THAT(darwin.p_value, WithinAbs(0.041259765625, 1e-12));
  CHECK(darwin.method == "exact");

  // All differences of one sign: p = 2 / 2^n.
  CHECK_THAT(study::wilcoxonSignedRankOfDifferences({1, 2, 3, 4, 5}).p_value,
             WithinAbs(2.0 / 32.0, 1e-15));
  CHECK_THAT(study::wilcoxonSignedRankOfDifferences({-1, -2, -3, -4, -5, -6}).p_value,
             WithinAbs(2.0 / 64.0, 1e-15));
  // One difference: p = 1 (capped: both tails have probability 1/2).
  CHECK(study::wilcoxonSignedRankOfDifferences({3.0}).p_value == 1.0);

  // Normal approximation forced on Darwin's data: mean 60, variance 15 * 16 * 31 / 24 = 310,
  // z = (96 - 60 - 0.5) / sqrt(310).
  const study::WilcoxonResult normal =
      study::wilcoxonSignedRankOfDifferences(kDarwin, study::WilcoxonMethod::Normal);
  CHECK(normal.method == "normal");
  CHECK_THAT(normal.p_value, WithinAbs(std::erfc(35.5 / std::sqrt(310.0) / std::sqrt(2.0)), 1e-12));
  CHECK_THAT(normal.p_value, WithinAbs(0.04377, 1e-4));
}

TEST_CASE("Wilcoxon ties use average ranks", "[statistics]") {
  const study::WilcoxonResult result = study::wilcoxonSignedRankOfDifferences(kTied);
  CHECK(result.n_used == 12);
  CHECK(result.positive_rank_sum == 52.5);
  CHECK(result.negative_rank_sum == 25.5);
  CHECK(result.method == "exact");
  CHECK_THAT(result.p_value,
             WithinAbs(bruteForcePValue(kTiedDoubledRanks, kTiedDoubledPlus), 1e-12));

  // Normal with tie correction: tie groups of 2, 3, 3 remove (6 + 24 + 24) / 48 from the
  // variance 12 * 13 * 25 / 24 = 162.5.
  const study::WilcoxonResult normal =
      study::wilcoxonSignedRankOfDifferences(kTied, study::WilcoxonMethod::Normal);
  const double z = (52.5 - 39.0 - 0.5) / std::sqrt(162.5 - 54.0 / 48.0);
  CHECK_THAT(normal.p_value, WithinAbs(std::erfc(z / std::sqrt(2.0)), 1e-12));
}

TEST_CASE("Wilcoxon is symmetric in the arms and drops zero differences", "[statistics]") {
  const std::vector<double> first = {12.0, 9.5, 14.0, 10.0, 11.0, 8.0, 13.5, 10.0, 15.0, 9.0};
  const std::vector<double> second = {10.0, 10.0, 11.0, 10.0, 12.5, 7.0, 11.0, 10.0, 12.0, 8.0};
  const study::WilcoxonResult forward = study::wilcoxonSignedRank(first, second);
  const study::WilcoxonResult backward = study::wilcoxonSignedRank(second, first);
  CHECK(forward.n_used == 8);
  CHECK(forward.zero_differences == 2);
  CHECK(forward.positive_rank_sum == backward.negative_rank_sum);
  CHECK(forward.negative_rank_sum == backward.positive_rank_sum);
  CHECK_THAT(forward.p_value, WithinAbs(backward.p_value, 1e-15));
  CHECK(forward.positive_rank_sum + forward.negative_rank_sum == 8.0 * 9.0 / 2.0);

  std::vector<double> with_zeros = kDarwin;
  with_zeros.insert(with_zeros.begin() + 3, 0.0);
  with_zeros.push_back(0.0);
  with_zeros.push_back(-0.0);
  const study::WilcoxonResult darwin = study::wilcoxonSignedRankOfDifferences(with_zeros);
  CHECK(darwin.n_used == 15);
  CHECK(darwin.zero_differences == 3);
  CHECK(darwin.negative_rank_sum == 24.0);
  CHECK_THAT(darwin.p_value, WithinAbs(0.041259765625, 1e-12));

  const study::WilcoxonResult equal = study::wilcoxonSignedRank({1, 2, 3}, {1, 2, 3});
  CHECK(equal.n_used == 0);
  CHECK(equal.zero_differences == 3);
  CHECK(equal.p_value == 1.0);
  CHECK(equal.positive_rank_sum == 0.0);
  CHECK(equal.negative_rank_sum == 0.0);
}

TEST_CASE("Wilcoxon normal approximation agrees with the exact test near n = 50", "[statistics]") {
  for (int n = 40; n <= 50; n += 2) {
    for (const double shift : {0.0, 0.2, 0.35}) {
      // Continuous differences (no ties) and rounded ones (heavy ties, tie correction).
      std::vector<double> continuous = normalDifferences(7000 + n, n, shift);
      std::vector<double> rounded = continuous;
      for (double& value : rounded) value = std::round(4.0 * value);
      for (const auto& sample : {continuous, rounded}) {
        const study::WilcoxonResult exact =
            study::wilcoxonSignedRankOfDifferences(sample, study::WilcoxonMethod::Exact);
        const study::WilcoxonResult normal =
            study::wilcoxonSignedRankOfDifferences(sample, study::WilcoxonMethod::Normal);
        CHECK(exact.method == "exact");
        CHECK(normal.method == "normal");
        CHECK(exact.positive_rank_sum == normal.positive_rank_sum);
        CHECK_THAT(exact.p_value, WithinAbs(normal.p_value, 0.01));
      }
    }
  }
  // The automatic method switches above kExactWilcoxonLimit used differences.
  CHECK(study::wilcoxonSignedRankOfDifferences(normalDifferences(1, 50, 0.1)).method == "exact");
  const std::vector<double> large = normalDifferences(2, 60, 0.1);
  CHECK(study::wilcoxonSignedRankOfDifferences(large).method == "normal");
  // Zeros do not count towards the limit.
  std::vector<double> padded = normalDifferences(3, 50, 0.1);
  padded.insert(padded.end(), 5, 0.0);
  CHECK(study::wilcoxonSignedRankOfDifferences(padded).method == "exact");
  // Forcing the exact method above the limit works and agrees too.
  CHECK_THAT(study::wilcoxonSignedRankOfDifferences(large, study::WilcoxonMethod::Exact).p_value,
             WithinAbs(study::wilcoxonSignedRankOfDifferences(large).p_value, 0.01));
}

TEST_CASE("bootstrap interval of the mean", "[statistics]") {
  const std::vector<double> values = {2.1, 3.4, 1.9, 5.2, 4.4, 3.3, 2.8, 6.1, 3.9, 2.5};
  const study::ConfidenceInterval first = study::bootstrapMeanInterval(values, 0.95, 2000, 11);
  const study::ConfidenceInterval again = study::bootstrapMeanInterval(values, 0.95, 2000, 11);
  const study::ConfidenceInterval other = study::bootstrapMeanInterval(values, 0.95, 2000, 12);
  CHECK(first.lower == again.lower);
  CHECK(first.upper == again.upper);
  CHECK((first.lower != other.lower || first.upper != other.upper));
  CHECK_THAT(first.mean, WithinAbs(3.56, 1e-12));
  CHECK(first.lower < first.mean);
  CHECK(first.mean < first.upper);
  CHECK(first.lower >= 1.9);
  CHECK(first.upper <= 6.1);
  // A narrower confidence gives a nested interval (same seed, same resampled means).
  const study::ConfidenceInterval narrow = study::bootstrapMeanInterval(values, 0.5, 2000, 11);
  CHECK(narrow.lower >= first.lower);
  CHECK(narrow.upper <= first.upper);

  const study::ConfidenceInterval single = study::bootstrapMeanInterval({4.2});
  CHECK(single.mean == 4.2);
  CHECK(single.lower == 4.2);
  CHECK(single.upper == 4.2);

  // Large normal sample: width close to 2 * 1.96 * sd / sqrt(n).
  const std::vector<double> sample = normalDifferences(2024, 400, 5.0);
  const study::ConfidenceInterval large = study::bootstrapMeanInterval(sample, 0.95, 10000, 3);
  CHECK_THAT(large.upper - large.lower, WithinRel(2.0 * 1.96 / std::sqrt(400.0), 0.15));
  // Tighter, against the sample's own spread: the bootstrap standard error of the mean is
  // sd * sqrt((n - 1) / n) / sqrt(n); the percentile interval spans about +-1.96 of it.
  const study::Summary summary = study::summarize(sample);
  const double standard_error = summary.standard_deviation * std::sqrt(399.0 / 400.0) / 20.0;
  CHECK_THAT(large.upper - large.lower, WithinRel(2.0 * 1.959964 * standard_error, 0.03));
  CHECK_THAT(0.5 * (large.lower + large.upper), WithinAbs(large.mean, 0.1 * standard_error));

  // Two values {0, 1}: resampled means are 0, 0.5, 1 with probability 1/4, 1/2, 1/4, so the
  // 95% and 60% intervals are [0, 1] and the 40% interval is [0.5, 0.5].
  const std::vector<double> pair = {0.0, 1.0};
  const study::ConfidenceInterval wide = study::bootstrapMeanInterval(pair, 0.95, 10000, 9);
  CHECK(wide.lower == 0.0);
  CHECK(wide.upper == 1.0);
  const study::ConfidenceInterval sixty = study::bootstrapMeanInterval(pair, 0.6, 10000, 9);
  CHECK(sixty.lower == 0.0);
  CHECK(sixty.upper == 1.0);
  const study::ConfidenceInterval forty = study::bootstrapMeanInterval(pair, 0.4, 10000, 9);
  CHECK(forty.lower == 0.5);
  CHECK(forty.upper == 0.5);
  CHECK(large.lower < large.mean);
  CHECK(large.mean < large.upper);
}

TEST_CASE("comparePaired counts wins and ties and takes ratios", "[statistics]") {
  const std::vector<double> first = {10, 20, 30, 40, 5};
  const std::vector<double> second = {20, 20, 15, 0, 10};
  const study::PairedComparison comparison = study::comparePaired(first, second, 5);
  CHECK(comparison.pairs == 5);
  CHECK(comparison.first_wins == 2);
  CHECK(comparison.second_wins == 2);
  CHECK(comparison.ties == 1);
  CHECK(comparison.zero_denominator_pairs == 1);
  CHECK(comparison.ratio_pairs == 4);
  CHECK(comparison.ratios == std::vector<double>{0.5, 1.0, 2.0, 0.5});
  CHECK_THAT(comparison.mean_ratio.mean, WithinAbs(1.0, 1e-12));
  CHECK(comparison.mean_ratio.lower <= 1.0);
  CHECK(comparison.mean_ratio.upper >= 1.0);
  CHECK(comparison.mean_ratio.lower >= 0.5);
  CHECK(comparison.mean_ratio.upper <= 2.0);
  CHECK(comparison.median_ratio == 0.75);
  // Wilcoxon on the raw values: differences -10, 0, 15, 40, -5.
  CHECK(comparison.wilcoxon.n_used == 4);
  CHECK(comparison.wilcoxon.zero_differences == 1);
  CHECK(comparison.wilcoxon.positive_rank_sum == 3.0 + 4.0);
  CHECK(comparison.wilcoxon.negative_rank_sum == 2.0 + 1.0);

  // Deterministic for a seed.
  const study::PairedComparison again = study::comparePaired(first, second, 5);
  CHECK(again.mean_ratio.lower == comparison.mean_ratio.lower);
  CHECK(again.mean_ratio.upper == comparison.mean_ratio.upper);

  // Every denominator zero: no ratios.
  const study::PairedComparison none = study::comparePaired({1, 0}, {0, 0}, 1);
  CHECK(none.ratio_pairs == 0);
  CHECK(none.zero_denominator_pairs == 2);
  CHECK(std::isnan(none.median_ratio));
  CHECK(std::isnan(none.mean_ratio.mean));
  CHECK(none.second_wins == 1);
  CHECK(none.ties == 1);
}

TEST_CASE("normal quantile and pairs needed", "[statistics]") {
  CHECK_THAT(study::normalQuantile(0.975), WithinAbs(1.959963984540054, 1e-12));
  CHECK_THAT(study::normalQuantile(0.8), WithinAbs(0.8416212335729143, 1e-12));
  CHECK_THAT(study::normalQuantile(0.5), WithinAbs(0.0, 1e-15));
  CHECK_THAT(study::normalQuantile(0.025), WithinAbs(-1.959963984540054, 1e-12));
  CHECK_THAT(study::normalQuantile(1e-10), WithinAbs(-6.361340902404056, 1e-9));
  CHECK_THAT(study::normalCdf(1.959963984540054), WithinAbs(0.975, 1e-15));
  for (const double p : {1e-12, 1e-6, 0.001, 0.02, 0.02425, 0.1, 0.3, 0.6, 0.9, 0.99, 0.999999}) {
    CHECK_THAT(study::normalCdf(study::normalQuantile(p)), WithinRel(p, 1e-9));
  }

  // ((1.95996 + 0.84162) * 0.5 / 0.1)^2 = 196.2 -> 197.
  CHECK(study::pairsNeeded(0.1, 0.5) == 197);
  CHECK(study::pairsNeeded(-0.1, 0.5) == 197);
  CHECK(study::pairsNeeded(0.0, 0.5) == std::numeric_limits<int>::max());
  CHECK(study::pairsNeeded(1.0, 0.0) == 1);
  // alpha 0.01, power 0.9: ((2.5758 + 1.2816) * 2)^2 = 59.5 -> 60.
  CHECK(study::pairsNeeded(0.5, 1.0, 0.01, 0.9) == 60);
  CHECK(study::pairsNeeded(1e-9, 1.0) == std::numeric_limits<int>::max());
}

TEST_CASE("invalid input throws std::invalid_argument", "[statistics]") {
  const std::vector<double> empty;
  const std::vector<double> three = {1, 2, 3};
  const std::vector<double> two = {1, 2};
  CHECK_THROWS_AS(study::summarize(empty), std::invalid_argument);
  CHECK_THROWS_AS(study::median(empty), std::invalid_argument);
  CHECK_THROWS_AS(study::summarize({1.0, std::nan("")}), std::invalid_argument);
  CHECK_THROWS_AS(study::bootstrapMeanInterval(empty), std::invalid_argument);
  CHECK_THROWS_AS(study::bootstrapMeanInterval(three, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(study::bootstrapMeanInterval(three, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(study::bootstrapMeanInterval(three, 1.5), std::invalid_argument);
  CHECK_THROWS_AS(study::bootstrapMeanInterval(three, 0.95, 0), std::invalid_argument);
  CHECK_THROWS_AS(study::wilcoxonSignedRank(three, two), std::invalid_argument);
  CHECK_THROWS_AS(study::wilcoxonSignedRank(empty, empty), std::invalid_argument);
  CHECK_THROWS_AS(study::wilcoxonSignedRankOfDifferences(empty), std::invalid_argument);
  CHECK_THROWS_AS(study::comparePaired(three, two, 1), std::invalid_argument);
  CHECK_THROWS_AS(study::comparePaired(empty, empty, 1), std::invalid_argument);
  CHECK_THROWS_AS(study::comparePaired({1, -2}, {1, 2}, 1), std::invalid_argument);
  CHECK_THROWS_AS(study::comparePaired({1, 2}, {1, std::numeric_limits<double>::infinity()}, 1),
                  std::invalid_argument);
  CHECK_THROWS_AS(study::normalQuantile(0.0), std::invalid_argument);
  CHECK_THROWS_AS(study::normalQuantile(1.0), std::invalid_argument);
  CHECK_THROWS_AS(study::pairsNeeded(0.1, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(study::pairsNeeded(0.1, 1.0, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(study::pairsNeeded(0.1, 1.0, 0.05, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(study::pairsNeeded(std::nan(""), 1.0), std::invalid_argument);
}
