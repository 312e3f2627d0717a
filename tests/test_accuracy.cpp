// The precision goal of liekit: exp and the derivatives of exp of every rotation-bearing group,
// in double and float, against long-double references computed from the defining SERIES
// (matrix exponential of hat(a), (5.31) of ad(a), the Bernoulli series (5.33) of ad(a)), at
// 1000 log-spaced angles per decade from 1e-10 to pi plus a linear grid near pi, with random
// unit axes (and random translations).  The worst relative error ||got - ref||_F / ||ref||_F of
// each function is printed and asserted: <= 1e-14 in double (~50 unit roundoffs: the formulas
// chain a handful of O(1)-conditioned operations), <= 1e-6 in float (~17 unit roundoffs, the
// same formulas, looser because float sin/cos of libm are not correctly rounded either).
// S3's logarithm reaches 2 pi: its angles in (pi, 2 pi) are measured on their own grid.  The
// group operations of lie_group_base.hpp (inverse, compose, between, act, rplus, rminus, lplus,
// lminus, log(&J), Ad) and each of their Jacobians are measured in double against long-double
// references built from definitions (section "operations" below).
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

// S3's angles in (pi, 2 pi): a linear grid, and 2 pi - 10^-k for k log-spaced in [1, 8].
std::vector<double> beyond_pi_angles() {
  std::vector<double> out;
  for (int i = 1; i < kPerDecade; ++i) out.push_back(kPi + kPi * i / kPerDecade);
  for (int i = 0; i <= kNearPi; ++i)
    out.push_back(2 * kPi - std::pow(10.0, -1.0 - 7.0 * i / kNearPi));
  return out;
}

// The relative condition number theta |f'(theta)| / |f| of dr_expinv's coefficient
// f = 1 - (theta/2) cot(theta/2), whose pole at 2 pi makes it theta / (2 pi - theta) there:
// any evaluation from the rounded theta = |a| (relative error ~eps) has a relative error
// ~kappa eps near 2 pi.  The asymptote is at most 1 below pi.
double kappa(double theta) {
  const long double t = theta;
  return std::max(1.0, static_cast<double>(t / (2 * kPiL - t)));
}

// Long-double products and inverses of dynamic-size matrices as small loops: coefficient-based
// products (lazyProduct) and Gauss-Jordan elimination with partial pivoting.  Eigen's general
// product and LU would instantiate their blocked kernels for long double (compile time).
MatrixXld mul(const MatrixXld& A, const MatrixXld& B) {
  return A.lazyProduct(B);
}
MatrixXld inverse_l(MatrixXld A) {
  const Eigen::Index n = A.rows();
  MatrixXld B = MatrixXld::Identity(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = 0;
    A.col(k).tail(n - k).cwiseAbs().maxCoeff(&p);
    A.row(k).swap(A.row(k + p));
    B.row(k).swap(B.row(k + p));
    const long double pivot = A(k, k);
    A.row(k) /= pivot;
    B.row(k) /= pivot;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i == k) continue;
      const long double f = A(i, k);
      A.row(i) -= f * A.row(k);
      B.row(i) -= f * B.row(k);
    }
  }
  return B;
}

