// posegraph: solve a g2o pose graph with liekit's sparse LM or with Ceres, print one JSON line.
//
//   posegraph FILE.g2o [--solver liekit|ceres|ceres-example] [--objective liekit|sesync]
//             [--init chordal|file] [--loss none|huber:D|cauchy:C] [--out OUT.g2o]
//             [--threads N] [--max-iterations N] [--factorization auto|supernodal|simplicial]
//             [--initial-radius R] [--ordering amd|metis]
//   posegraph --generate sphere|torus|grid|manhattan --out OUT.g2o [--dim 2|3] [--poses N]
//             [--seed S] [--outliers FRACTION]
//
// --threads N is liekit's SparseOptions::num_threads (block evaluation and assembly, started
// only for every min_blocks_per_thread blocks) and Ceres' num_threads; "threads" in the output is
// how many ran.  CHOLMOD's OpenMP threads follow OMP_NUM_THREADS and OMP_THREAD_LIMIT.
// --factorization is CHOLMOD's for the liekit solver (auto: CHOLMOD's rule, optim/options.hpp),
// --ordering its fill-reducing ordering (SparseOptions::ordering).
// --initial-radius is the first trust region of liekit's LM and of --solver ceres (Ceres'
// initial_trust_region_radius; both strategies set mu = 1 / radius), by default liekit's
// (pg::PoseGraphOptions: 1e8); ceres-example keeps Ceres' defaults, as its examples do.
// --init chordal (the default) starts every solver from the chordal estimate, --init file from
// the file's VERTEX poses; the problem, its gauge and the start are those of
// liekit::posegraph::solve (posegraph/solve.hpp), which --solver liekit calls.
//
// Objectives (both over the same pose variables):
//   liekit  0.5 sum_e r_e^T Omega_e r_e,  r_e = log(Z_e^-1 X_i^-1 X_j)  (posegraph/graph.hpp; the
//           file's information read on the rotation vector, as GTSAM and the Ceres examples do)
//   sesync  sum_e kappa_e |R_j - R_i R_ij|_F^2 + tau_e |t_j - t_i - R_i t_ij|^2 (Rosen et al.,
//           IJRR 2019, weights as SE-Sync's reader computes them: posegraph/sesync.hpp)
// "initial_cost" and "final_cost" are the liekit objective, "initial_sesync_cost" and
// "sesync_cost" the SE-Sync one, at the file's initial guess and at the result, whichever
// objective was minimized.  "time_s" is the wall time of the solve (with the chordal start and,
// for Ceres, building its problem), not of reading the file.  "outliers" counts edges
// whose r^T Omega r exceeds the 0.999 quantile of chi^2 with dof(G) degrees of freedom at the
// result.  "converged" is whether the solver stopped on a convergence test (liekit:
// optim::converged(termination); Ceres: termination_type CONVERGENCE), not on an iteration limit
// or a failure.  Exit status 1 with the error on stderr for a bad file or bad arguments.
//
// Solvers: liekit (optim::solve_sparse, CHOLMOD), ceres (the same Problem through
// optim::to_ceres: liekit::CeresManifold, analytic Jacobians, SPARSE_NORMAL_CHOLESKY), and
// ceres-example: Ceres set up as its pose_graph_2d / pose_graph_3d examples do it (positions,
// yaw with a normalizing angle manifold or Eigen quaternions with EigenQuaternionManifold,
// autodiff; residual [p_err; theta_err] in 2D, [p_err; 2 vec(q_err)] in 3D), including their
// weighting by information.llt().matrixL(), which is only the square root of the information
// for diagonal matrices (L r instead of L^T r): for the other files it is another objective.
// It ignores --objective and --loss.
#include <ceres/autodiff_manifold.h>
#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "ceres_example.hpp"
#include "liekit/ceres.hpp"
#include "liekit/ceres/residual.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/g2o.hpp"
#include "liekit/posegraph/sesync.hpp"
#include "liekit/posegraph/solve.hpp"
#include "liekit/posegraph/synthetic.hpp"

