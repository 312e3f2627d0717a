// nist_compare: liekit's dense Levenberg-Marquardt against Ceres on the NIST StRD nonlinear
// regression problems, all three solvers in one run, from both NIST starts.
//
//   nist_compare [google-benchmark flags] [--nist_dir=DIR] [--problems=A,B,...] [--table_only]
//                [--table_reps=N]
//
// DIR holds NIST's <Name>.dat files (default LIEKIT_NIST_DIR, set by CMake to the checkout's
// ../shared/data/nist); every known problem whose file is there is solved (--problems: only
// those, each of which must then exist). Without DIR, or with no .dat file in it, the program
// says so and exits 0: the data are not shipped with liekit.
//
// Solvers, Jacobians all by ceres::Jet<double, n> forward differentiation of the models of
// nist/nist.hpp (one Jet pass over all observations for each Jacobian):
//   liekit  liekit::optim::solve (optim/lm_dense.hpp, Moré/MINPACK lmder), the options of
//           nist_lm: ftol = xtol = 1e-15, gtol = 0, max_evaluations = 1000 (n + 1),
//           max_iterations = 1000 accepted steps (the default), initial_factor 100 (default).
//   tiny    ceres::TinySolver (ceres/tiny_solver.h, LDLT of the normal equations):
//           function_tolerance = 1e-15, parameter_tolerance = 1e-15, gradient_tolerance = 1e-20,
//           max_num_iterations = 1000, the rest default (cost_threshold = eps, initial radius
//           1e4). Both stopping tests are absolute in TinySolver (Ceres 2.1): it stops when
//           |change of |f|^2| < function_tolerance (its header describes a relative test), and
//           when 0.5 |f|^2 < cost_threshold; on problems with a tiny RSS (Lanczos1-3) these stop
//           it before the certified digits (function_tolerance = cost_threshold = 0 avoids that).
//   ceres   ceres::Solve, TRUST_REGION + LEVENBERG_MARQUARDT + DENSE_QR, one
//           AutoDiffCostFunction<.., DYNAMIC, n> holding all residuals (the cheapest way to hand
//           Ceres a dense problem; numerically the same as one block per observation):
//           function_tolerance = 1e-15, parameter_tolerance = 1e-15, gradient_tolerance = 1e-20,
//           max_num_iterations = 1000, num_threads = 1, logging_type = SILENT,
//           minimizer_progress_to_stdout = false, the rest default. Ceres' glog warnings are
//           turned off (minloglevel ERROR): from MGH17 start 1 it logs every non-finite residual
//           at a trial point, which would flood stderr and be timed with the solve.
//
// What is reported, per problem, start and solver:
//   lre_params  min over the parameters of the log relative error against NIST's certified
//               values (nist::lre: 0 when off by 100% or more, capped at NIST's 11 digits);
//   lre_rss     the same for the residual sum of squares (Lanczos1's certified RSS, 1.4e-25, is
//               below what double evaluation reaches, so its lre_rss is low for every solver);
//   iterations  trial steps: LM steps tried, accepted or not, i.e. points other than the start
//               where the residual was evaluated. liekit: num_residual_evaluations - 1 (lmder's
//               nfev - 1); ceres: summary.iterations.size() - 1, i.e. iteration 0 (the start)
//               not counted (= num_successful_steps + num_unsuccessful_steps - 1: Ceres 2.1
//               counts iteration 0 as a successful step); tiny: calls of the cost without a
//               Jacobian (its summary.iterations also counts a final step that its parameter
//               test rejects before evaluating it);
//   accepted    accepted steps: liekit summary.iterations, ceres the iterations after 0 with
//               step_is_successful (not available for tiny, whose Summary does not say);
//   time        one complete solve from the start values (setting up the solver's problem
//               included: std::function callbacks, ceres::Problem, TinySolver object).
//
// Table (printed first; with --table_only nothing else runs): each solve is repeated
// --table_reps times (default 5) in this run and its time is the median of those; the results
// themselves are deterministic. Summary per solver: starts with lre_params >= 6, mean lre_params,
// mean iterations (and accepted), and the geometric mean over problems of
// T(solver) / T(ceres), T being the sum over a problem's starts of the median times.
// Benchmarks (unless --table_only): one per problem, start and solver, named
// nist/<Problem>/start<S>/<solver>, each iteration a complete solve, with plain counters
// lre_params, lre_rss, iterations and (liekit, ceres) accepted.
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>
#include <ceres/jet.h>
#include <ceres/tiny_solver.h>
#include <glog/logging.h>  // Ceres' logging (glog, or Ceres' miniglog under this name)

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "liekit/optim/lm_dense.hpp"
#include "nist/lm.hpp"
#include "nist/nist.hpp"

