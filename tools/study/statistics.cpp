#include "tools/study/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "world/numeric.hpp"
#include "world/random.hpp"

namespace ugvmav::tools::study {
namespace {

void requireNonEmpty(const std::vector<double>& values, const char* what) {
  if (values.empty()) throw std::invalid_argument(std::string(what) + ": no values given");
}

void requireFinite(const std::vector<double>& values, const char* what) {
  for (const double value : values) {
    if (!std::isfinite(value)) {
      throw std::invalid_argument(std::string(what) + ": values must be finite (got " +
                                  std::to_string(value) + ")");
    }
  }
}

void requireSameLength(const std::vector<double>& first, const std::vector<double>& second,
                       const char* what) {
  if (first.size() != second.size()) {
    throw std::invalid_argument(std::string(what) + ": paired samples differ in length (" +
                                std::to_string(first.size()) + " vs " +
                                std::to_string(second.size()) + ")");
  }
}

double meanOf(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

// The quantile of sorted values at probability (linear interpolation between order statistics,
// position probability * (n - 1)).
double sortedQuantile(const std::vector<double>& sorted, double probability) {
  const double position = probability * static_cast<double>(sorted.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  if (below + 1 >= sorted.size()) return sorted.back();
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[below + 1] - sorted[below]);
}

// A uniform index in [0, count), unbiased (rejection of the incomplete top range of next()).
std::size_t drawIndex(world::Rng& rng, std::uint64_t count) {
  const std::uint64_t limit = (std::numeric_limits<std::uint64_t>::max() / count) * count;
  std::uint64_t draw = rng.next();
  while (draw >= limit) draw = rng.next();
  return static_cast<std::size_t>(draw % count);
}

// Ranked non-zero differences: doubled average ranks (integers: an average rank is a whole
// number or a half) and the sizes of the tie groups of |d|.
struct Ranking {
  std::vector<long long> doubled_ranks;  // per used difference, in |d| order
  std::vector<bool> positive;            // per used difference, same order
  std::vector<long long> tie_sizes;      // per group of equal |d|
};

Ranking rankDifferences(const std::vector<double>& nonzero) {
  std::vector<std::size_t> order(nonzero.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::fabs(nonzero[a]) < std::fabs(nonzero[b]);
  });
  Ranking ranking;
  ranking.doubled_ranks.resize(nonzero.size());
  ranking.positive.resize(nonzero.size());
  std::size_t start = 0;
  while (start < order.size()) {
    std::size_t end = start + 1;  // one past the tie group
    while (end < order.size() &&
           std::fabs(nonzero[order[end]]) == std::fabs(nonzero[order[start]])) {
      ++end;
    }
    // Ranks start + 1 .. end; their average doubled is (start + 1) + end.
    const long long doubled = static_cast<long long>(start + 1 + end);
    for (std::size_t k = start; k < end; ++k) {
      ranking.doubled_ranks[k] = doubled;
      ranking.positive[k] = nonzero[order[k]] > 0.0;
    }
    ranking.tie_sizes.push_back(static_cast<long long>(end - start));
    start = end;
  }
  return ranking;
}

// Exact two-sided p-value of the doubled W+ under the null (each sign + or - with probability
// 1/2, independently): the distribution of the sum of a random subset of the doubled ranks.
double exactPValue(const std::vector<long long>& doubled_ranks, long long doubled_plus) {
  const long long total = std::accumulate(doubled_ranks.begin(), doubled_ranks.end(), 0LL);
  std::vector<double> probability(static_cast<std::size_t>(total) + 1, 0.0);
  probability[0] = 1.0;
  long long reach = 0;  // largest sum reachable so far
  for (const long long rank : doubled_ranks) {
    reach += rank;
    for (long long sum = reach; sum >= 0; --sum) {
      const double without = probability[static_cast<std::size_t>(sum)];
      const double with = sum >= rank ? probability[static_cast<std::size_t>(sum - rank)] : 0.0;
      probability[static_cast<std::size_t>(sum)] = 0.5 * (without + with);
    }
  }
  double lower_tail = 0.0;  // P(W+ <= observed)
  double upper_tail = 0.0;  // P(W+ >= observed)
  for (long long sum = 0; sum <= total; ++sum) {
    const double p = probability[static_cast<std::size_t>(sum)];
    if (sum <= doubled_plus) lower_tail += p;
    if (sum >= doubled_plus) upper_tail += p;
  }
  return std::min(1.0, 2.0 * std::min(lower_tail, upper_tail));
}

// Normal-approximation two-sided p-value of W+ with the tie correction of the variance and a
// continuity correction of 0.5.
double normalPValue(long long n, const std::vector<long long>& tie_sizes, double plus) {
  const double count = static_cast<double>(n);
  const double mean = count * (count + 1.0) / 4.0;
  double tie_term = 0.0;
  for (const long long size : tie_sizes) {
    const double t = static_cast<double>(size);
    tie_term += t * t * t - t;
  }
  const double variance = count * (count + 1.0) * (2.0 * count + 1.0) / 24.0 - tie_term / 48.0;
  if (!(variance > 0.0)) return 1.0;
  const double distance = std::max(0.0, std::fabs(plus - mean) - 0.5);
  const double z = distance / std::sqrt(variance);
  return std::min(1.0, std::erfc(z / std::sqrt(2.0)));
}

}  // namespace

Summary summarize(const std::vector<double>& values) {
  requireNonEmpty(values, "summarize");
  requireFinite(values, "summarize");
  Summary summary;
  summary.count = static_cast<int>(values.size());
  summary.mean = meanOf(values);
  if (values.size() > 1) {
    double squares = 0.0;
    for (const double value : values) squares += (value - summary.mean) * (value - summary.mean);
    summary.standard_deviation = std::sqrt(squares / static_cast<double>(values.size() - 1));
  }
  const auto [minimum, maximum] = std::minmax_element(values.begin(), values.end());
  summary.minimum = *minimum;
  summary.maximum = *maximum;
  summary.median = median(values);
  return summary;
}

double median(std::vector<double> values) {
  requireNonEmpty(values, "median");
  requireFinite(values, "median");
  return world::median(std::move(values));
}

ConfidenceInterval bootstrapMeanInterval(const std::vector<double>& values, double confidence,
                                         int resamples, std::uint64_t seed) {
  requireNonEmpty(values, "bootstrapMeanInterval");
  requireFinite(values, "bootstrapMeanInterval");
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("bootstrapMeanInterval: confidence must lie in (0, 1) (got " +
                                std::to_string(confidence) + ")");
  }
  if (resamples < 1) {
    throw std::invalid_argument("bootstrapMeanInterval: resamples must be at least 1 (got " +
                                std::to_string(resamples) + ")");
  }
  ConfidenceInterval interval;
  interval.mean = meanOf(values);
  interval.lower = interval.upper = interval.mean;
  if (values.size() == 1) return interval;