namespace {

namespace pg = liekit::posegraph;
namespace optim = liekit::optim;
using liekit_bench::Example3d;

struct Arguments {
  std::string file, solver = "liekit", objective = "liekit", init = "chordal", loss = "none", out;
  std::string factorization = "auto", ordering = "amd";
  std::string generate;
  int threads = 1, max_iterations = 100, dim = 3, poses = 2500;
  unsigned long long seed = 1;
  double outliers = 0.0;
  double initial_radius = pg::PoseGraphOptions{}.solver.initial_radius;
};

[[noreturn]] void fail(const std::string& message) {
  throw std::invalid_argument(message);
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  const auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) fail(std::string("posegraph: ") + argv[i] + " needs a value");
    return argv[++i];
  };
  const auto integer = [&](int& i) {
    const std::string v = value(i);
    std::size_t used = 0;
    const long x = std::stol(v, &used);
    if (used != v.size()) fail("posegraph: not an integer: " + v);
    return x;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--solver") {
      a.solver = value(i);
    } else if (arg == "--objective") {
      a.objective = value(i);
    } else if (arg == "--init") {
      a.init = value(i);
    } else if (arg == "--loss") {
      a.loss = value(i);
    } else if (arg == "--out") {
      a.out = value(i);
    } else if (arg == "--threads") {
      a.threads = static_cast<int>(integer(i));
    } else if (arg == "--factorization") {
      a.factorization = value(i);
    } else if (arg == "--ordering") {
      a.ordering = value(i);
    } else if (arg == "--max-iterations") {
      a.max_iterations = static_cast<int>(integer(i));
    } else if (arg == "--generate") {
      a.generate = value(i);
    } else if (arg == "--dim") {
      a.dim = static_cast<int>(integer(i));
    } else if (arg == "--poses") {
      a.poses = static_cast<int>(integer(i));
    } else if (arg == "--seed") {
      a.seed = static_cast<unsigned long long>(integer(i));
    } else if (arg == "--outliers") {
      a.outliers = std::stod(value(i));
    } else if (arg == "--initial-radius") {
      a.initial_radius = std::stod(value(i));
    } else if (!arg.empty() && arg[0] == '-') {
      fail("posegraph: unknown option " + arg);
    } else if (a.file.empty()) {
      a.file = arg;
    } else {
      fail("posegraph: more than one input file");
    }
  }
  if (a.generate.empty() && a.file.empty()) fail("posegraph: no input file (see the header)");
  if (a.solver != "liekit" && a.solver != "ceres" && a.solver != "ceres-example") {
    fail("posegraph: --solver liekit|ceres|ceres-example");
  }
  if (a.objective != "liekit" && a.objective != "sesync")
    fail("posegraph: --objective liekit|sesync");
  if (a.init != "file" && a.init != "chordal") fail("posegraph: --init chordal|file");
  if (a.factorization != "auto" && a.factorization != "supernodal" &&
      a.factorization != "simplicial") {
    fail("posegraph: --factorization auto|supernodal|simplicial");
  }
  if (a.ordering != "amd" && a.ordering != "metis") fail("posegraph: --ordering amd|metis");
  if (a.threads < 1 || a.max_iterations < 1) fail("posegraph: --threads and --max-iterations >= 1");
  if (a.dim != 2 && a.dim != 3) fail("posegraph: --dim 2|3");
  if (!(a.initial_radius > 0.0)) fail("posegraph: --initial-radius > 0");
  return a;
}

std::shared_ptr<const optim::Loss> make_loss(const std::string& spec) {
  if (spec == "none") return nullptr;
  const auto colon = spec.find(':');
  if (colon == std::string::npos) fail("posegraph: --loss none|huber:D|cauchy:C");
  const std::string kind = spec.substr(0, colon);
  const double scale = std::stod(spec.substr(colon + 1));
  if (kind == "huber") return std::make_shared<optim::HuberLoss>(scale);
  if (kind == "cauchy") return std::make_shared<optim::CauchyLoss>(scale);
  fail("posegraph: --loss none|huber:D|cauchy:C");
}