#ifndef LIEKIT_NIST_DIR
#define LIEKIT_NIST_DIR "../shared/data/nist"
#endif

namespace {

using liekit::nist::Problem;

// One solve's result.
struct Outcome {
  Eigen::VectorXd params;
  int iterations = 0;  // trial steps (see the top of the file)
  int accepted = -1;   // accepted steps; -1: the solver does not report them
  std::string status;  // the solver's reason to stop
};

using SolveFn = Outcome (*)(const Problem&, const Eigen::VectorXd&);

enum SolverIndex { kLiekit = 0, kTiny = 1, kCeres = 2, kNumSolvers = 3 };
constexpr std::array<const char*, kNumSolvers> kSolverNames = {"liekit", "tiny", "ceres"};

// The solvers are instantiated once per parameter count N, the model reaching them as its
// residuals (nist/lm.hpp); solve<M, solver> is the entry of the problem table.
template <int N>
using Residuals = liekit::nist::ModelResiduals<N>;

// ---- liekit ------------------------------------------------------------------------------------

template <int N>
Outcome solve_liekit(const Problem& p, const Residuals<N>& f, const Eigen::VectorXd& start) {
  const auto problem = liekit::nist::dense_problem(p, f);
  const auto result = liekit::optim::solve(problem, start, liekit::nist::solver_options(N));
  Outcome out;
  out.params = result.x;
  out.iterations = result.summary.num_residual_evaluations - 1;
  out.accepted = result.summary.iterations;
  out.status = liekit::optim::to_string(result.summary.termination);
  return out;
}

// ---- ceres::TinySolver -------------------------------------------------------------------------

// TinySolver's cost function: all residuals, and the column-major m x n Jacobian when asked.
template <int N>
struct TinyCost {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = N };

  const Problem* p = nullptr;
  Residuals<N> f;
  int* trial_evaluations = nullptr;  // counts the calls without a Jacobian

  int NumResiduals() const { return static_cast<int>(p->num_observations()); }

  bool operator()(const double* b, double* r, double* jacobian) const {
    if (jacobian == nullptr) {
      ++*trial_evaluations;
      f(*p, b, r);
    } else {
      f(*p, b, r, jacobian);
    }
    return true;
  }
};

template <class Solver>
const char* tiny_status(typename Solver::Status s) {
  switch (s) {
    case Solver::GRADIENT_TOO_SMALL:
      return "GRADIENT_TOO_SMALL";
    case Solver::RELATIVE_STEP_SIZE_TOO_SMALL:
      return "RELATIVE_STEP_SIZE_TOO_SMALL";
    case Solver::COST_TOO_SMALL:
      return "COST_TOO_SMALL";
    case Solver::HIT_MAX_ITERATIONS:
      return "HIT_MAX_ITERATIONS";
    case Solver::COST_CHANGE_TOO_SMALL:
      return "COST_CHANGE_TOO_SMALL";
  }
  return "?";
}

template <int N>
Outcome solve_tiny(const Problem& p, const Residuals<N>& f, const Eigen::VectorXd& start) {
  using Solver = ceres::TinySolver<TinyCost<N>>;
  int trials = 0;
  const TinyCost<N> cost{&p, f, &trials};
  Solver solver;
  solver.options.function_tolerance = 1e-15;
  solver.options.parameter_tolerance = 1e-15;
  solver.options.gradient_tolerance = 1e-20;
  solver.options.max_num_iterations = 1000;
  typename Solver::Parameters x = start;
  const auto& summary = solver.Solve(cost, &x);
  Outcome out;
  out.params = x;
  out.iterations = trials;
  out.status = tiny_status<Solver>(summary.status);
  return out;
}

// ---- ceres::Solve ------------------------------------------------------------------------------

template <int N>
struct CeresCost {
  const Problem* p = nullptr;
  Residuals<N> f;
  template <class T>
  bool operator()(const T* b, T* r) const {
    f(*p, b, r);
    return true;
  }
};

