// Costs and the chi^2 outlier report of a pose graph at given poses.
//
// Each edge's error is chi^2_e = r_e^T Omega_e r_e with r_e = log(Z_e^-1 X_i^-1 X_j) (graph.hpp).
// For a correct model and Gaussian noise, chi^2_e at the true poses follows a chi^2 distribution
// with dof(G) degrees of freedom (3 for SE2, 6 for SE3); at the estimate it is a little smaller
// (the fit absorbs part of the noise), so the test below is slightly conservative.  An edge whose
// chi^2_e exceeds the `confidence` quantile is reported as an outlier.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "../detail/checks.hpp"
#include "graph.hpp"

namespace liekit::posegraph {

// P(k/2, x/2): the chi^2 cumulative distribution with k degrees of freedom, by the series of the
// regularized lower incomplete gamma function for x < k + 2 and its continued fraction beyond
// (Numerical Recipes' gammp split), both to rounding.
inline double chi2_cdf(double x, int k) {
  liekit::detail::require(k >= 1, "posegraph::chi2_cdf", "degrees of freedom must be >= 1");
  if (!(x > 0)) return 0.0;
  const double a = 0.5 * k, z = 0.5 * x;
  const double log_prefix = a * std::log(z) - z - std::lgamma(a);
  if (z < a + 1) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000 && std::abs(term) > 1e-17 * std::abs(sum); ++n) {
      term *= z / (a + n);
      sum += term;
    }
    return std::exp(log_prefix) * sum;
  }
  // Lentz's continued fraction for the upper function Q(a, z).
  const double tiny = 1e-300;
  double b = z + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int n = 1; n < 1000; ++n) {
    const double an = -n * (n - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return 1 - std::exp(log_prefix) * h;
}

// The p-quantile of chi^2 with k degrees of freedom, by bisection on chi2_cdf (to 1e-12 relative).
inline double chi2_quantile(double p, int k) {
  liekit::detail::require(p > 0 && p < 1, "posegraph::chi2_quantile", "p must be in (0, 1), got ",
                          p);
  double lo = 0, hi = k + 10.0;
  while (chi2_cdf(hi, k) < p) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2_cdf(mid, k) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct EdgeReport {
  double cost = 0;            // 0.5 sum_e chi^2_e
  double threshold = 0;       // the chi^2 quantile edges are compared with
  std::vector<double> chi2;   // per edge
  std::vector<int> outliers;  // edges with chi^2_e > threshold, increasing
};

template <LieGroupType G>
EdgeReport edge_report(const Graph<G>& graph, const std::vector<G>& poses,
                       double confidence = 0.999) {
  liekit::detail::require(poses.size() == graph.initial.size(), "posegraph::edge_report",
                          "one pose per graph pose needed");
  EdgeReport out;
  out.threshold = chi2_quantile(confidence, G::Dof);
  out.chi2.reserve(graph.edges.size());
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const Edge<G>& e = graph.edges[k];
    const typename G::Tangent r = e.measurement
                                      .between(poses[static_cast<std::size_t>(e.i)].between(
                                          poses[static_cast<std::size_t>(e.j)]))
                                      .log();
    const double c = r.dot(e.information * r);
    out.chi2.push_back(c);
    out.cost += 0.5 * c;
    if (!(c <= out.threshold)) out.outliers.push_back(static_cast<int>(k));  // NaN is reported
  }
  return out;
}

}  // namespace liekit::posegraph