  world::Rng rng(seed);
  const std::uint64_t count = values.size();
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& resampled_mean : means) {
    double sum = 0.0;
    for (std::uint64_t k = 0; k < count; ++k) sum += values[drawIndex(rng, count)];
    resampled_mean = sum / static_cast<double>(count);
  }
  std::sort(means.begin(), means.end());
  interval.lower = sortedQuantile(means, 0.5 * (1.0 - confidence));
  interval.upper = sortedQuantile(means, 0.5 * (1.0 + confidence));
  return interval;
}

WilcoxonResult wilcoxonSignedRankOfDifferences(const std::vector<double>& differences,
                                               WilcoxonMethod method) {
  requireNonEmpty(differences, "wilcoxonSignedRank");
  requireFinite(differences, "wilcoxonSignedRank");
  std::vector<double> nonzero;
  nonzero.reserve(differences.size());
  for (const double difference : differences) {
    if (difference != 0.0) nonzero.push_back(difference);
  }
  WilcoxonResult result;
  result.n_used = static_cast<int>(nonzero.size());
  result.zero_differences = static_cast<int>(differences.size() - nonzero.size());
  const bool exact = method == WilcoxonMethod::Exact ||
                     (method == WilcoxonMethod::Automatic && result.n_used <= kExactWilcoxonLimit);
  result.method = exact ? "exact" : "normal";
  if (nonzero.empty()) return result;  // p = 1, rank sums 0

  const Ranking ranking = rankDifferences(nonzero);
  long long doubled_plus = 0;
  long long doubled_minus = 0;
  for (std::size_t k = 0; k < ranking.doubled_ranks.size(); ++k) {
    (ranking.positive[k] ? doubled_plus : doubled_minus) += ranking.doubled_ranks[k];
  }
  result.positive_rank_sum = 0.5 * static_cast<double>(doubled_plus);
  result.negative_rank_sum = 0.5 * static_cast<double>(doubled_minus);
  result.p_value = exact ? exactPValue(ranking.doubled_ranks, doubled_plus)
                         : normalPValue(result.n_used, ranking.tie_sizes, result.positive_rank_sum);
  return result;
}