const ceres::Solver::Options& ceres_options() {
  static const ceres::Solver::Options options = [] {
    ceres::Solver::Options o;
    o.minimizer_type = ceres::TRUST_REGION;
    o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    o.linear_solver_type = ceres::DENSE_QR;
    o.function_tolerance = 1e-15;
    o.parameter_tolerance = 1e-15;
    o.gradient_tolerance = 1e-20;
    o.max_num_iterations = 1000;
    o.num_threads = 1;
    o.logging_type = ceres::SILENT;
    o.minimizer_progress_to_stdout = false;
    return o;
  }();
  return options;
}

template <int N>
Outcome solve_ceres(const Problem& p, const Residuals<N>& f, const Eigen::VectorXd& start) {
  Eigen::VectorXd x = start;
  ceres::Problem problem;  // owns the cost function
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CeresCost<N>, ceres::DYNAMIC, N>(
                               new CeresCost<N>{&p, f}, static_cast<int>(p.num_observations())),
                           nullptr, x.data());
  ceres::Solver::Summary summary;
  ceres::Solve(ceres_options(), &problem, &summary);
  Outcome out;
  out.params = x;
  // summary.iterations[0] is the start, and Ceres 2.1 counts it in num_successful_steps.
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.accepted = 0;
  for (std::size_t k = 1; k < summary.iterations.size(); ++k) {
    out.accepted += summary.iterations[k].step_is_successful ? 1 : 0;
  }
  out.status = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " +
               summary.message;
  return out;
}

template <class M, int Solver>
Outcome solve(const Problem& p, const Eigen::VectorXd& start) {
  constexpr Residuals<M::NumParams> f = liekit::nist::model_residuals<M>();
  if constexpr (Solver == kLiekit) {
    return solve_liekit(p, f, start);
  } else if constexpr (Solver == kTiny) {
    return solve_tiny(p, f, start);
  } else {
    return solve_ceres(p, f, start);
  }
}

// ---- problems ----------------------------------------------------------------------------------

struct Entry {
  Problem problem;
  const liekit::nist::Model* model = nullptr;
  std::array<SolveFn, kNumSolvers> solve{};
};

struct Score {
  double lre_params = 0, lre_rss = 0;
};

Score score(const Entry& e, const Eigen::VectorXd& params) {
  return {
      liekit::nist::lre(params, e.problem.certified_params),
      liekit::nist::lre(liekit::nist::rss(e.problem, *e.model, params), e.problem.certified_rss)};
}

struct Args {
  std::string dir = LIEKIT_NIST_DIR;
  std::vector<std::string> problems;  // empty: all
  bool table_only = false;
  int table_reps = 5;
};

void usage() {
  std::fprintf(stderr,
               "usage: nist_compare [google-benchmark flags] [--nist_dir=DIR] "
               "[--problems=A,B,...] [--table_only] [--table_reps=N]\n");
}

bool parse_args(int argc, char** argv, Args& args) {
  for (int a = 1; a < argc; ++a) {
    const std::string_view arg = argv[a];
    auto value = [&](std::string_view flag, std::string_view& out) {
      if (!arg.starts_with(flag)) return false;
      out = arg.substr(flag.size());
      return true;
    };
    std::string_view v;
    if (arg == "--table_only") {
      args.table_only = true;
    } else if (value("--nist_dir=", v)) {
      args.dir = v;
    } else if (value("--problems=", v)) {
      while (!v.empty()) {
        const std::size_t comma = v.find(',');
        const std::string_view name = v.substr(0, comma);
        if (!name.empty()) args.problems.emplace_back(name);
        v = comma == std::string_view::npos ? std::string_view() : v.substr(comma + 1);
      }
    } else if (value("--table_reps=", v)) {
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), args.table_reps);
      if (ec != std::errc() || end != v.data() + v.size() || args.table_reps < 1) {
        std::fprintf(stderr, "nist_compare: --table_reps needs a positive integer\n");
        return false;
      }
    } else {
      std::fprintf(stderr, "nist_compare: unknown argument '%s'\n", argv[a]);
      return false;
    }
  }
  return true;
}

