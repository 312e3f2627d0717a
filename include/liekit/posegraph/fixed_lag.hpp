// A fixed-lag smoother: the last N poses of a growing pose chain, solved at each step, with the
// older poses marginalized into a prior (optim/marginalization.hpp, reference notes 18.3-18.8).
//
//   liekit::posegraph::FixedLagSmoother<SE3d> smoother(10);     // N = 10, global-frame prior
//   int a = smoother.add_pose(SE3d::Identity());
//   smoother.add_prior(a, SE3d::Identity(), L0);                 // the gauge (see below)
//   for (each odometry z from pose a, sqrt-information L) {
//     const int b = smoother.add_pose(smoother.pose(a) * z);     // dead-reckoning guess
//     smoother.add_relative(a, b, z, L);                         // plus closures in the window
//     smoother.update();                                         // solve, then marginalize
//     a = b;
//   }
//
// How it works.  The smoother holds the window's poses (ids first..last, in a deque: references
// stay valid while a pose is in the window), the factors among them (relative and absolute
// poses, as optim/residuals.hpp) and the marginal priors left by the poses already dropped.
// update() builds an optim::Problem over the window, solves it with solve_sparse (a few LM
// iterations from the previous estimates), and then, while the window holds more than N poses,
// marginalizes the oldest ones at the solution: optim::marginalize removes them with every
// factor that reads them (an older prior included) and returns one prior on their Markov
// blanket (18.5), which becomes a factor of the window like any other.  The poses leave the
// window with their last estimate (marginalized_pose()).  A step's problem has at most N + (the
// poses added since the last update) variables, and its factors read window poses only, so the
// time per update depends on N and on the factors per pose, not on the length of the chain
// (last_problem_size() reports it).
//
// What is approximated.  Marginalization is exact for the quadratic model of the removed
// factors at the point it is taken (18.4-18.5): a prior stores its linearization point mu and
// its information, and they are never revisited, so later estimates of the blanket are
// combined with Jacobians from mu (the first-estimates view, 18.6: the prior is linear in
// e = x (-) mu).  On linear problems, or with exact measurements where every step lands on the
// truth, the smoother equals the batch solution over all poses so far; on noisy nonlinear data
// it differs by the linearization error of the frozen priors, small when the window's estimate
// of a pose has settled by the time the pose leaves (a longer window helps).  The prior also
// keeps only the information the removed factors carry: factors between a dropped pose and a
// pose added later cannot be expressed (add_relative requires both ends in the window).
//   The global frame has one more cost on long runs.  Its prior is linear in the body-frame
// errors e_i at mu, and the direction the data pins least, a rotation of the whole window
// about the first pose, moves each pose by its lever arm (its distance from the first pose).
// Once lever arm times rotation uncertainty is well above the noise, the second-order terms of
// that linearization move the window a little along that weak direction at every step (the
// figures: docs/posegraph.md).  Each pose then leaves with an error relative to its neighbours that
// the local frame does not have: for a long run whose factors after the first pose are all
// relative, PriorFrame::Local is the better choice.
//
// Gauge.  Pose graphs are invariant to a rigid motion of all poses: something must pin them.
// Global frame (the default, 18.6): an absolute prior (add_prior) on the first pose carries
// the gauge, and once that pose is marginalized its global-frame prior carries it on.  Local
// frame (18.8): the prior is written relative to an anchor of its blanket and moves with the
// window, so it holds no absolute information (an absolute factor marginalized in this frame keeps
// only what it says about the blanket relative to its anchor).  Whenever no factor of the window
// holds absolute information (no absolute prior in the window, no global prior that descends from
// one), the oldest pose of the window is held constant during the solve, at its current estimate.
// PriorFrame::None drops the removed factors without a prior: the plain sliding window, a baseline
// to compare the marginal prior against.
//
// Errors (std::invalid_argument, naming the id): ids not in the window, i == j, a window < 1,
// non-finite measurements.
#pragma once

#include <algorithm>
#include <deque>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "../detail/checks.hpp"
#include "../lie_group_base.hpp"
#include "../optim/lm_sparse.hpp"
#include "../optim/loss.hpp"
#include "../optim/marginalization.hpp"
#include "../optim/problem.hpp"
#include "../optim/residuals.hpp"