// dr_expinv (dl_expinv for -ad): the Bernoulli series (5.33) below pi, where it converges fast;
// above (S3), where it converges ever more slowly towards its radius 2 pi, the inverse of the
// entire series (5.31).  That series' absolute error, <= eps_L (e^theta - 1) / theta < 1e-17,
// becomes ~1e-17 theta / (2 pi - theta) relative in the inverse: at most 6e-9 at 2 pi - 1e-8,
// the closest angle sampled, where the bound is 1e-14 kappa = 6e-6.
template <int N>
MatL<N> reference_dr_expinv(const MatL<N>& ad, double theta) {
  if (theta < kPi) return series_dr_expinv<N>(ad);
  // partial pivoting: near 2 pi two eigenvalues of dr_exp vanish together, and the cofactor
  // inverse of a fixed 3x3 would divide by their product
  return inverse_l(series_dr_exp<N>(ad));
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

// Measures one tangent of group H (double or float) against the long-double series.  Above pi
// (S3) the errors of dr_expinv and dl_expinv are recorded divided by kappa(theta).
template <class H>
void measure(const TangentOf<H>& a, double theta, Report& r) {
  using S = ScalarOf<H>;
  constexpr int n = H::Dof;
  const auto hat = hat_l<H>(a);
  const auto ad = ad_l<H>(a);
  const auto exp_ref = series_exp<H::Dim>(hat);
  const auto dr_ref = series_dr_exp<n>(ad);
  const auto dl_ref = series_dl_exp<n>(ad);
  const auto dri_ref = reference_dr_expinv<n>(ad, theta);
  const auto dli_ref = reference_dr_expinv<n>((-ad).eval(), theta);
  typename H::Jacobian J;
  const H x = H::exp(a, &J);
  r["exp"].update(strict_rel_err(x.matrix(), exp_ref), theta);
  r["dr_exp"].update(strict_rel_err(H::dr_exp(a), dr_ref), theta);
  r["exp(a, &J)"].update(strict_rel_err(J, dr_ref), theta);
  r["dl_exp"].update(strict_rel_err(H::dl_exp(a), dl_ref), theta);
  r["dr_expinv"].update(strict_rel_err(H::dr_expinv(a), dri_ref) / kappa(theta), theta);
  r["dl_expinv"].update(strict_rel_err(H::dl_expinv(a), dli_ref) / kappa(theta), theta);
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
  // log's cut: pi, or 2 pi for S3 (whose log is smooth at pi)
  if (theta <= Spec<H>::max_angle - 1e-9 && (theta > kPi || theta <= kPi - 1e-9)) {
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

void expect_bounds(const char* name, const Report& rd, const Report& rf) {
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

// Measures G at the given angles in double, and in float on every 4th angle (the float
// tangent is the rounded double one; its reference is computed from the rounded values) when
// its angle stays below float_limit.
template <class G, class Urbg>
void measure_angles(Urbg& urbg, const std::vector<double>& angles, long double float_limit,
                    Report& rd, Report& rf) {
  using Gf = liekit::Rebind<G, float>;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const auto a = tangent_with_angle<G>(urbg, angles[i]);
    measure<G>(a, angles[i], rd);
    if (i % 4 == 0) {
      const TangentOf<Gf> af = a.template cast<float>();
      if (static_cast<long double>(angle<Gf>(af)) < float_limit)
        measure<Gf>(af, static_cast<double>(angle<Gf>(af)), rf);
    }
  }
}

template <class G>
void run_accuracy(const char* name) {
  Report rd, rf;
  auto urbg = make_rng(41);
  measure_angles<G>(urbg, accuracy_angles(), kPiL, rd, rf);
  expect_bounds(name, rd, rf);
  if constexpr (Spec<G>::max_angle > kPi) {
    // S3 in (pi, 2 pi), its dr_expinv and dl_expinv relative to kappa; float up to 2 pi - 1e-5,
    // 20 float units clear of the pole
    Report bd, bf;
    measure_angles<G>(urbg, beyond_pi_angles(), 2 * kPiL - 1e-5L, bd, bf);
    expect_bounds((std::string(name) + " (pi, 2pi)").c_str(), bd, bf);
  }
}

// ---- operations ---------------------------------------------------------------------------
// The references of the operations, in long double, from definitions rather than from the
// formulas of lie_group_base.hpp:
//   elements   the matrix form of the double coefficients (their widening is exact), products
//              and inverse_l (not the group's inverse);
//   Ad         its definition hat(Ad(X) a) = X hat(a) X^-1, and Ad(exp a) = exp(ad a);
//   log        of an X known to be exp(a) exp(r) with r a rounding residual (|r| ~ 1e-16):
//              a + dr_expinv(a) r with r = vee(exp(-a) X - I), exact to first order in r (the
//              neglected terms are ~|r|^2, below 1e-31).  Above pi (S3) that sum carries the
//              long-double rounding of r times |dr_expinv| ~ kappa (5e-11 at 2 pi - 1e-8), so
//              there the logs are the long-double group's (2 atan2(|v|, w) v / |v|, whose
//              arguments are exact sums of exact products to within eps_L);
//   dr_exp     the series (5.31); dr_expinv as in reference_dr_expinv.
// The chain rules (5.36)-(5.48) combine them; OperationReferencesMatchNumericalDerivatives
// checks every reference Jacobian against central differences, so no formula is checked
// against itself.  The references are on dynamic-size matrices: one instantiation of each
// long-double matrix operation serves every group (compile time).
using VectorXld = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
template <class G>
using GroupL = LongDoubleGroup<G>;

template <class G>
MatrixXld hat_x(const VectorXld& a) {
  return GroupL<G>::hat(typename GroupL<G>::Tangent(a));
}
template <class G>
VectorXld vee_x(const MatrixXld& A) {
  return GroupL<G>::vee(typename GroupL<G>::MatrixType(A));
}
template <class G>
MatrixXld ad_x(const VectorXld& a) {
  return GroupL<G>::ad(typename GroupL<G>::Tangent(a));
}
template <class G>
GroupL<G> widen(const G& x) {
  return GroupL<G>::from_coeffs_unchecked(x.coeffs().template cast<long double>());
}

template <class G>
MatrixXld adjoint_x(const MatrixXld& X) {
  const MatrixXld X_inv = inverse_l(X);
  MatrixXld A(G::Dof, G::Dof);
  for (int i = 0; i < G::Dof; ++i)
    A.col(i) = vee_x<G>(mul(mul(X, hat_x<G>(VectorXld::Unit(G::Dof, i))), X_inv));
  return A;
}

// The action of X on points as a (PointDim + 1)-square matrix A(X) (homogeneous for rigid
// motions), and A(X) dA_i with dA_i = d/dd_i A(exp(d)) at d = 0: then x . p = A [p; 1] and
// d/dd_i (x exp(d)) . p = A dA_i [p; 1].  S3 acts by its rotation Ad(q), so dA_i = ad(e_i).
template <class G>
struct ActionX {
  static constexpr int P = G::PointDim;
  MatrixXld A = MatrixXld::Identity(P + 1, P + 1);
  std::vector<MatrixXld> A_dA;
  explicit ActionX(const MatrixXld& X) {
    constexpr bool quaternion = std::is_same_v<typename G::Kernel, liekit::S3Kernel<double>>;
    if constexpr (quaternion) {
      A.topLeftCorner(P, P) = adjoint_x<G>(X);
    } else if constexpr (G::Dim == P) {
      A.topLeftCorner(P, P) = X;
    } else {
      A = X;
    }
    for (int i = 0; i < G::Dof; ++i) {
      const VectorXld e = VectorXld::Unit(G::Dof, i);
      MatrixXld dA = MatrixXld::Zero(P + 1, P + 1);
      if constexpr (quaternion) {
        dA.topLeftCorner(P, P) = ad_x<G>(e);
      } else if constexpr (G::Dim == P) {
        dA.topLeftCorner(P, P) = hat_x<G>(e);
      } else {
        dA = hat_x<G>(e);
      }
      A_dA.push_back(mul(A, dA));
    }
  }
};

// One sample: e = exp(a), x = y exp(a), x2 = exp(a) y (so that x (-) y and x2 (-)l y are a up
// to rounding), y random, p a point in [-1, 1]^PointDim.
template <class G>
struct OperationSample {
  TangentOf<G> a;
  G e, x, x2, y;
  typename G::Point p;
};

template <class G, class Urbg>
OperationSample<G> operation_sample(Urbg& urbg, double theta) {
  OperationSample<G> s;
  s.a = tangent_with_angle<G>(urbg, theta);
  s.y = G::exp(random_tangent<G>(urbg));
  s.e = G::exp(s.a);
  s.x = s.y * s.e;
  s.x2 = s.e * s.y;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < G::PointDim; ++i) s.p(i) = u(urbg);
  return s;
}

struct OperationReference {
  MatrixXld inverse, compose, between, rplus, lplus;
  MatrixXld Ad, inverse_J, compose_Jx, between_Jx, rplus_Jx, rplus_Ja, lplus_Ja;
  MatrixXld log_J, rminus_Jx, rminus_Jy, lminus_Jx, lminus_Jy;
  VectorXld log, rminus, lminus, act;
  MatrixXld act_Jx, act_Jp;
};

template <class G>
OperationReference operation_reference(const OperationSample<G>& s, double theta) {
  constexpr int n = G::Dof, P = G::PointDim;
  const auto matrix = [](const G& g) -> MatrixXld { return widen(g).matrix(); };
  const MatrixXld E = matrix(s.e), X = matrix(s.x), X2 = matrix(s.x2), Y = matrix(s.y);
  const MatrixXld Y_inv = inverse_l(Y), I = MatrixXld::Identity(G::Dim, G::Dim);
  const VectorXld a = s.a.template cast<long double>();
  const MatrixXld ad = ad_x<G>(a);
  OperationReference r;
  r.Ad = adjoint_x<G>(E);
  r.inverse = inverse_l(E);
  r.inverse_J = -r.Ad;  // (5.40)
  r.compose = mul(X, Y);
  r.compose_Jx = adjoint_x<G>(Y_inv);  // (5.36)
  r.between = mul(inverse_l(X), Y);
  r.between_Jx = -adjoint_x<G>(mul(Y_inv, X));
  const MatrixXld exp_a = series_exp<Eigen::Dynamic>(hat_x<G>(a));
  r.rplus = mul(Y, exp_a);
  r.rplus_Jx = series_exp<Eigen::Dynamic>(-ad);    // Ad(exp(a))^-1 (5.45)
  r.rplus_Ja = series_dr_exp<Eigen::Dynamic>(ad);  // (5.46)
  r.lplus = mul(exp_a, Y);
  r.lplus_Ja = mul(adjoint_x<G>(Y_inv), r.rplus_Ja);
  if constexpr (Spec<G>::max_angle > kPi) {
    if (theta > kPi) {
      const GroupL<G> y = widen(s.y);
      r.log = widen(s.e).log();
      r.rminus = (y.inverse() * widen(s.x)).log();
      r.lminus = (widen(s.x2) * y.inverse()).log();
    }
  }
  if (theta <= kPi) {
    const MatrixXld exp_minus_a = series_exp<Eigen::Dynamic>(hat_x<G>(-a));
    const MatrixXld dr_expinv_a = reference_dr_expinv<Eigen::Dynamic>(ad, theta);
    const auto log_near = [&](const MatrixXld& M) -> VectorXld {
      return a + mul(dr_expinv_a, vee_x<G>(mul(exp_minus_a, M) - I));
    };
    r.log = log_near(E);
    r.rminus = log_near(mul(Y_inv, X));
    r.lminus = log_near(mul(X2, Y_inv));
  }
  r.log_J = reference_dr_expinv<Eigen::Dynamic>(ad_x<G>(r.log), theta);  // (5.42)
  const MatrixXld ad_d = ad_x<G>(r.rminus);
  r.rminus_Jx = reference_dr_expinv<Eigen::Dynamic>(ad_d, theta);    // (5.47)
  r.rminus_Jy = -reference_dr_expinv<Eigen::Dynamic>(-ad_d, theta);  // -dl_expinv (5.48)
  r.lminus_Jx = mul(reference_dr_expinv<Eigen::Dynamic>(ad_x<G>(r.lminus), theta), adjoint_x<G>(Y));
  r.lminus_Jy = -r.lminus_Jx;
  const ActionX<G> action(E);
  VectorXld ph(P + 1);
  ph << s.p.template cast<long double>(), 1.0L;
  r.act = mul(action.A, ph).col(0).head(P);
  r.act_Jx.resize(P, n);
  for (int i = 0; i < n; ++i)
    r.act_Jx.col(i) = mul(action.A_dA[static_cast<std::size_t>(i)], ph).col(0).head(P);
  r.act_Jp = action.A.topLeftCorner(P, P);
  return r;
}

// Records got against ref: strict_rel_err, or with the floor 1 of rel_err for the differences
// of two elements (rminus, lminus), whose coefficients are O(1): a difference a rounding apart
// cannot be resolved below eps absolute, by any method that forms y^-1 x.  Divided by scale.
void record(Report& r, const std::string& name, const MatrixXld& got, const MatrixXld& ref,
            double theta, double scale = 1, bool floor = false) {
  r[name].update((floor ? rel_err(got, ref) : strict_rel_err(got, ref)) / scale, theta);
}

// Measures every operation of one sample in double.  The quantities that go through dr_expinv
// or dl_expinv (log(&J), rminus, lminus) are recorded divided by kappa(theta), which is 1 below
// pi (S3's angles above pi only).
template <class G>
void measure_operations(const OperationSample<G>& s, double theta, Report& r) {
  const OperationReference ref = operation_reference(s, theta);
  const double k = kappa(theta);
  using J = typename G::Jacobian;
  const MatrixXld I = MatrixXld::Identity(G::Dof, G::Dof);
  J J1, J2;
  const auto wide = [](const auto& m) -> MatrixXld { return m.template cast<long double>(); };
  record(r, "Ad", wide(s.e.Ad()), ref.Ad, theta);
  record(r, "inverse", wide(s.e.inverse(&J1).matrix()), ref.inverse, theta);
  record(r, "inverse J", wide(J1), ref.inverse_J, theta);
  record(r, "compose", wide(s.x.compose(s.y, &J1, &J2).matrix()), ref.compose, theta);
  record(r, "compose J_x", wide(J1), ref.compose_Jx, theta);
  record(r, "compose J_y", wide(J2), I, theta);
  record(r, "between", wide(s.x.between(s.y, &J1, &J2).matrix()), ref.between, theta);
  record(r, "between J_x", wide(J1), ref.between_Jx, theta);
  record(r, "between J_y", wide(J2), I, theta);
  record(r, "rplus", wide(s.y.rplus(s.a, &J1, &J2).matrix()), ref.rplus, theta);
  record(r, "rplus J_x", wide(J1), ref.rplus_Jx, theta);
  record(r, "rplus J_a", wide(J2), ref.rplus_Ja, theta);
  record(r, "lplus", wide(s.y.lplus(s.a, &J1, &J2).matrix()), ref.lplus, theta);
  record(r, "lplus J_x", wide(J1), I, theta);
  record(r, "lplus J_a", wide(J2), ref.lplus_Ja, theta);
  record(r, "log", wide(s.e.log(&J1)), ref.log, theta);
  record(r, "log(x, &J) J", wide(J1), ref.log_J, theta, k);
  record(r, "rminus", wide(s.x.rminus(s.y, &J1, &J2)), ref.rminus, theta, k, true);
  record(r, "rminus J_x", wide(J1), ref.rminus_Jx, theta, k);
  record(r, "rminus J_y", wide(J2), ref.rminus_Jy, theta, k);
  record(r, "lminus", wide(s.x2.lminus(s.y, &J1, &J2)), ref.lminus, theta, k, true);
  record(r, "lminus J_x", wide(J1), ref.lminus_Jx, theta, k);
  record(r, "lminus J_y", wide(J2), ref.lminus_Jy, theta, k);
  typename G::PointJacobian Jx;
  typename G::PointMatrix Jp;
  record(r, "act", wide(s.e.act(s.p, &Jx, &Jp)), ref.act, theta);
  record(r, "act J_x", wide(Jx), ref.act_Jx, theta);
  record(r, "act J_p", wide(Jp), ref.act_Jp, theta);
}

// Every 16th angle of the grid (62 per decade) but those within 1e-9 of pi, log's cut, and the
// last one, pi - 1e-9; S3's angles above pi likewise.
constexpr std::size_t kOperationStride = 16;
std::vector<double> operation_angles(bool beyond_pi) {
  std::vector<double> angles;
  const auto grid = accuracy_angles();
  for (std::size_t i = 0; i < grid.size(); i += kOperationStride) {
    if (grid[i] <= kPi - 1e-9) angles.push_back(grid[i]);
  }
  angles.push_back(grid.back());
  if (beyond_pi) {
    const auto beyond = beyond_pi_angles();
    for (std::size_t i = 0; i < beyond.size(); i += kOperationStride) angles.push_back(beyond[i]);
    angles.push_back(beyond.back());
  }
  return angles;
}

template <class G>
void run_operations(const char* name) {
  Report r;
  auto urbg = make_rng(44);
  for (const double theta : operation_angles(Spec<G>::max_angle > kPi)) {
    measure_operations<G>(operation_sample<G>(urbg, theta), theta, r);
  }
  print(name, "double", r);
  // 1e-14 as for exp (~50 unit roundoffs: each operation chains a few O(1)-conditioned steps)
  for (const auto& [fn, w] : r) {
    EXPECT_LE(w.err, 1e-14) << name << " " << fn << " at angle " << w.angle;
  }
}

template <class G>
class GroupAccuracy : public ::testing::Test {};
TYPED_TEST_SUITE(GroupAccuracy, AccuracyGroups, GroupNames);

TYPED_TEST(GroupAccuracy, MatchesTheLongDoubleSeries) {
  run_accuracy<TypeParam>(liekit::group_name<TypeParam>().c_str());
}

TYPED_TEST(GroupAccuracy, OperationsMatchTheLongDoubleReferences) {
  run_operations<TypeParam>(liekit::group_name<TypeParam>().c_str());
}

// The references of the operations against central differences of the double operations'
// values (numerical_jacobian, the kit's Tol::fd = 1e-10), at angles whose difference steps
// (7.4e-4) stay clear of log's cut, and the reference logs against the double ones
// (Tol::identity = 1e-12): a wrong reference is off by O(1), and these checks use no
// Jacobian formula.  SO3 (a linear action), S3 (the quaternion's action and angles above pi)
// and SE3 (homogeneous) cover every branch of the references; SE2, SO2 and U1 take the same.
template <class G>
void check_operation_references() {
  using T = TangentOf<G>;
  using Point = typename G::Point;
  auto urbg = make_rng(45);
  std::vector<double> angles = {0.5, 2.0, 2.6};
  if constexpr (Spec<G>::max_angle > kPi) angles.insert(angles.end(), {4.0, 5.5});
  constexpr double tol = Tol<double>::fd;
  for (const double theta : angles) {
    SCOPED_TRACE(liekit::group_name<G>() + " at angle " + std::to_string(theta));
    const OperationSample<G> s = operation_sample<G>(urbg, theta);
    const OperationReference ref = operation_reference(s, theta);
    const G &e = s.e, &x = s.x, &x2 = s.x2, &y = s.y;
    EXPECT_TRUE(MatrixNear(e.log(), ref.log, Tol<double>::identity));
    EXPECT_TRUE(MatrixNear(x.rminus(y), ref.rminus, Tol<double>::identity));
    EXPECT_TRUE(MatrixNear(x2.lminus(y), ref.lminus, Tol<double>::identity));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([](const G& g) { return g.inverse(); }, e),
                           ref.inverse_J, tol));
    EXPECT_TRUE(
        MatrixNear(numerical_jacobian([&](const G& g) { return g * y; }, x), ref.compose_Jx, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const G& g) { return g.between(y); }, x),
                           ref.between_Jx, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const G& g) { return g.rplus(s.a); }, y),
                           ref.rplus_Jx, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const T& b) { return y.rplus(b); }, s.a),
                           ref.rplus_Ja, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const T& b) { return y.lplus(b); }, s.a),
                           ref.lplus_Ja, tol));
    EXPECT_TRUE(
        MatrixNear(numerical_jacobian([](const G& g) { return g.log(); }, e), ref.log_J, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const G& g) { return g.rminus(y); }, x),
                           ref.rminus_Jx, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const G& g) { return x.rminus(g); }, y),
                           ref.rminus_Jy, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const G& g) { return g.lminus(y); }, x2),
                           ref.lminus_Jx, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const G& g) { return x2.lminus(g); }, y),
                           ref.lminus_Jy, tol));
    EXPECT_TRUE(
        MatrixNear(numerical_jacobian([&](const G& g) { return g.act(s.p); }, e), ref.act_Jx, tol));
    EXPECT_TRUE(MatrixNear(numerical_jacobian([&](const Point& q) { return e.act(q); }, s.p),
                           ref.act_Jp, tol));
  }
}