// The problems of args.dir in NIST's order. Returns false on an error (reported on stderr).
bool load(const Args& args, std::vector<Entry>& entries) {
  namespace fs = std::filesystem;
  const std::vector<std::string> names = liekit::nist::model_names();
  for (const std::string& wanted : args.problems) {
    if (std::find(names.begin(), names.end(), wanted) == names.end()) {
      std::fprintf(stderr, "nist_compare: --problems: unknown problem '%s'\n", wanted.c_str());
      return false;
    }
  }
  for (const std::string& name : names) {
    const bool requested =
        std::find(args.problems.begin(), args.problems.end(), name) != args.problems.end();
    if (!args.problems.empty() && !requested) continue;
    const fs::path path = fs::path(args.dir) / (name + ".dat");
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      if (!requested) continue;  // e.g. the held-out problems of a partial set
      std::fprintf(stderr, "nist_compare: %s: no such file\n", path.string().c_str());
      return false;
    }
    Entry e;
    try {
      e.problem = liekit::nist::read_problem(path.string());
      if (e.problem.name == name) e.model = &liekit::nist::model_for(e.problem);
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "nist_compare: %s\n", ex.what());
      return false;
    }
    if (e.problem.name != name) {
      std::fprintf(stderr, "nist_compare: %s: the file's dataset name is '%s'\n",
                   path.string().c_str(), e.problem.name.c_str());
      return false;
    }
    for (const std::string& w : e.problem.warnings)
      std::fprintf(stderr, "nist_compare: warning: %s\n", w.c_str());
    liekit::nist::visit_model(name, [&](auto model) {
      using M = decltype(model);
      e.solve = {&solve<M, kLiekit>, &solve<M, kTiny>, &solve<M, kCeres>};
    });
    entries.push_back(std::move(e));
  }
  return true;
}

// ---- table -------------------------------------------------------------------------------------

struct Run {
  Outcome outcome;
  Score score;
  double seconds = 0;  // median over the repetitions
};

Run run_once(const Entry& e, std::size_t start, int solver, int reps) {
  Run run;
  std::vector<double> times;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    Outcome out = e.solve[solver](e.problem, e.problem.starts[start]);
    const auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double>(t1 - t0).count());
    if (r == 0) run.outcome = std::move(out);
  }
  std::sort(times.begin(), times.end());
  const std::size_t n = times.size();
  run.seconds = n % 2 == 1 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
  run.score = score(e, run.outcome.params);
  return run;
}

void print_table(const std::vector<Entry>& entries, const Args& args) {
  std::size_t num_starts = 0;
  for (const Entry& e : entries) num_starts += e.problem.starts.size();
  std::printf("NIST StRD: %zu problems, %zu starts, from %s\n", entries.size(), num_starts,
              args.dir.c_str());
  std::printf(
      "LRE_p: min parameter LRE, LRE_rss: RSS LRE (both capped at 11), it: trial steps, "
      "us: median of %d solves\n\n",
      args.table_reps);
  std::printf("%-9s %5s", "", "");
  constexpr std::array<const char*, kNumSolvers> titles = {
      "liekit (optim::solve, lmder)", "tiny (ceres::TinySolver)", "ceres (Solve, LM, DENSE_QR)"};
  for (int s = 0; s < kNumSolvers; ++s) {
    if (s + 1 < kNumSolvers) {
      std::printf(" | %-28s", titles[s]);
    } else {
      std::printf(" | %s", titles[s]);  // no trailing blanks
    }
  }
  std::printf("\n%-9s %5s", "problem", "start");
  for (int s = 0; s < kNumSolvers; ++s) {
    std::printf(" | %5s %7s %5s %9s", "LRE_p", "LRE_rss", "it", "us");
  }
  std::printf("\n");

  struct Totals {
    int passed = 0, starts = 0, accepted_known = 0;
    double lre_params = 0, lre_rss = 0, iterations = 0, accepted = 0;
    double log_ratio = 0;  // sum over problems of log(T(solver) / T(ceres))
  };
  std::array<Totals, kNumSolvers> totals{};
  std::vector<std::string> failures;

  for (const Entry& e : entries) {
    std::array<double, kNumSolvers> problem_time{};
    for (std::size_t st = 0; st < e.problem.starts.size(); ++st) {
      std::printf("%-9s %5zu", e.problem.name.c_str(), st + 1);
      for (int s = 0; s < kNumSolvers; ++s) {
        const Run run = run_once(e, st, s, args.table_reps);
        std::printf(" | %5.1f %7.1f %5d %9.1f", run.score.lre_params, run.score.lre_rss,
                    run.outcome.iterations, 1e6 * run.seconds);
        Totals& t = totals[s];
        ++t.starts;
        t.lre_params += run.score.lre_params;
        t.lre_rss += run.score.lre_rss;
        t.iterations += run.outcome.iterations;
        if (run.outcome.accepted >= 0) {
          ++t.accepted_known;
          t.accepted += run.outcome.accepted;
        }
        problem_time[s] += run.seconds;
        if (run.score.lre_params >= 6.0) {
          ++t.passed;
        } else {
          char line[160];
          std::snprintf(line, sizeof line,
                        "%-9s start %zu %-6s LRE_p %4.1f LRE_rss %4.1f: ", e.problem.name.c_str(),
                        st + 1, kSolverNames[s], run.score.lre_params, run.score.lre_rss);
          failures.push_back(line + run.outcome.status);
        }
      }
      std::printf("\n");
      std::fflush(stdout);
    }
    for (int s = 0; s < kNumSolvers; ++s) {
      totals[s].log_ratio += std::log(problem_time[s] / problem_time[kCeres]);
    }
  }

  std::printf("\nsummary (%zu problems, %zu starts):\n", entries.size(), num_starts);
  std::printf("  %-7s %12s %8s %10s %8s %8s %16s\n", "solver", "LRE_p>=6", "mean", "mean",
              "mean it", "mean", "time / ceres");
  std::printf("  %-7s %12s %8s %10s %8s %8s %16s\n", "", "", "LRE_p", "LRE_rss", "(trials)",
              "accepted", "(geomean)");
  for (int s = 0; s < kNumSolvers; ++s) {
    const Totals& t = totals[s];
    const double n = t.starts > 0 ? t.starts : 1;
    char passed[32], accepted[32];
    std::snprintf(passed, sizeof passed, "%d/%d", t.passed, t.starts);
    if (t.accepted_known > 0) {
      std::snprintf(accepted, sizeof accepted, "%.1f", t.accepted / t.accepted_known);
    } else {
      std::snprintf(accepted, sizeof accepted, "-");
    }
    const double ratio =
        entries.empty() ? 1.0 : std::exp(t.log_ratio / static_cast<double>(entries.size()));
    std::printf("  %-7s %12s %8.2f %10.2f %8.1f %8s %16.3f\n", kSolverNames[s], passed,
                t.lre_params / n, t.lre_rss / n, t.iterations / n, accepted, ratio);
  }
  std::printf("\nstarts with LRE_p < 6 (solver's reason to stop):\n");
  if (failures.empty()) std::printf("  none\n");
  for (const std::string& f : failures) std::printf("  %s\n", f.c_str());
  std::printf("\n");
  std::fflush(stdout);
}