namespace liekit::posegraph {

enum class PriorFrame {
  Global,  // 18.6: e_i = log(mu_i^-1 x_i); carries absolute information (the default)
  Local,   // 18.8: relative to the blanket's first pose; moves with the window
  None,    // no prior: old factors are dropped (a plain sliding window, for comparison)
};

struct FixedLagOptions {
  int window = 10;  // N: poses kept after each update, >= 1
  PriorFrame frame = PriorFrame::Global;
  optim::SparseOptions solver = [] {
    optim::SparseOptions o;
    o.max_iterations = 10;  // a warm start from the previous step: a few iterations suffice
    return o;
  }();
  double rank_tolerance = 1e-9;  // optim::MarginalizationOptions::rank_tolerance
};

// The per-step problem of the last update().
struct FixedLagProblemSize {
  int variables = 0;        // poses in the window when it was solved
  int residual_blocks = 0;  // factors, priors included
  int residuals = 0;        // rows
  int priors = 0;           // marginal priors among the blocks
};

template <LieGroupType G>
class FixedLagSmoother {
  static_assert(std::is_same_v<G, typename G::Group>,
                "FixedLagSmoother stores owned group elements (SE3d, not a Map)");

 public:
  using Jacobian = typename G::Jacobian;
  using Options = FixedLagOptions;

  explicit FixedLagSmoother(const Options& options = Options()) : options_(options) {
    liekit::detail::require(options_.window >= 1, "posegraph::FixedLagSmoother",
                            "the window must hold at least one pose, got ", options_.window);
  }
  // options.window is replaced by `window`.
  FixedLagSmoother(int window, Options options) : FixedLagSmoother(with_window(options, window)) {}
  explicit FixedLagSmoother(int window) : FixedLagSmoother(window, Options()) {}

  // Appends a pose with its initial guess; ids are 0, 1, 2, ... in order of addition.
  int add_pose(const G& initial_guess) {
    liekit::detail::require(initial_guess.coeffs().allFinite(), "posegraph::FixedLagSmoother",
                            "the initial guess of pose ", next_id(), " is not finite");
    window_.push_back(initial_guess);
    return next_id() - 1;
  }

  // r = L log(z^-1 X_id): an absolute measurement of a pose of the window.
  void add_prior(int id, const G& z, const Jacobian& sqrt_information) {
    require_in_window(id);
    require_finite(z, sqrt_information, id);
    factors_.push_back(Factor{Kind::Absolute, {id}, z, sqrt_information, nullptr, nullptr, true});
  }

  // r = L log(z^-1 X_i^-1 X_j), cost 0.5 rho(|r|^2) with a loss (null: the plain square).
  void add_relative(int i, int j, const G& z, const Jacobian& sqrt_information,
                    std::shared_ptr<const optim::Loss> loss = nullptr) {
    require_in_window(i);
    require_in_window(j);
    liekit::detail::require(i != j, "posegraph::FixedLagSmoother", "relative factor from pose ", i,
                            " to itself");
    require_finite(z, sqrt_information, i);
    factors_.push_back(
        Factor{Kind::Relative, {i, j}, z, sqrt_information, std::move(loss), nullptr, false});
  }

  // Solves the window, then marginalizes (or, with PriorFrame::None, drops) its oldest poses
  // until at most N remain.  The summary is the solve's; with nothing to solve (no factor, or
  // no free pose) the solve is skipped and the summary says so.
  optim::SparseSummary update() {
    optim::SparseSummary summary;
    summary.message = "nothing to solve: no factor or no free pose in the window";
    if (window_.empty()) return summary;
    optim::Problem problem;
    std::vector<optim::Var<G>> vars;
    for (G& x : window_) vars.push_back(problem.add_variable(x));
    for (const Factor& f : factors_) add_block(problem, vars, f);
    const bool hold =
        std::none_of(factors_.begin(), factors_.end(), [](const Factor& f) { return f.absolute; });
    if (hold) problem.set_constant(vars.front());
    size_.variables = problem.num_variables();
    size_.residual_blocks = problem.num_residual_blocks();
    size_.residuals = problem.num_residuals();
    size_.priors = static_cast<int>(std::count_if(
        factors_.begin(), factors_.end(), [](const Factor& f) { return f.kind == Kind::Prior; }));

    if (problem.num_residuals() > 0 && problem.tangent_dim() > 0) {
      summary = optim::solve_sparse(problem, options_.solver);
    }

    const int excess = static_cast<int>(window_.size()) - options_.window;
    if (excess > 0) {
      if (hold) problem.set_constant(vars.front(), false);  // marginalize() needs it free
      marginalize_oldest(problem, excess);
    }
    return summary;
  }

  // The current estimate of a pose of the window.
  const G& pose(int id) const {
    require_in_window(id);
    return window_[static_cast<std::size_t>(id - first_id_)];
  }

  // The last estimate of a pose that left the window (frozen when it was marginalized).
  const G& marginalized_pose(int id) const {
    liekit::detail::require(id >= 0 && id < first_id_, "posegraph::FixedLagSmoother", "pose ", id,
                            " has not been marginalized (poses 0..", first_id_ - 1, " have)");
    return dropped_[static_cast<std::size_t>(id)];
  }

  // Ids of the window's poses, oldest first (consecutive).
  std::vector<int> window_ids() const {
    std::vector<int> ids;
    for (int id = first_id_; id < next_id(); ++id) ids.push_back(id);
    return ids;
  }