template <class G>
double liekit_cost(const pg::Graph<G>& graph, const std::vector<G>& x, int* outliers = nullptr) {
  // chi^2 0.999 quantiles for 3 and 6 degrees of freedom (standard tables).
  const double threshold = G::Dof == 3 ? 16.266 : 22.458;
  double cost = 0;
  int count = 0;
  for (const auto& e : graph.edges) {
    const typename G::Tangent r =
        e.measurement
            .between(x[static_cast<std::size_t>(e.i)].between(x[static_cast<std::size_t>(e.j)]))
            .log();
    const double chi2 = r.dot(e.information * r);
    cost += 0.5 * chi2;
    count += chi2 > threshold;
  }
  if (outliers) *outliers = count;
  return cost;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// ---- Ceres as its pose-graph examples set it up ------------------------------------------------

double normalize_angle(double a) {
  return a - 2 * std::numbers::pi * std::floor((a + std::numbers::pi) / (2 * std::numbers::pi));
}
template <class T>
T normalize_angle(const T& a) {
  using std::floor;
  const T two_pi(2 * std::numbers::pi);
  return a - two_pi * floor((a + T(std::numbers::pi)) / two_pi);
}

struct AnglePlus {
  template <class T>
  bool Plus(const T* x, const T* delta, T* out) const {
    *out = normalize_angle(*x + *delta);
    return true;
  }
  template <class T>
  bool Minus(const T* y, const T* x, T* out) const {
    *out = normalize_angle(*y - *x);
    return true;
  }
};

struct Example2d {
  Eigen::Vector3d z;  // x, y, yaw of the measurement
  Eigen::Matrix3d L;  // information.llt().matrixL(), as the example
  template <class T>
  bool operator()(const T* xa, const T* ya, const T* ta, const T* xb, const T* yb, const T* tb,
                  T* r) const {
    using std::cos;
    using std::sin;
    const T dx = *xb - *xa, dy = *yb - *ya;
    Eigen::Matrix<T, 3, 1> e;
    e(0) = cos(*ta) * dx + sin(*ta) * dy - T(z(0));
    e(1) = -sin(*ta) * dx + cos(*ta) * dy - T(z(1));
    e(2) = normalize_angle(*tb - *ta - T(z(2)));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out = L.cast<T>() * e;
    return true;
  }
};

template <class G>
ceres::Solver::Summary solve_like_example(const pg::Graph<G>& graph, std::vector<G>& x,
                                          const Arguments& a) {
  ceres::Problem problem;
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = a.max_iterations;
  o.num_threads = a.threads;
  ceres::Solver::Summary s;
  if constexpr (G::Dof == 3) {
    std::vector<Eigen::Vector3d> v(x.size());  // x, y, yaw
    for (std::size_t i = 0; i < x.size(); ++i) {
      v[i] << x[i].translation(), x[i].angle();
    }
    ceres::Manifold* angle = new ceres::AutoDiffManifold<AnglePlus, 1, 1>;
    for (const auto& e : graph.edges) {
      Example2d f{Eigen::Vector3d(e.measurement.translation()(0), e.measurement.translation()(1),
                                  e.measurement.angle()),
                  e.information.llt().matrixL()};
      double* A = v[static_cast<std::size_t>(e.i)].data();
      double* B = v[static_cast<std::size_t>(e.j)].data();
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Example2d, 3, 1, 1, 1, 1, 1, 1>(new Example2d(f)),
          nullptr, A, A + 1, A + 2, B, B + 1, B + 2);
      problem.SetManifold(A + 2, angle);
      problem.SetManifold(B + 2, angle);
    }
    for (int k = 0; k < 3; ++k) problem.SetParameterBlockConstant(v[0].data() + k);
    ceres::Solve(o, &problem, &s);
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = G::from_xy_theta(v[i](0), v[i](1), v[i](2));
    }
  } else {
    std::vector<Eigen::Vector3d> p(x.size());
    std::vector<Eigen::Quaterniond> q(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      p[i] = x[i].translation();
      q[i] = x[i].quaternion();
    }
    ceres::Manifold* quaternion = new ceres::EigenQuaternionManifold;
    for (const auto& e : graph.edges) {
      Example3d f{e.measurement.translation(), e.measurement.quaternion(),
                  e.information.llt().matrixL()};
      const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Example3d, 6, 3, 4, 3, 4>(new Example3d(f)), nullptr,
          p[i].data(), q[i].coeffs().data(), p[j].data(), q[j].coeffs().data());
      problem.SetManifold(q[i].coeffs().data(), quaternion);
      problem.SetManifold(q[j].coeffs().data(), quaternion);
    }
    problem.SetParameterBlockConstant(p[0].data());
    problem.SetParameterBlockConstant(q[0].coeffs().data());
    ceres::Solve(o, &problem, &s);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const Eigen::Quaterniond qn = q[i].normalized();
      x[i] = G::from_xyz_qxyzw(p[i](0), p[i](1), p[i](2), qn.x(), qn.y(), qn.z(), qn.w());
    }
  }
  return s;
}

// The library's options for the arguments.
pg::PoseGraphOptions pose_graph_options(const Arguments& a) {
  pg::PoseGraphOptions o;
  o.objective = a.objective == "sesync" ? pg::Objective::Sesync : pg::Objective::Liekit;
  o.initialization =
      a.init == "chordal" ? pg::Initialization::Chordal : pg::Initialization::GraphInitial;
  o.loss = make_loss(a.loss);
  o.solver.max_iterations = a.max_iterations;
  o.solver.num_threads = a.threads;
  o.solver.initial_radius = a.initial_radius;
  o.solver.max_radius = std::max(o.solver.max_radius, a.initial_radius);
  o.solver.factorization = a.factorization == "supernodal" ? optim::CholmodFactorization::Supernodal
                           : a.factorization == "simplicial"
                               ? optim::CholmodFactorization::Simplicial
                               : optim::CholmodFactorization::Auto;
  o.solver.ordering =
      a.ordering == "metis" ? optim::SparseOrdering::Metis : optim::SparseOrdering::Amd;
  return o;
}

// What the summary line reports of a solver's run.
struct Outcome {
  int iterations = 0;
  std::string termination;
  bool converged = false;
  int threads = 1;  // that evaluated the blocks (liekit: SparseSummary::num_threads)
};

