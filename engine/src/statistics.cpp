#include "statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace dst {

BlockingCurve AnalyseBlocking(const std::vector<double>& x) {
  BlockingCurve c;
  const std::size_t n = x.size();
  c.samples = n;
  if (n < 4) return c;
  std::vector<double> blocks = x;
  std::size_t block_size = 1;
  while (blocks.size() >= 4) {
    const double m = static_cast<double>(blocks.size());
    const double mean = std::accumulate(blocks.begin(), blocks.end(), 0.0) / m;
    double var = 0.0;
    for (double b : blocks) var += (b - mean) * (b - mean);
    var /= (m - 1.0);
    const double s = std::sqrt(var / m);
    c.levels.push_back({block_size, blocks.size(), s, s / std::sqrt(2.0 * (m - 1.0))});
    std::vector<double> next(blocks.size() / 2);
    for (std::size_t k = 0; k < next.size(); ++k) next[k] = 0.5 * (blocks[2 * k] + blocks[2 * k + 1]);
    blocks.swap(next);
    block_size *= 2;
  }
  const auto& L = c.levels;
  c.plateau = L.size() - 1;
  for (std::size_t l = 0; l + 1 < L.size(); ++l) {
    if (L[l + 1].se - L[l].se <= L[l].se_err) {
      c.plateau = l;
      c.plateau_found = true;
      break;
    }
  }
  c.samples_needed = kMinPlateauBlocks << (c.plateau + 1);
  c.converged = c.plateau_found && n >= c.samples_needed;
  c.err = L[c.plateau].se;
  for (std::size_t l = 0; l < L.size(); ++l)
    if ((n >> l) >= kMinPlateauBlocks) c.err = std::max(c.err, L[l].se);
  return c;
}

Estimate BlockAverage(const std::vector<double>& x) {
  Estimate e;
  e.converged = false;
  if (x.empty()) {
    e.value = std::numeric_limits<double>::quiet_NaN();
    e.err = std::numeric_limits<double>::infinity();
    return e;
  }
  e.value = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  const BlockingCurve c = AnalyseBlocking(x);
  e.err = c.err;
  e.converged = c.converged;
  return e;
}

std::vector<double> LinearisedRatio(const std::vector<double>& a, const std::vector<double>& b, double* ratio) {
  const std::size_t n = a.size();
  const double mean_b = n ? std::accumulate(b.begin(), b.end(), 0.0) / static_cast<double>(n) : 0.0;
  if (n == 0 || b.size() != n || mean_b == 0.0) {
    *ratio = std::numeric_limits<double>::quiet_NaN();
    return {};
  }
  const double mean_a = std::accumulate(a.begin(), a.end(), 0.0) / static_cast<double>(n);
  const double r = mean_a / mean_b;
  // First-order (delta method): r_hat - r ~ mean of (a_t - r b_t)/<b>.
  std::vector<double> linearised(n);
  for (std::size_t t = 0; t < n; ++t) linearised[t] = (a[t] - r * b[t]) / mean_b;
  *ratio = r;
  return linearised;
}

Estimate RatioOfMeans(const std::vector<double>& a, const std::vector<double>& b) {
  Estimate e;
  const std::vector<double> linearised = LinearisedRatio(a, b, &e.value);
  if (linearised.empty()) {
    e.err = std::numeric_limits<double>::infinity();
    e.converged = false;
    return e;
  }
  const Estimate lin = BlockAverage(linearised);
  e.err = lin.err;
  e.converged = lin.converged;
  return e;
}

double HalvesDriftZ(const std::vector<double>& x) {
  if (x.size() < 8) return std::numeric_limits<double>::infinity();
  const std::size_t half = x.size() / 2;
  const Estimate a = BlockAverage(std::vector<double>(x.begin(), x.begin() + half));
  const Estimate b = BlockAverage(std::vector<double>(x.begin() + half, x.end()));
  const double sigma = std::hypot(a.err, b.err);
  const double diff = std::abs(a.value - b.value);
  if (sigma > 0) return diff / sigma;
  return diff > 0 ? std::numeric_limits<double>::infinity() : 0.0;
}

std::size_t DetectTransientMser(const std::vector<double>& x) {
  constexpr std::size_t kBatch = 5;
  const std::size_t nb = x.size() / kBatch;
  if (nb < 4) return 0;
  std::vector<double> b(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    double s = 0.0;
    for (std::size_t q = 0; q < kBatch; ++q) s += x[k * kBatch + q];
    b[k] = s / kBatch;
  }
  // Suffix sums give every tail's variance in one pass.
  std::vector<double> s1(nb + 1, 0.0), s2(nb + 1, 0.0);
  for (std::size_t k = nb; k-- > 0;) {
    s1[k] = s1[k + 1] + b[k];
    s2[k] = s2[k + 1] + b[k] * b[k];
  }
  std::size_t best_d = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= nb / 2; ++d) {
    const double m = static_cast<double>(nb - d);
    const double mean = s1[d] / m;
    const double ss = std::max(0.0, s2[d] - m * mean * mean);
    const double mser = ss / (m * m);
    if (mser < best) {
      best = mser;
      best_d = d;
    }
  }
  return best_d * kBatch;
}

}  // namespace dst