WilcoxonResult wilcoxonSignedRank(const std::vector<double>& first,
                                  const std::vector<double>& second, WilcoxonMethod method) {
  requireSameLength(first, second, "wilcoxonSignedRank");
  requireNonEmpty(first, "wilcoxonSignedRank");
  requireFinite(first, "wilcoxonSignedRank");
  requireFinite(second, "wilcoxonSignedRank");
  std::vector<double> differences(first.size());
  for (std::size_t i = 0; i < first.size(); ++i) differences[i] = first[i] - second[i];
  return wilcoxonSignedRankOfDifferences(differences, method);
}

PairedComparison comparePaired(const std::vector<double>& first, const std::vector<double>& second,
                               std::uint64_t seed) {
  requireSameLength(first, second, "comparePaired");
  requireNonEmpty(first, "comparePaired");
  requireFinite(first, "comparePaired");
  requireFinite(second, "comparePaired");
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (first[i] < 0.0 || second[i] < 0.0) {
      throw std::invalid_argument("comparePaired: the metric must be non-negative (pair " +
                                  std::to_string(i) + " has " + std::to_string(first[i]) + ", " +
                                  std::to_string(second[i]) + ")");
    }
  }
  PairedComparison comparison;
  comparison.pairs = static_cast<int>(first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (first[i] < second[i]) {
      ++comparison.first_wins;
    } else if (second[i] < first[i]) {
      ++comparison.second_wins;
    } else {
      ++comparison.ties;
    }
    if (second[i] == 0.0) {
      ++comparison.zero_denominator_pairs;
    } else {
      comparison.ratios.push_back(first[i] / second[i]);
    }
  }
  comparison.ratio_pairs = static_cast<int>(comparison.ratios.size());
  if (comparison.ratios.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    comparison.mean_ratio = {nan, nan, nan};
    comparison.median_ratio = nan;
  } else {
    comparison.mean_ratio = bootstrapMeanInterval(comparison.ratios, 0.95, 10000, seed);
    comparison.median_ratio = median(comparison.ratios);
  }
  comparison.wilcoxon = wilcoxonSignedRank(first, second);
  return comparison;
}

int pairsNeeded(double mean_difference, double standard_deviation_of_differences, double alpha,
                double power) {
  if (!std::isfinite(mean_difference)) {
    throw std::invalid_argument("pairsNeeded: mean_difference must be finite");
  }
  if (!(std::isfinite(standard_deviation_of_differences) &&
        standard_deviation_of_differences >= 0.0)) {
    throw std::invalid_argument(
        "pairsNeeded: standard_deviation_of_differences must be finite and non-negative (got " +
        std::to_string(standard_deviation_of_differences) + ")");
  }
  if (!(alpha > 0.0 && alpha < 1.0)) {
    throw std::invalid_argument("pairsNeeded: alpha must lie in (0, 1) (got " +
                                std::to_string(alpha) + ")");
  }
  if (!(power > 0.0 && power < 1.0)) {
    throw std::invalid_argument("pairsNeeded: power must lie in (0, 1) (got " +
                                std::to_string(power) + ")");
  }
  constexpr int kNever = std::numeric_limits<int>::max();
  if (mean_difference == 0.0) return kNever;
  const double z_sum = normalQuantile(1.0 - 0.5 * alpha) + normalQuantile(power);
  const double root = z_sum * standard_deviation_of_differences / std::fabs(mean_difference);
  const double pairs = root * root;
  // A little slack so a count that is whole up to rounding is not pushed to the next one.
  const double rounded = std::ceil(pairs * (1.0 - 1e-12));
  if (!(rounded < static_cast<double>(kNever))) return kNever;
  return std::max(1, static_cast<int>(rounded));
}

}  // namespace ugvmav::tools::study