// ---- benchmarks --------------------------------------------------------------------------------

void register_benchmarks(const std::vector<Entry>& entries) {
  for (const Entry& e : entries) {
    for (std::size_t st = 0; st < e.problem.starts.size(); ++st) {
      for (int s = 0; s < kNumSolvers; ++s) {
        const std::string name =
            "nist/" + e.problem.name + "/start" + std::to_string(st + 1) + "/" + kSolverNames[s];
        const Entry* entry = &e;
        benchmark::RegisterBenchmark(name.c_str(), [entry, st, s](benchmark::State& state) {
          const Problem& p = entry->problem;
          Outcome out;
          for (auto _ : state) {
            out = entry->solve[s](p, p.starts[st]);
            benchmark::DoNotOptimize(out.params.data());
          }
          const Score sc = score(*entry, out.params);
          state.counters["lre_params"] = sc.lre_params;
          state.counters["lre_rss"] = sc.lre_rss;
          state.counters["iterations"] = out.iterations;
          if (out.accepted >= 0) {
            state.counters["accepted"] = out.accepted;
          }
        })->Unit(benchmark::kMicrosecond);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
#ifndef CERCES_INTERNAL_MINIGLOG_GLOG_LOGGING_H_  // miniglog's include guard (sic): no flags
  FLAGS_minloglevel = google::GLOG_ERROR;         // see the top of the file
#endif
  Args args;
  if (!parse_args(argc, argv, args)) {
    usage();
    return 1;
  }

  std::error_code ec;
  if (!std::filesystem::is_directory(args.dir, ec)) {
    std::printf(
        "nist_compare: no NIST data directory '%s': nothing to compare, skipped. Pass "
        "--nist_dir=DIR with NIST StRD <Name>.dat files.\n",
        args.dir.c_str());
    return 0;
  }
  std::vector<Entry> entries;
  if (!load(args, entries)) return 1;
  if (entries.empty()) {
    std::printf(
        "nist_compare: no NIST problem files (<Name>.dat) in '%s': nothing to compare, "
        "skipped.\n",
        args.dir.c_str());
    return 0;
  }

  print_table(entries, args);
  if (args.table_only) return 0;

  register_benchmarks(entries);  // entries is not modified from here on
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
