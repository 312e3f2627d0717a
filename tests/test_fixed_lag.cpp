// The fixed-lag smoother (posegraph/fixed_lag.hpp): with a window over every pose it is the
// batch solution; with exact measurements it stays exact through thousands of
// marginalizations; on long noisy helices its error stays with the batch solution's and its
// window stays near the batch solution, nearer than a sliding window that drops old factors;
// its per-step problem keeps one size; bad input throws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/problem.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/fixed_lag.hpp"
#include "liekit/posegraph/synthetic.hpp"
#include "liekit/se2.hpp"
#include "liekit/se3.hpp"
#include "test_throws.hpp"

namespace test_fixed_lag {

using liekit_test::ThrowsNaming;

using liekit::SE2d;
using liekit::SE3d;
using liekit::optim::Problem;
using liekit::posegraph::Edge;
using liekit::posegraph::FixedLagOptions;
using liekit::posegraph::FixedLagSmoother;
using liekit::posegraph::Graph;
using liekit::posegraph::PriorFrame;

liekit::optim::SparseOptions tight() {
  liekit::optim::SparseOptions o;
  o.ftol = 1e-16;
  o.gtol = 1e-14;
  o.xtol = 1e-14;
  o.max_iterations = 200;
  return o;
}

FixedLagOptions options(int window, PriorFrame frame, const liekit::optim::SparseOptions& solver) {
  FixedLagOptions o;
  o.window = window;
  o.frame = frame;
  o.solver = solver;
  return o;
}

// The absolute prior on pose 0 (at the truth, sigma 0.01) that fixes the gauge of every
// smoother and every batch solution below.
template <class G>
typename G::Jacobian prior_sqrt_information() {
  return 100.0 * G::Jacobian::Identity();
}

// A graph fed to a smoother pose by pose: pose k arrives with the guess
// estimate(k - 1) * odometry, its odometry edge and the closures that end at it.  Closures whose
// older end has left the window are skipped; `used` collects every edge the smoother got (the
// batch solutions are over the same factors).
template <class G>
class Feeder {
 public:
  explicit Feeder(const Graph<G>& graph) : graph_(graph), into_(graph.initial.size()) {
    for (std::size_t e = 0; e < graph.edges.size(); ++e) {
      into_[static_cast<std::size_t>(graph.edges[e].j)].push_back(static_cast<int>(e));
    }
  }

  // Pose k (k = 0: the prior); then update().
  void feed(FixedLagSmoother<G>& s, int k) {
    if (k == 0) {
      ASSERT_EQ(s.add_pose(graph_.truth[0]), 0);
      s.add_prior(0, graph_.truth[0], prior_sqrt_information<G>());
      return;
    }
    const Edge<G>& odometry = graph_.edges[static_cast<std::size_t>(k - 1)];
    ASSERT_EQ(odometry.i, k - 1);
    ASSERT_EQ(s.add_pose(s.pose(k - 1) * odometry.measurement), k);
    for (const int e : into_[static_cast<std::size_t>(k)]) {
      const Edge<G>& edge = graph_.edges[static_cast<std::size_t>(e)];
      if (edge.i < s.num_marginalized()) {
        ++skipped_;
        continue;
      }
      s.add_relative(edge.i, edge.j, edge.measurement, edge.sqrt_information);
      used_.push_back(edge);
    }
  }

  const std::vector<Edge<G>>& used() const { return used_; }
  int skipped() const { return skipped_; }