  int num_poses() const { return next_id(); }  // every pose added, marginalized or not
  int num_marginalized() const { return first_id_; }
  int num_factors() const { return static_cast<int>(factors_.size()); }  // priors included
  const FixedLagProblemSize& last_problem_size() const { return size_; }
  const Options& options() const { return options_; }

 private:
  enum class Kind { Relative, Absolute, Prior };
  struct Factor {
    Kind kind;
    std::vector<int> ids;  // pose ids, in the order the block reads them
    G z;
    Jacobian sqrt_information;
    std::shared_ptr<const optim::Loss> loss;
    std::shared_ptr<const optim::ResidualFunction> prior;  // Kind::Prior only
    bool absolute;  // holds absolute information (fixes the gauge)
  };

  static Options with_window(Options options, int window) {
    options.window = window;
    return options;
  }

  int next_id() const { return first_id_ + static_cast<int>(window_.size()); }

  void require_in_window(int id) const {
    liekit::detail::require(id >= first_id_ && id < next_id(), "posegraph::FixedLagSmoother",
                            "pose ", id, " is not in the window (poses ", first_id_, "..",
                            next_id() - 1, ")");
  }

  static void require_finite(const G& z, const Jacobian& L, int id) {
    liekit::detail::require(z.coeffs().allFinite() && L.allFinite(), "posegraph::FixedLagSmoother",
                            "non-finite measurement or sqrt-information on pose ", id);
  }

  void add_block(optim::Problem& problem, const std::vector<optim::Var<G>>& vars,
                 const Factor& f) const {
    const auto var = [&](int id) { return vars[static_cast<std::size_t>(id - first_id_)]; };
    switch (f.kind) {
      case Kind::Relative: {
        const int k = optim::add_relative_pose(problem, var(f.ids[0]), var(f.ids[1]), f.z,
                                               f.sqrt_information);
        if (f.loss) problem.set_loss(k, f.loss);
        break;
      }
      case Kind::Absolute:
        optim::add_absolute_pose(problem, var(f.ids[0]), f.z, f.sqrt_information);
        break;
      case Kind::Prior: {
        std::vector<int> indices;
        for (const int id : f.ids) indices.push_back(var(id).index);
        problem.add_residual(f.prior, std::move(indices));
        break;
      }
    }
  }

  // Removes the `count` oldest poses (variables 0..count-1 of `problem`, whose blocks are
  // factors_ in order) and the factors reading them; their prior on the blanket is appended.
  void marginalize_oldest(const optim::Problem& problem, int count) {
    const int last_removed = first_id_ + count - 1;
    std::vector<int> removed, blanket;
    std::vector<char> touched(factors_.size(), 0);
    bool absolute = false;
    for (std::size_t k = 0; k < factors_.size(); ++k) {
      const auto& ids = factors_[k].ids;
      if (std::none_of(ids.begin(), ids.end(), [&](int id) { return id <= last_removed; }))
        continue;
      touched[k] = 1;
      absolute = absolute || factors_[k].absolute;
      for (const int id : ids) {
        if (id > last_removed && std::find(blanket.begin(), blanket.end(), id) == blanket.end())
          blanket.push_back(id);
      }
    }
    for (int v = 0; v < count; ++v) removed.push_back(v);

    optim::MarginalizationOptions mo;
    mo.rank_tolerance = options_.rank_tolerance;
    optim::Marginalization m;
    if (options_.frame == PriorFrame::Global) {
      m = optim::marginalize(problem, removed, mo);
    } else if (options_.frame == PriorFrame::Local && blanket.size() >= 2) {
      m = optim::marginalize_local<G>(problem, removed, -1, mo);
      absolute = false;  // the local frame keeps the relative part only
    }
    // (Local with a blanket of one pose: relative factors say nothing about one pose alone.)

    std::vector<Factor> kept;
    for (std::size_t k = 0; k < factors_.size(); ++k) {
      if (!touched[k]) kept.push_back(std::move(factors_[k]));
    }
    if (m.prior) {
      Factor f{Kind::Prior, {}, G::Identity(), Jacobian::Identity(), nullptr, m.prior, absolute};
      for (const int v : m.blanket) f.ids.push_back(first_id_ + v);
      kept.push_back(std::move(f));
    }
    factors_ = std::move(kept);
    for (int v = 0; v < count; ++v) {
      dropped_.push_back(window_.front());
      window_.pop_front();
    }
    first_id_ += count;
  }

  Options options_;
  std::deque<G> window_;         // poses first_id_ .. next_id() - 1
  std::vector<G> dropped_;       // poses 0 .. first_id_ - 1, as they left the window
  std::vector<Factor> factors_;  // among window poses only
  int first_id_ = 0;
  FixedLagProblemSize size_;
};

}  // namespace liekit::posegraph