Outcome outcome_of(const ceres::Solver::Summary& s) {
  return {static_cast<int>(s.iterations.size()) - 1, s.message,
          s.termination_type == ceres::CONVERGENCE, s.num_threads_used};
}

// The Problem of pg::solve handed to Ceres (through optim::to_ceres), from the same start.
template <class G>
Outcome solve_with_ceres(const pg::Graph<G>& graph, const pg::PoseGraphOptions& options,
                         std::vector<G>& x, const Arguments& a) {
  optim::Problem problem;
  pg::add_pose_graph(problem, graph, x, options.objective, options.loss);
  ceres::Problem cp;
  optim::to_ceres<G>(problem, cp);
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = a.max_iterations;
  o.initial_trust_region_radius = options.solver.initial_radius;
  o.max_trust_region_radius = options.solver.max_radius;
  o.num_threads = a.threads;
  ceres::Solver::Summary s;
  ceres::Solve(o, &cp, &s);
  return outcome_of(s);
}

template <class G>
int run(const Arguments& a) {
  pg::G2oFile<G> file = pg::read_g2o<G>(a.file);
  for (const std::string& w : file.warnings) std::cerr << "warning: " << w << "\n";
  const pg::Graph<G>& graph = file.graph;
  const pg::PoseGraphOptions options = pose_graph_options(a);
  const double initial_cost = liekit_cost(graph, graph.initial);
  const double initial_sesync = pg::sesync_cost(graph, graph.initial);
  const auto start = std::chrono::steady_clock::now();  // the chordal start counts as solve time
  std::vector<G> x;
  Outcome outcome;
  if (a.solver == "liekit") {
    pg::PoseGraphSolution<G> solution = pg::solve(graph, options);
    x = std::move(solution.poses);
    outcome = {solution.summary.iterations, solution.summary.message,
               optim::converged(solution.summary.termination), solution.summary.num_threads};
  } else {
    x = pg::initial_poses(graph, options.initialization);
    outcome = a.solver == "ceres" ? solve_with_ceres(graph, options, x, a)
                                  : outcome_of(solve_like_example(graph, x, a));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int outliers = 0;
  const double final_cost = liekit_cost(graph, x, &outliers);
  if (!a.out.empty()) pg::write_g2o(a.out, graph, x);

  std::printf(
      "{\"file\": %s, \"dim\": %d, \"poses\": %d, \"edges\": %zu, \"solver\": %s, \"objective\": "
      "%s, "
      "\"init\": %s, \"initial_cost\": %.10g, \"final_cost\": %.10g, \"initial_sesync_cost\": "
      "%.10g, \"sesync_cost\": %.10g, \"outliers\": %d, \"iterations\": %d, \"time_s\": %.6f, "
      "\"termination\": %s, \"converged\": %s, \"threads\": %d}\n",
      json_string(a.file).c_str(), G::PointDim, graph.num_poses(), graph.edges.size(),
      json_string(a.solver).c_str(), json_string(a.objective).c_str(), json_string(a.init).c_str(),
      initial_cost, final_cost, initial_sesync, pg::sesync_cost(graph, x), outliers,
      outcome.iterations, seconds, json_string(outcome.termination).c_str(),
      outcome.converged ? "true" : "false", outcome.threads);
  return 0;
}

template <class G>
int generate(const Arguments& a) {
  if (a.out.empty()) fail("posegraph: --generate needs --out FILE.g2o");
  pg::GeneratorOptions o;
  if (a.generate == "sphere") {
    o.shape = pg::Shape::Sphere;
  } else if (a.generate == "torus") {
    o.shape = pg::Shape::Torus;
  } else if (a.generate == "grid") {
    o.shape = pg::Shape::Grid;
  } else if (a.generate == "manhattan") {
    o.shape = pg::Shape::Manhattan;
  } else {
    fail("posegraph: --generate sphere|torus|grid|manhattan");
  }
  o.num_poses = a.poses;
  o.seed = a.seed;
  o.outlier_fraction = a.outliers;
  const auto g = pg::make_graph<G>(o);
  pg::write_g2o(a.out, g.graph, g.graph.initial);
  std::printf(
      "{\"generated\": %s, \"dim\": %d, \"poses\": %d, \"edges\": %zu, \"outliers\": %zu}\n",
      json_string(a.out).c_str(), G::PointDim, g.graph.num_poses(), g.graph.edges.size(),
      g.outliers.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Arguments a = parse(argc, argv);
    if (!a.generate.empty()) {
      return a.dim == 2 ? generate<liekit::SE2d>(a) : generate<liekit::SE3d>(a);
    }
    return pg::g2o_dimension(a.file) == 2 ? run<liekit::SE2d>(a) : run<liekit::SE3d>(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