TEST(Accuracy, OperationReferencesMatchNumericalDerivatives) {
  check_operation_references<liekit::SO3d>();
  check_operation_references<liekit::S3d>();
  check_operation_references<liekit::SE3d>();
}

// SE3's rotation is SO3's and S3's: the rotation blocks of its exp, log, Ad, ad, dexp family,
// action, compose, inverse and rminus, with their Jacobians, against the same quantities of
// SO3 and S3 at the same rotation, at the operations' angles (below pi).  Each side assembles the
// same coefficients of theta^2 in a few roundings of O(1) terms (Rodrigues, or the quaternion's
// rotation matrix), within ~8 eps each: 16 eps relative.  The logs (log, rminus) take
// different routes (the matrix's symmetric part near pi against the quaternion's atan2) on
// inputs a few eps apart, through dr_expinv of norm <= 2: 32 eps.  The translation-rotation blocks
// below the diagonal are exactly zero.
struct RotationBlocks {
  Report& r;
  double theta;
  void match_blocks(const char* name, const Eigen::Matrix<double, 6, 6>& J,
                    const Eigen::Matrix3d& R) {
    r[name].update(std::max(strict_rel_err(J.topLeftCorner<3, 3>(), R),
                            strict_rel_err(J.bottomRightCorner<3, 3>(), R)),
                   theta);
    r[std::string(name) + " lower block"].update(J.bottomLeftCorner<3, 3>().norm(), theta);
  }
  template <class A, class B>
  void match(const std::string& name, const A& got, const B& want) {
    r[name].update(strict_rel_err(got, want), theta);
  }
};