 private:
  const Graph<G>& graph_;
  std::vector<std::vector<int>> into_;  // edges by their newer end
  std::vector<Edge<G>> used_;
  int skipped_ = 0;
};

// The batch solution over poses 0..n-1 of the edges among them and the prior on pose 0, from
// `start` (n poses).
template <class G>
std::vector<G> batch(std::vector<G> start, const std::vector<Edge<G>>& edges, const G& z0) {
  Problem p;
  std::vector<liekit::optim::Var<G>> v;
  for (G& x : start) v.push_back(p.add_variable(x));
  const int n = static_cast<int>(start.size());
  liekit::optim::add_absolute_pose(p, v[0], z0, prior_sqrt_information<G>());
  for (const Edge<G>& e : edges) {
    if (e.j >= n) continue;
    liekit::optim::add_relative_pose(p, v[static_cast<std::size_t>(e.i)],
                                     v[static_cast<std::size_t>(e.j)], e.measurement,
                                     e.sqrt_information);
  }
  const auto s = liekit::optim::solve_sparse(p, tight());
  EXPECT_TRUE(s.converged()) << s.message;
  return start;
}

// Every pose estimate of a smoother: the marginalized ones, then the window.
template <class G>
std::vector<G> estimates(const FixedLagSmoother<G>& s) {
  std::vector<G> x;
  for (int id = 0; id < s.num_marginalized(); ++id) x.push_back(s.marginalized_pose(id));
  for (const int id : s.window_ids()) x.push_back(s.pose(id));
  return x;
}

// max over the window of |smoother (-) reference| (tangent norm: metres and radians).
template <class G>
double window_gap(const FixedLagSmoother<G>& s, const std::vector<G>& reference) {
  double worst = 0;
  for (const int id : s.window_ids()) {
    worst = std::max(worst, s.pose(id).rminus(reference[static_cast<std::size_t>(id)]).norm());
  }
  return worst;
}

// ---- window over every pose: the batch solution ------------------------------------------

template <class G>
void window_covers_everything(PriorFrame frame) {
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = 60;
  opt.poses_per_lap = 10;
  opt.seed = 3;
  const auto graph = liekit::posegraph::make_synthetic_graph<G>(opt);
  FixedLagSmoother<G> s(100, options(100, frame, tight()));
  Feeder<G> feeder(graph);
  for (int k = 0; k < opt.num_poses; ++k) {
    feeder.feed(s, k);
    const auto summary = s.update();
    if (k > 0) {
      ASSERT_TRUE(summary.converged()) << k << " " << summary.message;
    }
  }
  EXPECT_EQ(s.num_marginalized(), 0);
  EXPECT_EQ(feeder.skipped(), 0);
  ASSERT_EQ(static_cast<int>(feeder.used().size()), static_cast<int>(graph.edges.size()));
  const std::vector<G> full = batch(graph.initial, graph.edges, graph.truth[0]);
  // The same problem solved to the same isolated minimum by both, stopping tolerances ~1e-14
  // relative on poses of size ~10: 1e-8.
  EXPECT_LT(window_gap(s, full), 1e-8);
}

TEST(FixedLag, WindowOverEveryPoseIsBatchSE2) {
  window_covers_everything<SE2d>(PriorFrame::Global);
  window_covers_everything<SE2d>(PriorFrame::Local);
}
TEST(FixedLag, WindowOverEveryPoseIsBatchSE3) {
  window_covers_everything<SE3d>(PriorFrame::Global);
  window_covers_everything<SE3d>(PriorFrame::Local);
}

// ---- exact measurements: exact after thousands of marginalizations ------------------------

// A wobbly helix with exact odometry and exact closures of span 3 and 7; every guess is off by
// ~0.05 so each step must solve.  The minimum is the truth with zero cost, and every prior is
// taken there (to the solver's tolerance), so nothing drifts.
template <class G>
void exact_chain(int n, PriorFrame frame, int poses_per_update) {
  constexpr int window = 10;
  std::mt19937_64 urbg(11);
  std::normal_distribution<double> normal;
  const auto noise = [&](double sigma) {
    typename G::Tangent t;
    for (int k = 0; k < G::Dof; ++k) t(k) = sigma * normal(urbg);
    return t;
  };
  typename G::Tangent motion = G::Tangent::Zero();
  motion(0) = 1.0;
  motion(G::Dof - 1) = 0.2;
  std::vector<G> truth{G::Identity()};
  for (int k = 1; k < n; ++k) truth.push_back(truth.back().rplus(motion + noise(0.1)));
  const typename G::Jacobian L = 20.0 * G::Jacobian::Identity();

  // Tolerances at rounding: on a zero-residual problem LM converges quadratically, so a few
  // steps reach it; 30 steps (accepted and rejected) are ample, and no update may run out.
  liekit::optim::SparseOptions solver;
  solver.ftol = 1e-14;
  solver.xtol = 1e-14;
  solver.gtol = 1e-14;
  solver.max_iterations = 30;
  FixedLagSmoother<G> s(window, options(window, frame, solver));
  ASSERT_EQ(s.add_pose(truth[0].rplus(noise(0.05))), 0);
  s.add_prior(0, truth[0], prior_sqrt_information<G>());
  double worst = 0;
  int checked = 0, iterations = 0, unconverged = 0;
  for (int k = 1; k < n; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const G z = truth[ku - 1].between(truth[ku]);
    ASSERT_EQ(s.add_pose((s.pose(k - 1) * z).rplus(noise(0.05))), k);
    s.add_relative(k - 1, k, z, L);
    for (const int span : {3, 7}) {
      if (k - span >= s.num_marginalized()) {
        s.add_relative(k - span, k, truth[ku - static_cast<std::size_t>(span)].between(truth[ku]),
                       L);
      }
    }
    if (k % poses_per_update != 0 && k + 1 < n) continue;
    const int before = s.num_marginalized();
    const auto summary = s.update();
    iterations += summary.iterations + summary.num_rejected_steps;
    unconverged += summary.converged() ? 0 : 1;
    for (int id = before; id < s.num_marginalized(); ++id, ++checked) {
      worst = std::max(worst,
                       s.marginalized_pose(id).rminus(truth[static_cast<std::size_t>(id)]).norm());
    }
  }
  for (const int id : s.window_ids()) {
    worst = std::max(worst, s.pose(id).rminus(truth[static_cast<std::size_t>(id)]).norm());
  }
  std::printf(
      "  %s, %d pose(s) per update: worst error %.1e, %.1f steps per update, %d "
      "updates stopped by max_iterations\n",
      frame == PriorFrame::Global ? "global" : "local", poses_per_update, worst,
      double(iterations) / (n / poses_per_update), unconverged);
  EXPECT_EQ(unconverged, 0);
  EXPECT_EQ(checked, n - window);
  EXPECT_EQ(s.num_marginalized(), n - window);
  // Each step solves to rounding (~1e-13 on poses of size ~1e2; measured worst 8e-12 in SE2,
  // 1e-10 in SE3); 1e-9 leaves room for the accumulation over ~1000 frozen priors.
  EXPECT_LT(worst, 1e-9);
}

// The sanitizer build (LIEKIT_TEST_LITE) runs chains a quarter as long: once the window of 10
// is full every step takes the same code path, and a longer chain only makes the bound harder.
#ifndef LIEKIT_TEST_LITE
constexpr int kChainDivisor = 1;
#else
constexpr int kChainDivisor = 4;
#endif

TEST(FixedLag, ExactMeasurementsStayExactSE2) {
  constexpr int n = 1200 / kChainDivisor;
  exact_chain<SE2d>(n, PriorFrame::Global, 1);
  exact_chain<SE2d>(n, PriorFrame::Local, 1);
  exact_chain<SE2d>(n, PriorFrame::Global, 3);  // three poses marginalized at once
}
TEST(FixedLag, ExactMeasurementsStayExactSE3) {
  constexpr int n = 700 / kChainDivisor;
  exact_chain<SE3d>(n, PriorFrame::Global, 1);
  exact_chain<SE3d>(n, PriorFrame::Local, 1);
  exact_chain<SE3d>(n, PriorFrame::Local, 3);
}

// ---- long noisy helices ---------------------------------------------------------------------

// |(x_a^-1 x_b) (-) (y_a^-1 y_b)|: how far two estimates disagree on the pose of b seen from a
// (invariant to a rigid motion of either estimate).
template <class G>
double relative_gap(const G& xa, const G& xb, const G& ya, const G& yb) {
  return xa.between(xb).rminus(ya.between(yb)).norm();
}

struct Errors {
  double window_absolute = 0;  // max over the window of |smoother (-) batch|
  double window_relative = 0;  // the same for each pose seen from the window's oldest
};

template <class G>
Errors window_errors(const FixedLagSmoother<G>& s, const std::vector<G>& reference) {
  Errors e;
  const auto ids = s.window_ids();
  const G& a = s.pose(ids.front());
  const G& ra = reference[static_cast<std::size_t>(ids.front())];
  for (const int id : ids) {
    const G& r = reference[static_cast<std::size_t>(id)];
    e.window_absolute = std::max(e.window_absolute, s.pose(id).rminus(r).norm());
    e.window_relative = std::max(e.window_relative, relative_gap(a, s.pose(id), ra, r));
  }
  return e;
}

// make_synthetic_graph's helix with 8 poses a lap (closures of span 8, inside a window of 12),
// three smoothers side by side: global prior, local prior, and the plain sliding window that
// drops old factors (its oldest pose held).  At checkpoints the batch solution over the poses
// so far is computed and compared with each window; at the end the estimate each pose had when
// it left the window is compared with the truth, next to the final batch solution's error.
struct HelixBounds {
  double window_relative;  // window against the batch, relative gap
  double relative_error;   // one-lap relative pose error, rms: smoother / batch
  double absolute_error;   // absolute error, rms per half of the run: smoother / batch
};

template <class G>
void long_helix(int num_poses, double climb, const HelixBounds& global_bounds,
                const HelixBounds& local_bounds) {
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = num_poses;
  opt.climb = climb;
  opt.poses_per_lap = 8;
  opt.seed = 5;
  const auto graph = liekit::posegraph::make_synthetic_graph<G>(opt);
  constexpr int window = 12;
  const liekit::optim::SparseOptions per_step = FixedLagOptions().solver;  // the defaults
  FixedLagSmoother<G> global(window, options(window, PriorFrame::Global, per_step));
  FixedLagSmoother<G> local(window, options(window, PriorFrame::Local, per_step));
  FixedLagSmoother<G> dropping(window, options(window, PriorFrame::None, per_step));
  Feeder<G> fg(graph), fl(graph), fd(graph);

  const std::vector<int> checkpoints = {num_poses / 4, num_poses / 2, num_poses - 1};
  std::vector<G> full;
  for (int k = 0; k < num_poses; ++k) {
    fg.feed(global, k);
    fl.feed(local, k);
    fd.feed(dropping, k);
    global.update();
    local.update();
    dropping.update();
    if (std::find(checkpoints.begin(), checkpoints.end(), k) == checkpoints.end()) continue;
    full = batch(estimates(global), fg.used(), graph.truth[0]);
    const Errors g = window_errors(global, full), l = window_errors(local, full),
                 d = window_errors(dropping, full);
    std::printf(
        "  pose %4d, window vs batch: relative gap global %.1e local %.1e dropping %.1e;"
        " absolute gap global %.1e local %.1e dropping %.1e\n",
        k, g.window_relative, l.window_relative, d.window_relative, g.window_absolute,
        l.window_absolute, d.window_absolute);
    EXPECT_LT(g.window_relative, global_bounds.window_relative) << k;
    EXPECT_LT(l.window_relative, local_bounds.window_relative) << k;
    // The marginal prior is what makes the window the batch's: without it (old factors
    // dropped) the window is more than ten times farther off.
    EXPECT_LT(g.window_relative, 0.1 * d.window_relative) << k;
    EXPECT_LT(l.window_relative, 0.1 * d.window_relative) << k;
  }
  // Every closure has both ends in the window (span 8 < 12): all three saw the batch's factors.
  EXPECT_EQ(fg.skipped() + fl.skipped() + fd.skipped(), 0);
  ASSERT_EQ(fg.used().size(), graph.edges.size());

  // The estimate of each pose when it left the window, against the truth.
  const int m = global.num_marginalized();
  ASSERT_EQ(m, num_poses - window);
  const auto truth = [&](int id) { return graph.truth[static_cast<std::size_t>(id)]; };
  const auto at_batch = [&](int id) { return full[static_cast<std::size_t>(id)]; };
  const auto at_global = [&](int id) { return global.marginalized_pose(id); };
  const auto at_local = [&](int id) { return local.marginalized_pose(id); };
  const auto at_dropping = [&](int id) { return dropping.marginalized_pose(id); };
  constexpr int lap = 8;
  const auto rms_relative = [&](const auto& x, int from, int to) {
    double sum = 0;
    for (int id = from; id < to; ++id) {
      const double e = relative_gap(x(id), x(id + lap), truth(id), truth(id + lap));
      sum += e * e;
    }
    return std::sqrt(sum / (to - from));
  };
  const auto rms_absolute = [&](const auto& x, int from, int to) {
    double sum = 0;
    for (int id = from; id < to; ++id) sum += x(id).rminus(truth(id)).squaredNorm();
    return std::sqrt(sum / (to - from));
  };
  for (const auto& [from, to] : {std::pair{0, m / 2}, std::pair{m / 2, m - lap}}) {
    const double rb = rms_relative(at_batch, from, to), rg = rms_relative(at_global, from, to),
                 rl = rms_relative(at_local, from, to), rd = rms_relative(at_dropping, from, to);
    const double ab = rms_absolute(at_batch, from, to), ag = rms_absolute(at_global, from, to),
                 al = rms_absolute(at_local, from, to), ad = rms_absolute(at_dropping, from, to);
    std::printf(
        "  poses %4d..%4d vs truth, rms: one-lap relative error batch %.4f global %.4f "
        "local %.4f dropping %.4f; absolute error batch %.3f global %.3f local %.3f "
        "dropping %.3f\n",
        from, to - 1, rb, rg, rl, rd, ab, ag, al, ad);
    EXPECT_LT(rg, global_bounds.relative_error * rb) << from;
    EXPECT_LT(rl, local_bounds.relative_error * rb) << from;
    EXPECT_LT(ag, global_bounds.absolute_error * ab) << from;
    EXPECT_LT(al, local_bounds.absolute_error * ab) << from;
    EXPECT_LT(std::max(ag, al), ad) << from;
  }
}

// Bounds, with the values measured on these graphs (tangent norms: metres and radians):
// - window against the batch restricted to it, seen from the window's oldest pose: 1e-3
//   (measured <= 1e-4: the linearization error of priors frozen a few steps after their poses
//   were added, next to per-edge noise of 0.05 m / 0.01 rad; the plain sliding window is off
//   by 0.05..0.1).  Absolute gaps are printed, not bounded: the window's place in the world
//   carries the drift of the whole run, which the batch corrects with Jacobians the frozen
//   priors no longer have (measured 3e-3..0.1 with a prior, 0.4..1.2 without).
// - the one-lap relative pose error of each pose when it left the window: within 1.2x the
//   final batch's (measured 1.01x..1.04x: the smoother lacks only the closures that arrive
//   after the pose left).
// - absolute error, rms per half of the run: within 2x the batch's (measured 0.85x..1.12x),
//   whose own error is a random walk of the odometry noise: not growing faster than it is the
//   "no divergence".
constexpr HelixBounds kStrict{1e-3, 1.2, 2.0};

// The sanitizer build skips the two SE3 helices (72 s there): past the first window they run
// the code paths of the SE2 helix (the one test of the dropping window) and of the SE3 tests
// above, which it does run; what they add is statistics over many poses, which the Release
// build checks.
#ifndef LIEKIT_TEST_LITE
constexpr bool kLongSE3Helices = true;
#else
constexpr bool kLongSE3Helices = false;
#endif

TEST(FixedLag, LongHelixStaysWithBatchSE2) {
  long_helix<SE2d>(1200, 0.0, kStrict, kStrict);
}
// A flat helix (a circle in space): the window stays within ~50 m of the first pose.
TEST(FixedLag, LongFlatHelixStaysWithBatchSE3) {
  if (!kLongSE3Helices) GTEST_SKIP() << "Release build only (see kLongSE3Helices)";
  long_helix<SE3d>(600, 0.0, kStrict, kStrict);
}
// The rising helix (0.1 m a pose, 100 m at the end) shows the limit of the global frame (see
// fixed_lag.hpp): a rotation of the window about the first pose, the direction the data pins
// least, moves its poses by the lever arm, and the global prior's model of it is linear in the
// body frames at mu; as the lever arm grows the window wanders in that direction a little at
// each step (measured: the oldest pose moves 0.09 m in its last update at pose 1000, 0.003 m
// on the flat helix), so each pose leaves with an error relative to its neighbours the local
// frame does not have.  Bounds for the global frame: window relative gap 1e-3, one-lap error
// 5x the batch's (measured 1.2x and 3.8x over the two halves), absolute error 2.5x (1.5x and
// 1.9x).
TEST(FixedLag, LongRisingHelixGlobalFrameWandersSE3) {
  if (!kLongSE3Helices) GTEST_SKIP() << "Release build only (see kLongSE3Helices)";
  long_helix<SE3d>(1000, 0.1, {1e-3, 5.0, 2.5}, kStrict);
}

// ---- constant size per step ---------------------------------------------------------------

template <class G>
void constant_size(PriorFrame frame) {
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = 300;
  opt.poses_per_lap = 6;
  opt.seed = 8;
  const auto graph = liekit::posegraph::make_synthetic_graph<G>(opt);
  constexpr int window = 15;
  FixedLagSmoother<G> s(window, options(window, frame, FixedLagOptions().solver));
  Feeder<G> feeder(graph);
  liekit::posegraph::FixedLagProblemSize steady;
  for (int k = 0; k < opt.num_poses; ++k) {
    feeder.feed(s, k);
    s.update();
    const auto& size = s.last_problem_size();
    EXPECT_LE(size.variables, window + 1);
    EXPECT_LE(static_cast<int>(s.window_ids().size()), window);
    if (k < 3 * window) continue;
    if (k == 3 * window) steady = size;
    // Past the warm-up the window is periodic: window + 1 poses, their odometry and closures
    // and exactly one prior (each prior reads the next pose to leave, so it is replaced).
    EXPECT_EQ(size.variables, steady.variables) << k;
    EXPECT_EQ(size.residual_blocks, steady.residual_blocks) << k;
    EXPECT_EQ(size.residuals, steady.residuals) << k;
    EXPECT_EQ(size.priors, 1) << k;
  }
  EXPECT_EQ(steady.variables, window + 1);
  // odometry (window) + closures of span 6 (window + 1 - 6) + the prior
  EXPECT_EQ(steady.residual_blocks, window + (window + 1 - 6) + 1);
  EXPECT_EQ(s.num_marginalized(), opt.num_poses - window);
}

TEST(FixedLag, ProblemSizeIsConstantSE2) {
  constant_size<SE2d>(PriorFrame::Global);
  constant_size<SE2d>(PriorFrame::Local);
}
TEST(FixedLag, ProblemSizeIsConstantSE3) {
  constant_size<SE3d>(PriorFrame::Global);
  constant_size<SE3d>(PriorFrame::Local);
}

// ---- bad input ---------------------------------------------------------------------------------

// f() throws std::invalid_argument naming the smoother and `what`.
template <class F>
void expect_invalid(F f, const std::string& what) {
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(f, {"posegraph::FixedLagSmoother", what}));
}

