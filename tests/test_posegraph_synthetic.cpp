// Synthetic pose graphs (posegraph/synthetic.hpp): for every shape and group of make_graph the
// sizes, the exact measurements without noise, the noise statistics against the sigmas, the
// outliers, reproducibility from the seed, the geometry and the loop closures of each shape, the
// option checks and the generation time; and the helix of make_synthetic_graph, solved.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/synthetic.hpp"
#include "test_throws.hpp"

namespace test_posegraph_synthetic {

using liekit_test::ThrowsNaming;

using liekit::SE2d;
using liekit::SE3d;
namespace optim = liekit::optim;
namespace pg = liekit::posegraph;
using pg::GeneratorOptions;
using pg::Shape;

template <class G_, Shape shape_, int cells_ = 20>
struct Case {
  using G = G_;
  static GeneratorOptions options() {
    GeneratorOptions o;
    o.shape = shape_;
    o.num_poses = 2500;
    o.poses_per_ring = 50;
    o.cells = cells_;
    return o;
  }
};
using Cases = ::testing::Types<Case<SE3d, Shape::Sphere>, Case<SE3d, Shape::Torus>,
                               Case<SE2d, Shape::Grid>, Case<SE3d, Shape::Grid, 8>,
                               Case<SE2d, Shape::Manhattan>, Case<SE3d, Shape::Manhattan>>;

template <class C>
class Generator : public ::testing::Test {};
TYPED_TEST_SUITE(Generator, Cases);

template <class G>
const G& at(const std::vector<G>& v, int k) {
  return v[static_cast<std::size_t>(k)];
}

template <class G>
G truth_between(const pg::Graph<G>& graph, const pg::Edge<G>& e) {
  return at(graph.truth, e.i).between(at(graph.truth, e.j));
}

// n = log((X_i^-1 X_j)^-1 Z): the noise drawn for an edge.
template <class G>
typename G::Tangent noise_of(const pg::Graph<G>& graph, const pg::Edge<G>& e) {
  return e.measurement.rminus(truth_between(graph, e));
}

template <class G>
typename G::Tangent sigmas(double translation, double rotation) {
  typename G::Tangent s;
  s.template head<G::PointDim>().setConstant(translation);
  s.template tail<G::Dof - G::PointDim>().setConstant(rotation);
  return s;
}

TYPED_TEST(Generator, SizesAndInformation) {
  using G = typename TypeParam::G;
  const GeneratorOptions o = TypeParam::options();
  const auto r = pg::make_graph<G>(o);
  const auto& g = r.graph;
  ASSERT_EQ(g.num_poses(), o.num_poses);
  ASSERT_EQ(g.truth.size(), g.initial.size());
  ASSERT_EQ(r.num_odometry, o.num_poses - 1);
  ASSERT_GT(g.edges.size(), static_cast<std::size_t>(r.num_odometry));  // closures exist
  EXPECT_TRUE(r.outliers.empty());
  EXPECT_TRUE(g.ids.empty());
  const auto odo = sigmas<G>(o.odometry_translation_sigma, o.odometry_rotation_sigma);
  const auto loop = sigmas<G>(o.loop_translation_sigma, o.loop_rotation_sigma);
  for (std::size_t k = 0; k < g.edges.size(); ++k) {
    const auto& e = g.edges[k];
    const bool odometry = static_cast<int>(k) < r.num_odometry;
    if (odometry) {
      EXPECT_EQ(e.i, static_cast<int>(k));
      EXPECT_EQ(e.j, static_cast<int>(k) + 1);
    } else {
      EXPECT_LT(e.i, e.j);
      EXPECT_GE(e.i, 0);
      EXPECT_LT(e.j, o.num_poses);
    }
    // exact: the diagonal entries are 1/sigma and 1/sigma^2 of the same double
    const typename G::Tangent s = odometry ? odo : loop;
    const typename G::Jacobian L = s.cwiseInverse().asDiagonal();
    ASSERT_EQ(e.sqrt_information, L);
    ASSERT_EQ(e.information, (L.transpose() * L).eval());
  }
}

// Without noise every measurement is the true relative pose, up to the round-off of one
// composition (1e-12 on |Z (-) X_i^-1 X_j| with translations of at most ~60); the chained
// odometry then reproduces the truth up to round-off accumulated over 2500 compositions (1e-8).
TYPED_TEST(Generator, ExactWithoutNoise) {
  using G = typename TypeParam::G;
  GeneratorOptions o = TypeParam::options();
  o.add_noise = false;
  const auto r = pg::make_graph<G>(o);
  for (const auto& e : r.graph.edges) {
    ASSERT_LE(e.measurement.rminus(truth_between(r.graph, e)).norm(), 1e-12)
        << "edge " << e.i << " " << e.j;
  }
  for (int k = 0; k < r.graph.num_poses(); ++k) {
    ASSERT_LE(at(r.graph.initial, k).rminus(at(r.graph.truth, k)).norm(), 1e-8) << "pose " << k;
  }
  // the same structure as the noisy graph of the same seed
  o.add_noise = true;
  const auto noisy = pg::make_graph<G>(o);
  ASSERT_EQ(noisy.graph.edges.size(), r.graph.edges.size());
  for (std::size_t k = 0; k < r.graph.edges.size(); ++k) {
    EXPECT_EQ(noisy.graph.edges[k].i, r.graph.edges[k].i);
    EXPECT_EQ(noisy.graph.edges[k].j, r.graph.edges[k].j);
  }
}

// The noise of each coordinate, odometry and closures apart: its mean within 5 standard errors
// (sigma / sqrt(N)) of 0 and its mean square within 5 standard errors (sigma^2 sqrt(2 / N)) of
// sigma^2.  N >= 1000 edges per kind here, so the bounds are about 15% of sigma^2.
TYPED_TEST(Generator, NoiseMatchesSigmas) {
  using G = typename TypeParam::G;
  GeneratorOptions o = TypeParam::options();
  o.odometry_translation_sigma = 0.03;
  o.odometry_rotation_sigma = 0.005;
  o.loop_translation_sigma = 0.2;
  o.loop_rotation_sigma = 0.04;
  const auto r = pg::make_graph<G>(o);
  const auto check = [&](int first, int last, const typename G::Tangent& sigma, const char* kind) {
    const double N = last - first;
    ASSERT_GE(N, 1000) << kind;
    typename G::Tangent sum = G::Tangent::Zero(), sum2 = G::Tangent::Zero();
    for (int k = first; k < last; ++k) {
      const auto n = noise_of(r.graph, r.graph.edges[static_cast<std::size_t>(k)]);
      sum += n;
      sum2 += n.cwiseProduct(n);
    }
    for (int c = 0; c < G::Dof; ++c) {
      const double s = sigma(c);
      EXPECT_LE(std::abs(sum(c) / N), 5 * s / std::sqrt(N)) << kind << " mean of coordinate " << c;
      EXPECT_LE(std::abs(sum2(c) / N - s * s), 5 * s * s * std::sqrt(2 / N))
          << kind << " mean square of coordinate " << c;
    }
  };
  check(0, r.num_odometry, sigmas<G>(0.03, 0.005), "odometry");
  check(r.num_odometry, static_cast<int>(r.graph.edges.size()), sigmas<G>(0.2, 0.04), "closures");
}

// Outliers: round(fraction * closures) closures, and exactly those, differ from the graph of the
// same seed without outliers; an outlier's whitened error is >= 10 sqrt(Dof) (the generator's
// promise), an inlier's < 5 sqrt(Dof) (a chi^2(Dof) beyond 25 Dof has probability < 1e-14).
TYPED_TEST(Generator, OutliersAreTheReportedEdges) {
  using G = typename TypeParam::G;
  GeneratorOptions o = TypeParam::options();
  const auto clean = pg::make_graph<G>(o);
  o.outlier_fraction = 0.2;
  const auto r = pg::make_graph<G>(o);
  const int closures = static_cast<int>(r.graph.edges.size()) - r.num_odometry;
  ASSERT_EQ(r.graph.edges.size(), clean.graph.edges.size());
  ASSERT_EQ(static_cast<long>(r.outliers.size()), std::lround(0.2 * closures));
  const std::set<int> reported(r.outliers.begin(), r.outliers.end());
  ASSERT_EQ(reported.size(), r.outliers.size());
  EXPECT_TRUE(std::is_sorted(r.outliers.begin(), r.outliers.end()));
  const double dof = G::Dof;
  for (std::size_t k = 0; k < r.graph.edges.size(); ++k) {
    const auto& e = r.graph.edges[k];
    const bool outlier = reported.count(static_cast<int>(k)) > 0;
    if (outlier) {
      ASSERT_GE(static_cast<int>(k), r.num_odometry);
    }
    EXPECT_EQ(e.measurement.coeffs() != clean.graph.edges[k].measurement.coeffs(), outlier)
        << "edge " << k;
    const double whitened = (e.sqrt_information * noise_of(r.graph, e)).norm();
    if (outlier) {
      EXPECT_GE(whitened, 10 * std::sqrt(dof)) << "edge " << k;
    } else {
      EXPECT_LT(whitened, 5 * std::sqrt(dof)) << "edge " << k;
    }
  }
  o.outlier_fraction = 1.0;
  EXPECT_EQ(static_cast<int>(pg::make_graph<G>(o).outliers.size()), closures);
}

TYPED_TEST(Generator, ReproducibleFromTheSeed) {
  using G = typename TypeParam::G;
  GeneratorOptions o = TypeParam::options();
  o.outlier_fraction = 0.1;
  const auto a = pg::make_graph<G>(o), b = pg::make_graph<G>(o);
  o.seed = 2;
  const auto c = pg::make_graph<G>(o);
  ASSERT_EQ(a.graph.edges.size(), b.graph.edges.size());
  EXPECT_EQ(a.outliers, b.outliers);
  for (std::size_t k = 0; k < a.graph.edges.size(); ++k) {
    ASSERT_EQ(a.graph.edges[k].measurement.coeffs(), b.graph.edges[k].measurement.coeffs());
  }
  for (int k = 0; k < a.graph.num_poses(); ++k) {
    ASSERT_EQ(at(a.graph.truth, k).coeffs(), at(b.graph.truth, k).coeffs());
    ASSERT_EQ(at(a.graph.initial, k).coeffs(), at(b.graph.initial, k).coeffs());
  }
  // another seed: other noise (the first odometry edge), other outliers
  EXPECT_NE(a.graph.edges[0].measurement.coeffs(), c.graph.edges[0].measurement.coeffs());
  EXPECT_NE(a.outliers, c.outliers);
}

// Loop closures are kept with loop_closure_probability p: with p = 0.5 their count is within
// 5 standard deviations of the binomial mean over the candidates (the closures at p = 1; the
// walk is the same, as a candidate draws its coin whatever p is).
TYPED_TEST(Generator, ClosureProbability) {
  using G = typename TypeParam::G;
  GeneratorOptions o = TypeParam::options();
  const auto all = pg::make_graph<G>(o);
  o.loop_closure_probability = 0.0;
  EXPECT_EQ(static_cast<int>(pg::make_graph<G>(o).graph.edges.size()), o.num_poses - 1);
  o.loop_closure_probability = 0.5;
  const double candidates = static_cast<double>(all.graph.edges.size()) - all.num_odometry;
  const double kept =
      static_cast<double>(pg::make_graph<G>(o).graph.edges.size()) - all.num_odometry;
  EXPECT_LE(std::abs(kept - 0.5 * candidates), 5 * std::sqrt(0.25 * candidates));
}

// ---- geometry and closures per shape (independent of the generator's code) -------------------

int ring_of(int k, int per_ring) {
  return k / per_ring;
}

// Every closure (i, j) joins j to the nearest pose of the ring before (or, for the torus, ring 0
// from the last ring), and with p = 1 every pose from ring 1 on has one.
void check_ring_closures(const pg::GeneratedGraph<SE3d>& r, const GeneratorOptions& o, bool wrap) {
  const auto& g = r.graph;
  const int P = o.poses_per_ring, rings = (o.num_poses + P - 1) / P;
  std::multiset<std::pair<int, int>> expected;
  for (int k = P; k < o.num_poses; ++k) expected.emplace(ring_of(k, P) - 1, k);
  if (wrap) {
    for (int k = (rings - 1) * P; k < o.num_poses; ++k) expected.emplace(0, k);
  }
  std::multiset<std::pair<int, int>> got;
  for (std::size_t e = static_cast<std::size_t>(r.num_odometry); e < g.edges.size(); ++e) {
    const int i = g.edges[e].i, j = g.edges[e].j;
    got.emplace(ring_of(i, P), j);
    const double d = (at(g.truth, i).translation() - at(g.truth, j).translation()).norm();
    for (int m = ring_of(i, P) * P; m < (ring_of(i, P) + 1) * P; ++m) {
      ASSERT_LE(d, (at(g.truth, m).translation() - at(g.truth, j).translation()).norm())
          << "closure " << i << " " << j << " is not to the nearest pose of its ring";
    }
  }
  EXPECT_EQ(got, expected);
}

TEST(Sphere, GeometryAndClosures) {
  GeneratorOptions o;
  o.shape = Shape::Sphere;
  o.num_poses = 2500;
  o.poses_per_ring = 50;
  o.add_noise = false;
  const auto r = pg::make_graph<SE3d>(o);
  for (const SE3d& x : r.graph.truth) {
    const Eigen::Vector3d t = x.translation();
    ASSERT_NEAR(t.norm(), o.radius, 1e-12 * o.radius);
    // body z is the outward normal (the robot drives on the surface)
    ASSERT_LE((x.rotation_matrix().col(2) - t / t.norm()).norm(), 1e-12);
  }
  check_ring_closures(r, o, false);
  EXPECT_EQ(static_cast<int>(r.graph.edges.size()), 2499 + 2450);  // as sphere2500: 4949 edges
}

TEST(Torus, GeometryAndClosures) {
  GeneratorOptions o;
  o.shape = Shape::Torus;
  o.num_poses = 1000;
  o.poses_per_ring = 40;
  o.radius = 30;
  o.tube_radius = 8;
  o.add_noise = false;
  const auto r = pg::make_graph<SE3d>(o);
  for (const SE3d& x : r.graph.truth) {
    const Eigen::Vector3d t = x.translation();
    const Eigen::Vector3d centre = o.radius * Eigen::Vector3d(t(0), t(1), 0).normalized();
    ASSERT_NEAR((t - centre).norm(), o.tube_radius, 1e-12 * o.radius);
    ASSERT_LE((x.rotation_matrix().col(2) - (t - centre) / o.tube_radius).norm(), 1e-12);
  }
  check_ring_closures(r, o, true);
}

// The lattice walk: poses on cells of the box, each step one cell along the body x axis after a
// turn of a multiple of 90 degrees; with p = 1 the closures are exactly (first visit, revisit)
// for every pose entering a cell visited before.
void check_grid(const pg::GeneratedGraph<SE3d>& r, const GeneratorOptions& o, bool planar) {
  const auto& g = r.graph;
  std::map<std::array<long, 3>, int> first;
  std::set<std::pair<int, int>> expected;
  for (int k = 0; k < g.num_poses(); ++k) {
    const SE3d& x = at(g.truth, k);
    const Eigen::Vector3d c = x.translation() / o.cell_size;
    std::array<long, 3> cell{};
    for (int a = 0; a < 3; ++a) {
      cell[static_cast<std::size_t>(a)] = std::lround(c(a));
      ASSERT_NEAR(c(a), static_cast<double>(cell[static_cast<std::size_t>(a)]), 1e-12);
      ASSERT_GE(cell[static_cast<std::size_t>(a)], 0);
      ASSERT_LT(cell[static_cast<std::size_t>(a)], (planar && a == 2) ? 1 : o.cells);
    }
    const Eigen::Matrix3d R = x.rotation_matrix();
    ASSERT_LE((R - R.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-12);
    if (planar) {
      ASSERT_LE((R.col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    }
    if (k > 0) {
      const SE3d step = at(g.truth, k - 1).between(x);
      ASSERT_LE((step.translation() - Eigen::Vector3d(o.cell_size, 0, 0)).norm(), 1e-12);
    }
    const auto [it, fresh] = first.try_emplace(cell, k);
    if (!fresh) expected.emplace(it->second, k);
  }
  std::set<std::pair<int, int>> got;
  for (std::size_t e = static_cast<std::size_t>(r.num_odometry); e < g.edges.size(); ++e) {
    got.emplace(g.edges[e].i, g.edges[e].j);
  }
  EXPECT_EQ(got.size(), g.edges.size() - static_cast<std::size_t>(r.num_odometry));
  EXPECT_EQ(got, expected);
  EXPECT_GT(got.size(), 100u);
}

TEST(Grid, LatticeWalk3d) {
  GeneratorOptions o;
  o.shape = Shape::Grid;
  o.num_poses = 2500;
  o.cells = 8;
  o.cell_size = 2.0;
  o.add_noise = false;
  const auto r = pg::make_graph<SE3d>(o);
  check_grid(r, o, false);
  // the walk leaves the plane: some pose has a tilted body z axis
  bool tilted = false;
  for (const SE3d& x : r.graph.truth) tilted |= std::abs(x.rotation_matrix()(2, 2)) < 0.5;
  EXPECT_TRUE(tilted);
}

TEST(Grid, ManhattanIsPlanar) {
  GeneratorOptions o;
  o.shape = Shape::Manhattan;
  o.num_poses = 3500;  // as M3500
  o.cells = 25;
  o.add_noise = false;
  check_grid(pg::make_graph<SE3d>(o), o, true);
}

// SE2 grid and manhattan are the same walk; it is the planar SE3 walk seen from above.
TEST(Grid, Planar2dMatches3d) {
  GeneratorOptions o;
  o.num_poses = 1000;
  o.add_noise = false;
  o.shape = Shape::Manhattan;
  const auto planar = pg::make_graph<SE3d>(o);
  for (const Shape s : {Shape::Grid, Shape::Manhattan}) {
    o.shape = s;
    const auto flat = pg::make_graph<SE2d>(o);
    ASSERT_EQ(flat.graph.edges.size(), planar.graph.edges.size());
    for (int k = 0; k < o.num_poses; ++k) {
      const SE2d& a = at(flat.graph.truth, k);
      const SE3d& b = at(planar.graph.truth, k);
      ASSERT_LE((a.translation() - b.translation().head<2>()).norm(), 1e-12);
      ASSERT_LE((a.rotation_matrix() - b.rotation_matrix().topLeftCorner<2, 2>()).norm(), 1e-12);
    }
  }
}

TEST(Generators, BadOptionsThrow) {
  // the message names make_graph, the option that was wrong and (where it has one) its value
  const auto throws = [](const char* option, const char* value, auto mutate, bool se3 = true) {
    GeneratorOptions o;
    o.num_poses = 300;
    mutate(o);
    const std::initializer_list<std::string_view> parts = {"posegraph::make_graph", option, value};
    if (se3) {
      EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { pg::make_graph<SE3d>(o); }, parts));
    } else {
      EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { pg::make_graph<SE2d>(o); }, parts));
    }
  };
  throws("num_poses", "got 1", [](GeneratorOptions& o) { o.num_poses = 1; });
  throws("odometry_translation_sigma = 0", "",
         [](GeneratorOptions& o) { o.odometry_translation_sigma = 0; });
  throws("odometry_rotation_sigma = -1", "",
         [](GeneratorOptions& o) { o.odometry_rotation_sigma = -1; });
  throws("loop_translation_sigma = nan", "",
         [](GeneratorOptions& o) { o.loop_translation_sigma = std::nan(""); });
  throws("loop_rotation_sigma = inf", "",
         [](GeneratorOptions& o) { o.loop_rotation_sigma = INFINITY; });
  throws("outlier_fraction", "got 1.5", [](GeneratorOptions& o) { o.outlier_fraction = 1.5; });
  throws("loop_closure_probability", "got -0.1",
         [](GeneratorOptions& o) { o.loop_closure_probability = -0.1; });
  throws("turn_probability", "got 2", [](GeneratorOptions& o) { o.turn_probability = 2; });
  throws("cells", "got 1", [](GeneratorOptions& o) { o.cells = 1; });
  throws("cell_size", "got 0", [](GeneratorOptions& o) { o.cell_size = 0; });
  throws("unknown shape 7", "", [](GeneratorOptions& o) { o.shape = static_cast<Shape>(7); });
  throws(
      "SE3 only", "", [](GeneratorOptions& o) { o.shape = Shape::Sphere; }, false);
  throws(
      "SE3 only", "", [](GeneratorOptions& o) { o.shape = Shape::Torus; }, false);
  throws("poses_per_ring", "got 2", [](GeneratorOptions& o) {
    o.shape = Shape::Sphere;
    o.poses_per_ring = 2;
  });
  throws("must exceed poses_per_ring", "", [](GeneratorOptions& o) {
    o.shape = Shape::Sphere;
    o.poses_per_ring = o.num_poses;  // one ring
  });
  throws("radius", "got 0", [](GeneratorOptions& o) {
    o.shape = Shape::Sphere;
    o.radius = 0;
  });
  throws("tube_radius", "", [](GeneratorOptions& o) {
    o.shape = Shape::Torus;
    o.tube_radius = o.radius;
  });
  throws(
      "outlier_fraction", "got -1", [](GeneratorOptions& o) { o.outlier_fraction = -1; }, false);
}

