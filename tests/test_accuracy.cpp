// The precision goal of liekit: exp and the derivatives of exp of every rotation-bearing group,
// in double and float, against long-double references computed from the defining SERIES
// (matrix exponential of hat(a), (5.31) of ad(a), the Bernoulli series (5.33) of ad(a)), at
// 1000 log-spaced angles per decade from 1e-10 to pi plus a linear grid near pi, with random
// unit axes (and random translations).  The worst relative error ||got - ref||_F / ||ref||_F of
// each function is printed and asserted: <= 1e-14 in double (~50 unit roundoffs: the formulas
// chain a handful of O(1)-conditioned operations), <= 1e-6 in float (~17 unit roundoffs, the
// same formulas, looser because float sin/cos of libm are not correctly rounded either).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "test_kit.hpp"

namespace test_accuracy {

using namespace liekit_test;

// Release: 1000 angles per decade.  Without NDEBUG (Debug, sanitizers) 100 per decade, so
// that the file stays well under 20 s there; the Release run is the one that measures.
#ifdef NDEBUG
constexpr int kPerDecade = 1000;
constexpr int kNearPi = 2000;
#else
constexpr int kPerDecade = 100;
constexpr int kNearPi = 200;
#endif

std::vector<double> accuracy_angles() {
  std::vector<double> out;
  const double lo = std::log10(1e-10), hi = std::log10(kPi);
  const int n = static_cast<int>((hi - lo) * kPerDecade);
  for (int i = 0; i <= n; ++i) out.push_back(std::pow(10.0, lo + (hi - lo) * i / n));
  out.back() = std::nextafter(kPi, 0.0);  // pi itself rounds above pi
  // linear spacing in [pi - 0.1, pi - 1e-9]
  for (int i = 0; i <= kNearPi; ++i) out.push_back(kPi - 0.1 + (0.1 - 1e-9) * i / kNearPi);
  return out;
}

struct Worst {
  double err = 0;
  double angle = 0;
  int count = 0;
  void update(double e, double theta) {
    ++count;
    if (e > err || std::isnan(e)) {
      err = std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
      angle = theta;
    }
  }
};
using Report = std::map<std::string, Worst>;

template <class S>
using MatS = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

// Measures one tangent of group H (double or float) against the long-double series.
template <class H>
void measure(const TangentOf<H>& a, double theta, Report& r) {
  using S = ScalarOf<H>;
  constexpr int n = H::Dof;
  const auto hat = hat_l<H>(a);
  const auto ad = ad_l<H>(a);
  const auto exp_ref = series_exp<H::Dim>(hat);
  const auto dr_ref = series_dr_exp<n>(ad);
  const auto dl_ref = series_dl_exp<n>(ad);
  const auto dri_ref = series_dr_expinv<n>(ad);
  const auto dli_ref = series_dl_expinv<n>(ad);
  typename H::Jacobian J;
  const H x = H::exp(a, &J);
  r["exp"].update(strict_rel_err(x.matrix(), exp_ref), theta);
  r["dr_exp"].update(strict_rel_err(H::dr_exp(a), dr_ref), theta);
  r["exp(a, &J)"].update(strict_rel_err(J, dr_ref), theta);
  r["dl_exp"].update(strict_rel_err(H::dl_exp(a), dl_ref), theta);
  r["dr_expinv"].update(strict_rel_err(H::dr_expinv(a), dri_ref), theta);
  r["dl_expinv"].update(strict_rel_err(H::dl_expinv(a), dli_ref), theta);
  if constexpr (std::is_same_v<typename H::Kernel, liekit::SE3Kernel<S>>) {
    // the Q block of dr_exp: [Jr Q(-v, -w); 0 Jr]
    r["SE3 Q block"].update(strict_rel_err(H::dr_exp(a).template topRightCorner<3, 3>(),
                                           dr_ref.template topRightCorner<3, 3>()),
                            theta);
    r["SE3 Q block of dr_expinv"].update(
        strict_rel_err(H::dr_expinv(a).template topRightCorner<3, 3>(),
                       dri_ref.template topRightCorner<3, 3>()),
        theta);
  }
  if (theta <= kPi - 1e-9) {
    r["log(exp(a))"].update(strict_rel_err(x.log(), a), theta);
    if constexpr (std::is_same_v<typename H::Kernel, liekit::SO3Kernel<S>>) {
      // the log of the correctly rounded rotation matrix: measures log alone
      const Eigen::Matrix<S, 3, 3> R = exp_ref.template cast<S>();
      const H xr = H::from_coeffs_unchecked(Eigen::Map<const typename H::Coeffs>(R.data()));
      r["log(rounded R)"].update(strict_rel_err(xr.log(), a), theta);
    }
  }
}

void print(const char* group, const char* scalar, const Report& r) {
  for (const auto& [name, w] : r) {
    std::printf("  %-5s %-6s %-26s worst %.3e at angle %.17g  (%d samples)\n", group, scalar,
                name.c_str(), w.err, w.angle, w.count);
  }
}

template <class G>
void run_accuracy(const char* name) {
  using Gf = liekit::Rebind<G, float>;
  Report rd, rf;
  auto urbg = make_rng(41);
  const auto angles = accuracy_angles();
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const auto a = tangent_with_angle<G>(urbg, angles[i]);
    measure<G>(a, angles[i], rd);
    // float on every 4th angle (the float tangent is the rounded double one; its reference
    // is computed from the rounded values)
    if (i % 4 == 0) {
      const TangentOf<Gf> af = a.template cast<float>();
      if (static_cast<long double>(angle<Gf>(af)) < kPiL)
        measure<Gf>(af, static_cast<double>(angle<Gf>(af)), rf);
    }
  }
  print(name, "double", rd);
  print(name, "float", rf);
  for (const auto& [fn, w] : rd) {
    const double bound = fn.rfind("log", 0) == 0 ? 1e-12 : 1e-14;
    EXPECT_LE(w.err, bound) << name << " double " << fn << " at angle " << w.angle;
  }
  for (const auto& [fn, w] : rf) {
    // log(exp a) in float: 1e-6 as for the other functions (the log of a rotation is as well
    // conditioned as exp for angles <= pi - 1e-7, the last float below pi)
    EXPECT_LE(w.err, 1e-6) << name << " float " << fn << " at angle " << w.angle;
  }
}

