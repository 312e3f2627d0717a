// nist_lm: solves NIST StRD nonlinear regression problems with liekit's dense Levenberg-Marquardt
// (optim/lm_dense.hpp, Moré's algorithm as in MINPACK lmder) from both NIST starts, Jacobians by
// ceres::Jet forward-mode differentiation of the models of benchmarks/nist/nist.hpp.
//
//   nist_lm FILE.dat [FILE.dat ...]
//
// One line per problem and start, whitespace-separated (scripts parse it):
//   NAME start S iterations I lre_params L lre_rss R time_s T params p1 p2 ...
// L is the smallest log relative error over the parameters against NIST's certified values, R the
// LRE of the residual sum of squares (both capped at NIST's 11 digits), every parameter printed
// with %.17g.  Then "N passed, M failed" (pass: L >= 6) and exit status 0.  A file that cannot be
// read, whose dataset name is unknown, or whose formula is not the named problem's (both are
// printed), is reported on stderr, naming the file and line, and makes the exit status 1 after
// the remaining files are solved.  What the reader accepted with a warning (a misprinted
// "Degrees of Freedom") is printed on stderr as "nist_lm: warning: ...".
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "liekit/optim/lm_dense.hpp"
#include "nist/lm.hpp"
#include "nist/nist.hpp"

namespace {

using liekit::nist::Problem;

struct Outcome {
  Eigen::VectorXd params;
  int iterations = 0;
  double seconds = 0;
};

template <int N>
Outcome solve(const Problem& p, const liekit::nist::ModelResiduals<N>& f,
              const Eigen::VectorXd& start) {
  const auto problem = liekit::nist::dense_problem(p, f);
  const auto t0 = std::chrono::steady_clock::now();
  const auto result = liekit::optim::solve(problem, start, liekit::nist::solver_options(N));
  const auto t1 = std::chrono::steady_clock::now();
  return {result.x, result.summary.iterations, std::chrono::duration<double>(t1 - t0).count()};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: nist_lm FILE.dat [FILE.dat ...]\n");
    return 1;
  }
  int passed = 0, failed = 0;
  bool errors = false;
  for (int a = 1; a < argc; ++a) {
    Problem p;
    const liekit::nist::Model* described = nullptr;
    try {
      p = liekit::nist::read_problem(argv[a]);
      described = &liekit::nist::model_for(p);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "nist_lm: %s\n", e.what());
      errors = true;
      continue;
    }
    for (const std::string& w : p.warnings)
      std::fprintf(stderr, "nist_lm: warning: %s\n", w.c_str());
    liekit::nist::visit_model(p.name, [&](auto model) {
      const auto f = liekit::nist::model_residuals<decltype(model)>();
      for (std::size_t s = 0; s < p.starts.size(); ++s) {
        const Outcome out = solve(p, f, p.starts[s]);
        const double lre_params = liekit::nist::lre(out.params, p.certified_params);
        const double lre_rss =
            liekit::nist::lre(liekit::nist::rss(p, *described, out.params), p.certified_rss);
        std::printf("%s start %zu iterations %d lre_params %.1f lre_rss %.1f time_s %.6f params",
                    p.name.c_str(), s + 1, out.iterations, lre_params, lre_rss, out.seconds);
        for (Eigen::Index k = 0; k < out.params.size(); ++k) std::printf(" %.17g", out.params(k));
        std::printf("\n");
        (lre_params >= 6.0 ? passed : failed) += 1;
      }
    });
  }
  std::printf("%d passed, %d failed\n", passed, failed);
  return errors ? 1 : 0;
}