// Every shape at the size of sphere2500, with outliers.  How fast: benchmarks/
// bench_posegraph_generate (speed is shown by benchmarks, not by timed tests).
TEST(Generators, EveryShapeAt2500Poses) {
  for (const Shape s : {Shape::Sphere, Shape::Torus, Shape::Grid, Shape::Manhattan}) {
    GeneratorOptions o;
    o.shape = s;
    o.num_poses = 2500;
    o.outlier_fraction = 0.1;
    const auto r = pg::make_graph<SE3d>(o);
    EXPECT_EQ(r.graph.num_poses(), 2500) << pg::to_string(s);
    EXPECT_GE(r.graph.edges.size(), 2499u) << pg::to_string(s);  // at least the odometry chain
  }
}

// ---- solving ----------------------------------------------------------------------------------

// At the optimum 2 cost ~ chi^2(m - n) for m residuals and n free coordinates (pose 0 fixed);
// accepted within 5 standard deviations sqrt(2 (m - n)).
template <class G>
void expect_chi2_consistent(const pg::Graph<G>& graph) {
  std::vector<G> x = graph.initial;
  optim::Problem problem;
  std::vector<optim::Var<G>> v;
  for (G& xi : x) v.push_back(problem.add_variable(xi));
  for (const auto& e : graph.edges) {
    optim::add_relative_pose(problem, v[static_cast<std::size_t>(e.i)],
                             v[static_cast<std::size_t>(e.j)], e.measurement, e.sqrt_information);
  }
  problem.set_constant(v.front());
  const optim::SparseSummary summary = optim::solve_sparse(problem);
  ASSERT_TRUE(summary.converged()) << summary.message;
  const double dof = problem.num_residuals() - problem.tangent_dim();
  EXPECT_LE(std::abs(2 * summary.final_cost - dof), 5 * std::sqrt(2 * dof))
      << "2 cost " << 2 * summary.final_cost << ", dof " << dof;
  EXPECT_LT(summary.final_cost, summary.initial_cost);
}

TEST(Helix, StillSolvesSE3) {
  expect_chi2_consistent(pg::make_synthetic_graph<SE3d>(pg::SyntheticOptions()));
}
TEST(Helix, StillSolvesSE2) {
  expect_chi2_consistent(pg::make_synthetic_graph<SE2d>(pg::SyntheticOptions()));
}

// The measurement model of make_graph is the one RelativePose assumes.
TEST(Generators, GraphsSolveToTheirNoiseLevel) {
  GeneratorOptions o;
  o.num_poses = 400;
  o.shape = Shape::Manhattan;
  o.cells = 10;
  expect_chi2_consistent(pg::make_graph<SE2d>(o).graph);
  o.shape = Shape::Sphere;
  o.poses_per_ring = 20;
  o.radius = 10;
  expect_chi2_consistent(pg::make_graph<SE3d>(o).graph);
}

}  // namespace test_posegraph_synthetic