TEST(Accuracy, SE3RotationBlocksAreSO3AndS3) {
  using liekit::S3d;
  using liekit::SE3d;
  using liekit::SO3d;
  auto urbg = make_rng(46);
  Report report;
  for (const double theta : operation_angles(false)) {
    RotationBlocks b{report, theta};
    const SE3d::Tangent a = tangent_with_angle<SE3d>(urbg, theta);
    const Eigen::Vector3d w = a.tail<3>(), p = tangent_with_angle<SO3d>(urbg, 1.0);
    const SE3d y = SE3d::exp(random_tangent<SE3d>(urbg));
    SE3d::Jacobian J, J2;
    SO3d::Jacobian K, K2;
    const SE3d x = SE3d::exp(a, &J);
    const SO3d R = x.so3(), Ry = y.so3();
    b.match("exp, SO3", R.matrix(), SO3d::exp(w).matrix());
    b.match("exp, S3", x.s3().coeffs(), S3d::exp(w).coeffs());
    b.match_blocks("exp(a, &J)", J, SO3d::dr_exp(w));
    b.match_blocks("dr_exp", SE3d::dr_exp(a), SO3d::dr_exp(w));
    b.match_blocks("dl_exp", SE3d::dl_exp(a), SO3d::dl_exp(w));
    b.match_blocks("dr_expinv", SE3d::dr_expinv(a), SO3d::dr_expinv(w));
    b.match_blocks("dr_expinv, S3", SE3d::dr_expinv(a), S3d::dr_expinv(w));
    b.match_blocks("dl_expinv", SE3d::dl_expinv(a), SO3d::dl_expinv(w));
    b.match_blocks("ad", SE3d::ad(a), SO3d::ad(w));
    b.match_blocks("Ad", x.Ad(), R.Ad());
    b.match_blocks("Ad, S3", x.Ad(), x.s3().Ad());
    const SE3d::Tangent d = x.log(&J);
    b.match("log, SO3", d.tail<3>(), R.log(&K));
    b.match("log, S3", d.tail<3>(), x.s3().log());
    b.match_blocks("log(x, &J)", J, K);
    Eigen::Matrix<double, 3, 6> Jx;
    Eigen::Matrix3d Jp, Kx, Kp;
    const Eigen::Vector3d q = x.act(p, &Jx, &Jp), q_rot = R.act(p, &Kx, &Kp);
    b.match("act", (q - x.translation()).eval(), q_rot);
    b.match("act J_x", Jx.rightCols<3>(), Kx);
    b.match("act J_p", Jp, Kp);
    b.match("compose", x.compose(y, &J, &J2).so3().matrix(), R.compose(Ry, &K, &K2).matrix());
    b.match_blocks("compose J_x", J, K);
    b.match("inverse", x.inverse(&J).so3().matrix(), R.inverse(&K).matrix());
    b.match_blocks("inverse J", J, K);
    const SE3d::Tangent dy = x.rminus(y, &J, &J2);
    b.match("rminus", dy.tail<3>(), R.rminus(Ry, &K, &K2));
    b.match_blocks("rminus J_x", J, K);
    b.match_blocks("rminus J_y", J2, K2);
  }
  print("SE3d", "double", report);
  const double eps = std::numeric_limits<double>::epsilon();
  for (const auto& [name, w] : report) {
    const bool lower = name.find("lower block") != std::string::npos;
    const bool via_log = name.rfind("log", 0) == 0 || name.rfind("rminus", 0) == 0;
    const double bound = lower ? 0 : via_log ? 32 * eps : 16 * eps;
    EXPECT_LE(w.err, bound) << name << " at angle " << w.angle;
  }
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