TEST(FixedLag, BadInputThrows) {
  expect_invalid([] { FixedLagSmoother<SE2d>(0); }, "at least one pose, got 0");
  expect_invalid([] { FixedLagSmoother<SE2d>(-3); }, "at least one pose, got -3");

  FixedLagSmoother<SE2d> s(2);
  EXPECT_FALSE(s.update().converged());  // no pose yet: nothing to solve, nothing breaks
  EXPECT_TRUE(s.window_ids().empty());
  const SE2d z = SE2d::from_xy_theta(1.0, 0.0, 0.1);
  const SE2d::Jacobian L = SE2d::Jacobian::Identity();
  EXPECT_EQ(s.add_pose(SE2d::Identity()), 0);
  // Nothing to solve: the window's only pose has no factor.
  EXPECT_FALSE(s.update().converged());
  s.add_prior(0, SE2d::Identity(), L);
  for (int k = 1; k < 5; ++k) {
    EXPECT_EQ(s.add_pose(s.pose(k - 1) * z), k);
    s.add_relative(k - 1, k, z, L);
    EXPECT_TRUE(s.update().converged()) << k;
  }
  EXPECT_EQ(s.window_ids(), (std::vector<int>{3, 4}));
  EXPECT_EQ(s.num_marginalized(), 3);

  expect_invalid([&] { s.add_relative(2, 4, z, L); }, "pose 2");  // marginalized
  expect_invalid([&] { s.add_relative(3, 5, z, L); }, "pose 5");  // not added yet
  expect_invalid([&] { s.add_relative(-1, 4, z, L); }, "pose -1");
  expect_invalid([&] { s.add_relative(4, 4, z, L); }, "pose 4");
  expect_invalid([&] { s.add_prior(1, z, L); }, "pose 1");
  expect_invalid([&] { s.pose(0); }, "pose 0");
  expect_invalid([&] { s.pose(7); }, "pose 7");
  expect_invalid([&] { s.marginalized_pose(3); }, "pose 3");  // still in the window
  expect_invalid([&] { s.marginalized_pose(-2); }, "pose -2");
  SE2d::Jacobian bad = L;
  bad(1, 1) = std::nan("");
  expect_invalid([&] { s.add_relative(3, 4, z, bad); }, "pose 3");
  SE2d not_finite = z;
  not_finite.coeffs()(0) = std::nan("");
  expect_invalid([&] { s.add_pose(not_finite); }, "pose 5");
  // Nothing was added by the failed calls.
  EXPECT_EQ(s.num_poses(), 5);
  EXPECT_EQ(s.window_ids(), (std::vector<int>{3, 4}));
  // The marginalized poses are kept, and the dead-reckoned chain is still consistent.
  EXPECT_LT(s.marginalized_pose(2).rminus(z * z).norm(), 1e-9);
  EXPECT_LT(s.pose(4).rminus(z * z * z * z).norm(), 1e-9);
}

}  // namespace test_fixed_lag