template <class G>
class GroupAccuracy : public ::testing::Test {};
TYPED_TEST_SUITE(GroupAccuracy, AccuracyGroups, GroupNames);

TYPED_TEST(GroupAccuracy, MatchesTheLongDoubleSeries) {
  run_accuracy<TypeParam>(liekit::group_name<TypeParam>().c_str());
}

// The long-double references themselves: the series agree with closed forms they are not
// built from (so a wrong series cannot pass the test above by matching a wrong header).
TEST(Accuracy, ReferencesAreSelfConsistent) {
  auto urbg = make_rng(42);
  for (double theta : {1e-6, 0.3, 1.0, 2.0, 3.0, 3.14159}) {
    const auto w = tangent_with_angle<liekit::SO3d>(urbg, theta);
    const auto W = ad_l<liekit::SO3d>(w);
    // Rodrigues in long double
    const long double th = std::sqrt(w.cast<long double>().squaredNorm());
    const MatL<3> R =
        MatL<3>::Identity() + (std::sin(th) / th) * W + ((1 - std::cos(th)) / (th * th)) * W * W;
    EXPECT_LE(strict_rel_err(series_exp<3>(W), R), 1e-17);
    // dr_exp * dr_expinv = I and dl_expinv = dr_expinv - ad (5.34), all from the series
    EXPECT_LE(rel_err((series_dr_exp<3>(W) * series_dr_expinv<3>(W)).eval(), MatL<3>::Identity()),
              1e-17);
    EXPECT_LE(rel_err(series_dl_expinv<3>(W), (series_dr_expinv<3>(W) - W).eval()), 1e-17);
  }
}

}  // namespace test_accuracy
