// The reusable invariant kit of the liekit tests.
//
//  * numerical_jacobian: derivatives on manifolds by central differences in the tangent space,
//    for functions group->group, group->vector, vector->group and vector->vector, with right
//    (x (+) a = x exp(a)) or left (exp(a) x) perturbation of the input and difference of the
//    output.
//  * seeded samplers: random elements, tangent vectors with a prescribed rotation angle and
//    the edge angles around every threshold of detail/numerics.hpp.
//  * gtest type lists over the groups x {double, float}, grown as the group headers appear.
//  * per-scalar tolerances, each with the reason for its size.
//  * long-double references from the defining series of the reference notes: the matrix
//    exponential, (5.31) dr_exp / dl_exp and (5.33) dr_expinv / dl_expinv (with B_0 = 1).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "liekit/detail/numerics.hpp"
#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "test_throws.hpp"

namespace liekit_test {

inline constexpr long double kPiL = std::numbers::pi_v<long double>;
inline constexpr double kPi = std::numbers::pi;

// ---- type lists ------------------------------------------------------------------------------
// Concat<std::tuple<A...>, std::tuple<B...>, ...>::type is ::testing::Types<A..., B..., ...>.
template <class... Lists>
struct Concat;
template <class... A>
struct Concat<std::tuple<A...>> {
  using type = ::testing::Types<A...>;
  using tuple = std::tuple<A...>;
};
template <class... A, class... B, class... Rest>
struct Concat<std::tuple<A...>, std::tuple<B...>, Rest...>
    : Concat<std::tuple<A..., B...>, Rest...> {};

// The one list of the tests' groups, over double: adding a group is one line here.  Every
// typed suite takes its groups from these lists.
using DoubleGroupsTuple = std::tuple<liekit::SO3d, liekit::S3d, liekit::SE3d, liekit::SE2d,
                                     liekit::SO2d, liekit::U1d, liekit::R3d, liekit::SE23d,
                                     liekit::SGal3d, liekit::Bundle<liekit::SE3d, liekit::R3d>,
                                     liekit::Bundle<liekit::S3d, liekit::SO2d, liekit::R2d>>;

// The same groups over another scalar.
template <class Tuple, class T>
struct RebindAll;
template <class... G, class T>
struct RebindAll<std::tuple<G...>, T> {
  using type = std::tuple<liekit::Rebind<G, T>...>;
};
using FloatGroupsTuple = RebindAll<DoubleGroupsTuple, float>::type;

// The groups of a list that satisfy Pred, in order.
template <template <class> class Pred, class Tuple>
struct Filter;
template <template <class> class Pred, class... G>
struct Filter<Pred, std::tuple<G...>>
    : Concat<std::tuple<>, std::conditional_t<Pred<G>::value, std::tuple<G>, std::tuple<>>...> {};

// The sanitizer build (LIEKIT_TEST_LITE) looks for memory and undefined-behaviour errors, which
// depend on the code paths, not on the values: it keeps one group of each shape (rotation
// matrix, unit quaternion, rigid motion, planar motion, product) in double and one in float, for
// the float thresholds.  The groups it leaves out (U1, SO2, Rn, the three-part Bundle) are parts
// of those or the same code on fewer coefficients.  Suites that need double (Jets, Ceres,
// splines) keep the same shapes but the quaternion.
using LiteGroupsTuple = std::tuple<liekit::SO3d, liekit::S3d, liekit::SE3d, liekit::SE2d,
                                   liekit::Bundle<liekit::SE3d, liekit::R3d>, liekit::SE3f>;
using LiteDoubleGroupsTuple =
    std::tuple<liekit::SO3d, liekit::SE3d, liekit::SE2d, liekit::Bundle<liekit::SE3d, liekit::R3d>>;

template <class Tuple>
struct NotIn;
template <class... L>
struct NotIn<std::tuple<L...>> {
  template <class G>
  struct pred : std::bool_constant<!(std::is_same_v<G, L> || ...)> {};
};

// A Release build runs every group over double and float.  The unit preset, which runs beside
// the sanitizer build (LIEKIT_TEST_REST), runs the rest: the two builds run each group once.
#if defined(LIEKIT_TEST_LITE)
using AllGroupsTuple = LiteGroupsTuple;
using DoubleGroups = Concat<LiteDoubleGroupsTuple>::type;
#elif defined(LIEKIT_TEST_REST)
using AllGroupsTuple =
    Filter<NotIn<LiteGroupsTuple>::pred, Concat<DoubleGroupsTuple, FloatGroupsTuple>::tuple>::tuple;
using DoubleGroups = Filter<NotIn<LiteDoubleGroupsTuple>::pred, DoubleGroupsTuple>::type;
#else
using AllGroupsTuple = Concat<DoubleGroupsTuple, FloatGroupsTuple>::tuple;
using DoubleGroups = Concat<DoubleGroupsTuple>::type;
#endif

template <class G>
struct IsDouble : std::is_same<typename G::Scalar, double> {};
template <class G>
struct IsFloat : std::is_same<typename G::Scalar, float> {};

// A file listed as SPLIT_BY_SCALAR in tests/CMakeLists.txt compiles twice, each unit taking
// one scalar's half of the list.
#if defined(LIEKIT_TEST_DOUBLE_HALF)
using AllGroups = Filter<IsDouble, AllGroupsTuple>::type;
#elif defined(LIEKIT_TEST_FLOAT_HALF)
using AllGroups = Filter<IsFloat, AllGroupsTuple>::type;
#else
using AllGroups = Concat<AllGroupsTuple>::type;
#endif

// The groups of the accuracy goal: those with a rotation, in double (float is derived from
// each by cast); Bundles are their parts.
template <class G>
struct HasRotation : std::bool_constant<!liekit::is_bundle_v<G> && (G::Kernel::rotation.size > 0)> {
};
using AccuracyGroups = Filter<HasRotation, DoubleGroupsTuple>::type;

// ---- what the kit needs to know about a group: the kernel's own facts --------------------
// rot_offset / rot_dim locate the rotation angle in the tangent (none for Rn; -1 for a Bundle,
// whose parts have theirs); max_angle is the radius of the principal ball of log (2 pi for the
// double cover S3; pi for the norm of Rn's sampled tangents); abelian groups have ad = 0.
template <class G>
constexpr double max_angle_of() {
  using K = typename G::Kernel;
  if constexpr (liekit::is_bundle_v<G>) {
    return []<std::size_t... I>(std::index_sequence<I...>) {
      return std::min({max_angle_of<typename K::template Part<I>>()...});
    }
    (std::make_index_sequence<K::Count>{});
  } else {
    return K::rotation.size > 0 ? K::log_radius : kPi;
  }
}
template <class G>
struct Spec {
  using K = typename G::Kernel;
  static constexpr bool bundle = liekit::is_bundle_v<G>;
  static constexpr int rot_offset = bundle ? -1 : K::rotation.offset;
  static constexpr int rot_dim = bundle ? -1 : K::rotation.size;
  static constexpr double max_angle = max_angle_of<G>();
  static constexpr bool abelian = K::commutative;
};

// Readable typed-test names ("SO3d", "Bundle_SE3d_R3d") from the kernels' names.
template <class G>
std::string group_name() {
  std::string name;
  for (const char c : liekit::group_name<G>()) {
    if (c == '<' || c == ',') name.push_back('_');
    if (c != '<' && c != '>' && c != ',' && c != ' ') name.push_back(c);
  }
  return name;
}
// gtest's NameGenerator for TYPED_TEST_SUITE over groups.
struct GroupNames {
  template <class G>
  static std::string GetName(int) {
    return group_name<G>();
  }
};

template <class G>
constexpr bool is_bundle = liekit::is_bundle_v<G>;

template <class G>
using ScalarOf = typename G::Scalar;
template <class G>
using TangentOf = typename G::Tangent;

// ---- tolerances --------------------------------------------------------------------------
// All are relative: ||got - ref|| <= tol * max(1, ||ref||) for matrices and tangents (the
// floor 1 because Jacobians and tangents of unit-size arguments are O(1)), unless a test
// says otherwise.
template <class S>
struct Tol {
  static constexpr bool kDouble = !std::is_same_v<S, float>;
  static constexpr S eps = std::numeric_limits<S>::epsilon();
  // A chain of a few well-conditioned operations (compose, inverse, exp, log): a handful of
  // roundings each of ~eps; 1e-12 in double (~5000 eps) / 2e-5 in float (~170 eps) leaves
  // room for the ~1/sin(theta) conditioning of the log axis near pi and for 10^4 samples.
  static constexpr S identity = kDouble ? S(1e-12) : S(2e-5);
  // Comparison against numerical_jacobian (liekit/numerical_diff.hpp): the Richardson-extrapolated
  // central difference has error ~ h^4 f^(5) + eps f / h with h = eps^(1/5), i.e. ~eps^(4/5) times
  // the size of the derivatives (3e-13 double, 3e-6 float); the derivatives of log and dr_expinv
  // grow towards pi, so a factor ~300 is allowed.
  static constexpr S fd = kDouble ? S(1e-10) : S(1e-3);
  // Comparison with Eigen's Pade matrix exponential (MatrixFunctions), itself accurate to a
  // few eps times the norm of the argument (<= ~5 here).
  static constexpr S matrix_exp = kDouble ? S(1e-13) : S(1e-5);
};

template <class A, class B>
double rel_err(const Eigen::MatrixBase<A>& got, const Eigen::MatrixBase<B>& ref) {
  using R = long double;
  const auto g = got.template cast<R>().eval();
  const auto r = ref.template cast<R>().eval();
  return static_cast<double>((g - r).norm() / std::max<R>(R(1), r.norm()));
}

// Strict relative error, no floor: ||got - ref|| / ||ref|| (||ref|| = 0 gives ||got||).
template <class A, class B>
double strict_rel_err(const Eigen::MatrixBase<A>& got, const Eigen::MatrixBase<B>& ref) {
  using R = long double;
  const auto g = got.template cast<R>().eval();
  const auto r = ref.template cast<R>().eval();
  const R n = r.norm();
  return static_cast<double>(n > R(0) ? (g - r).norm() / n : g.norm());
}

// The failure messages are built by non-template functions on dynamic long-double copies, so
// that each assertion's expression type instantiates a cast, not Eigen's printer.
using MatrixXld = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

inline std::string describe_got_ref(const MatrixXld& got, const MatrixXld& ref) {
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", ";\n", "[", "]");
  std::ostringstream os;
  os << "\n got:\n" << got.format(fmt) << "\n ref:\n" << ref.format(fmt);
  return os.str();
}

inline std::string describe_pair(const MatrixXld& x, const MatrixXld& y) {
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", ", ", "", "", "(", ")");
  std::ostringstream os;
  os << "x = " << x.transpose().format(fmt) << "\n y = " << y.transpose().format(fmt);
  return os.str();
}

// gtest assertion: rel_err(got, ref) <= tol, printing both on failure.
template <class A, class B>
::testing::AssertionResult MatrixNear(const Eigen::MatrixBase<A>& got,
                                      const Eigen::MatrixBase<B>& ref, double tol) {
  const MatrixXld g = got.template cast<long double>();
  const MatrixXld r = ref.template cast<long double>();
  if (g.rows() != r.rows() || g.cols() != r.cols()) {
    return ::testing::AssertionFailure() << "sizes differ" << describe_got_ref(g, r);
  }
  const double e = rel_err(g, r);
  if (e <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "relative error " << e << " > " << tol << describe_got_ref(g, r);
}

// Two group elements agree when their right difference is small: |y (-) x| <= tol.  For the
// double cover S3 this distinguishes q from -q, which is intended (they are different
// elements).
template <class X, class Y>
::testing::AssertionResult GroupNear(const liekit::LieGroupBase<X>& x,
                                     const liekit::LieGroupBase<Y>& y, double tol) {
  const double e = static_cast<double>(x.rminus(y).norm());
  if (e <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "|x (-) y| = " << e << " > " << tol << "\n "
                                       << describe_pair(x.coeffs().template cast<long double>(),
                                                        y.coeffs().template cast<long double>());
}

// Bitwise-equal coefficients: two computations that must take the same path (a Jacobian
// requested or not, a Map or an owned value).  rminus is no test of that: log(x^-1 x) of a
// rotation matrix is rounding, not zero.
template <class X, class Y>
::testing::AssertionResult SameCoeffs(const liekit::LieGroupBase<X>& x,
                                      const liekit::LieGroupBase<Y>& y) {
  if (x.coeffs() == y.coeffs()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << describe_pair(x.coeffs().template cast<long double>(),
                                                        y.coeffs().template cast<long double>());
}

// ---- numerical derivatives on manifolds ------------------------------------------------
// The library's own (liekit/numerical_diff.hpp): extrapolated central differences in the
// tangent space, on either side.
using liekit::numerical_diff_step;
using liekit::numerical_jacobian;
using liekit::Side;

// ---- samplers ------------------------------------------------------------------------------
inline constexpr std::uint64_t kSeed = 0x6c69656b69745453ULL;  // fixed: runs are repeatable

inline std::mt19937_64 make_rng(std::uint64_t salt = 0) {
  return std::mt19937_64(kSeed ^ (salt * 0x9e3779b97f4a7c15ULL));
}

// theta for which theta^2 = t (the thresholds of numerics.hpp are on theta^2).
inline double angle_of(double t) {
  return std::sqrt(t);
}

// The edge angles in [0, pi) for scalar S: exact zero, tiny angles, both sides of every
// threshold of detail/numerics.hpp (they are on theta^2: theta = sqrt(limit (1 -+ delta)),
// delta large enough to survive the rounding of |a|^2 in S), pi/2 and angles just below pi.
// kInverseTrigLimit is a threshold on sin^2(theta) in the SO3 log and on tan^2(theta/2) in
// the S3 log, so both crossing angles are included too.  Every angle is rounded to S and
// kept strictly below pi (float(pi) > pi).  A threshold past pi (the half-angle series end
// at theta = 3.32) is outside the range of log, where these samples must lie; test_numerics
// checks both sides of it on the coefficients, test_jet on their derivatives.
template <class S>
std::vector<S> edge_angles() {
  using liekit::detail::kInverseTrigLimit;
  const double delta = std::is_same_v<S, float> ? 1e-5 : 1e-12;
  std::vector<double> angles = {0.0,  1e-12, 1e-8,    1e-6,       1e-4,
                                1e-3, 0.5,   kPi / 2, kPi - 1e-6, kPi - 1e-9};
  for (const auto& threshold : liekit::detail::kAngleThresholds<S>) {
    if (threshold.limit >= kPi * kPi) continue;
    angles.push_back(angle_of(threshold.limit * (1 - delta)));
    angles.push_back(angle_of(threshold.limit * (1 + delta)));
  }
  const double L = kInverseTrigLimit<S>;
  for (double f : {1 - delta, 1 + delta}) {
    angles.push_back(std::asin(std::sqrt(L * f)));      // SO3: sin^2(theta) = L
    angles.push_back(2 * std::atan(std::sqrt(L * f)));  // S3: tan^2(theta/2) = L
  }
  std::vector<S> out;
  for (double a : angles) {
    S s = static_cast<S>(a);
    while (static_cast<long double>(s) >= kPiL) s = std::nextafter(s, S(0));
    if (a > 0 && a < kPi && s <= S(0)) continue;
    out.push_back(s);
  }
  return out;
}

template <class S, class Urbg>
Eigen::Matrix<S, Eigen::Dynamic, 1> random_unit(Urbg& urbg, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd v(n);
  do {
    for (int i = 0; i < n; ++i) v(i) = g(urbg);
  } while (v.norm() < 1e-3);
  return (v / v.norm()).cast<S>();
}

// A tangent vector of G whose rotation block has norm theta along a random axis, with the
// other (translation) components uniform in [-scale, scale].  For Rn (no rotation) the
// whole vector has norm theta; for a Bundle every part gets the angle theta.
template <class G, class Urbg>
TangentOf<G> tangent_with_angle(Urbg& urbg, ScalarOf<G> theta, double scale = 1.0) {
  using S = ScalarOf<G>;
  using Sp = Spec<G>;
  TangentOf<G> a;
  if constexpr (is_bundle<G>) {
    using K = typename G::Kernel;
    K::for_each_part([&](auto i) {
      using P = typename K::template Part<i>;
      a.template segment<P::Dof>(K::dof_offset[i]) = tangent_with_angle<P>(urbg, theta, scale);
    });
  } else {
    std::uniform_real_distribution<double> u(-scale, scale);
    for (int i = 0; i < G::Dof; ++i) a(i) = S(u(urbg));
    if constexpr (Sp::rot_dim > 0) {
      a.template segment<Sp::rot_dim>(Sp::rot_offset) =
          theta * random_unit<S>(urbg, Sp::rot_dim).template head<Sp::rot_dim>();
    } else {
      a = theta * random_unit<S>(urbg, G::Dof).template head<G::Dof>();
    }
  }
  return a;
}

// A random tangent vector with rotation angle uniform in [0, max_angle).
template <class G, class Urbg>
TangentOf<G> random_tangent(Urbg& urbg, double max_angle = kPi, double scale = 1.0) {
  std::uniform_real_distribution<double> u(0.0, max_angle);
  return tangent_with_angle<G>(urbg, ScalarOf<G>(u(urbg)), scale);
}

// The rotation angle of a tangent vector (the norm for Rn, the largest part's for a Bundle).
template <class G>
ScalarOf<G> angle(const TangentOf<G>& a) {
  using Sp = Spec<G>;
  if constexpr (is_bundle<G>) {
    using K = typename G::Kernel;
    ScalarOf<G> m(0);
    K::for_each_part([&](auto i) {
      using P = typename K::template Part<i>;
      using std::max;
      m = max(m, angle<P>(a.template segment<P::Dof>(K::dof_offset[i])));
    });
    return m;
  } else if constexpr (Sp::rot_dim > 0) {
    return a.template segment<Sp::rot_dim>(Sp::rot_offset).norm();
  } else {
    return a.norm();
  }
}

// The edge angles (each with `per_angle` random axes / translations) followed by `n_random`
// tangents of uniform angle in [0, pi).
template <class G>
std::vector<TangentOf<G>> tangent_samples(int n_random, int per_angle = 2, std::uint64_t salt = 1) {
  auto urbg = make_rng(salt);
  std::vector<TangentOf<G>> out;
  for (auto theta : edge_angles<ScalarOf<G>>()) {
    for (int k = 0; k < per_angle; ++k) out.push_back(tangent_with_angle<G>(urbg, theta));
  }
  for (int i = 0; i < n_random; ++i) out.push_back(random_tangent<G>(urbg));
  return out;
}

template <class G>
std::vector<typename G::Group> group_samples(int n, std::uint64_t salt = 2) {
  auto urbg = make_rng(salt);
  std::vector<typename G::Group> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out.push_back(G::Random(urbg));
  return out;
}

// ---- long-double references from the defining series -----------------------------------
template <int N>
using MatL = Eigen::Matrix<long double, N, N>;

// sum_k c(k) A^k, stopped once two consecutive terms are below 1e-24 of the sum (two, because
// the Bernoulli series has zero odd terms) or after max_terms.  N may be Eigen::Dynamic.
template <int N, class Coefficient>
MatL<N> matrix_series(const MatL<N>& A, Coefficient c, int max_terms = 400) {
  MatL<N> sum = MatL<N>::Zero(A.rows(), A.cols());
  MatL<N> power = MatL<N>::Identity(A.rows(), A.cols());
  int small = 0;
  for (int k = 0; k < max_terms; ++k) {
    const MatL<N> term = c(k) * power;
    sum += term;
    if (k > 2 && term.norm() <= 1e-24L * sum.norm()) {
      if (++small >= 2) break;
    } else {
      small = 0;
    }
    if constexpr (N == Eigen::Dynamic) {
      power = power.lazyProduct(A).eval();  // no general-product kernels for long double
    } else {
      power = (power * A).eval();
    }
  }
  return sum;
}

// n! in long double (exact up to 25!, then correctly rounded products), tabulated once.
inline long double factorial_l(int n) {
  static const std::vector<long double> table = [] {
    std::vector<long double> f(1000, 1.0L);
    for (std::size_t i = 1; i < f.size(); ++i) f[i] = f[i - 1] * static_cast<long double>(i);
    return f;
  }();
  return table.at(static_cast<std::size_t>(n));
}

// zeta(s) for even s >= 2 by Euler-Maclaurin: sum_{k<K} k^-s + K^(1-s)/(s-1) + K^-s/2 +
// s K^(-s-1)/12 - s(s+1)(s+2) K^(-s-3)/720 + s..(s+4) K^(-s-5)/30240; with K = 100 the next
// term is below 1e-20 relative for s = 2 and smaller for larger s.
inline long double zeta_l(int s) {
  const long double K = 100;
  long double z = 0;
  for (int k = 99; k >= 1; --k) z += std::pow(static_cast<long double>(k), -s);
  const long double sl = s;
  z += std::pow(K, 1 - sl) / (sl - 1) + std::pow(K, -sl) / 2 + sl * std::pow(K, -sl - 1) / 12 -
       sl * (sl + 1) * (sl + 2) * std::pow(K, -sl - 3) / 720 +
       sl * (sl + 1) * (sl + 2) * (sl + 3) * (sl + 4) * std::pow(K, -sl - 5) / 30240;
  return z;
}

// B_n / n!, the coefficients of t / (e^t - 1) (5.32, with B_0 = 1 and B_1 = -1/2), from
// B_2n = (-1)^(n+1) 2 (2n)! zeta(2n) / (2 pi)^2n, independent of the table in numerics.hpp.
inline long double bernoulli_over_factorial(int n) {
  static const std::vector<long double> table = [] {
    std::vector<long double> c(1000, 0.0L);
    c[0] = 1;
    c[1] = -0.5L;
    for (std::size_t m = 2; m < c.size(); m += 2) {
      const long double sign = (m / 2) % 2 == 1 ? 1 : -1;
      c[m] =
          sign * 2 * zeta_l(static_cast<int>(m)) / std::pow(2 * kPiL, static_cast<long double>(m));
    }
    return c;
  }();
  return table.at(static_cast<std::size_t>(n));
}

template <int N>
MatL<N> series_exp(const MatL<N>& A) {
  return matrix_series<N>(A, [](int k) { return 1 / factorial_l(k); });
}
// (5.31): dr_exp = sum (-1)^k / (k+1)! ad^k,  dl_exp = sum 1 / (k+1)! ad^k
template <int N>
MatL<N> series_dr_exp(const MatL<N>& ad) {
  return matrix_series<N>(ad, [](int k) { return (k % 2 ? -1 : 1) / factorial_l(k + 1); });
}
template <int N>
MatL<N> series_dl_exp(const MatL<N>& ad) {
  return matrix_series<N>(ad, [](int k) { return 1 / factorial_l(k + 1); });
}
// (5.33): dr_expinv = sum B_n (-1)^n / n! ad^n,  dl_expinv = sum B_n / n! ad^n  (theta < 2 pi)
template <int N>
MatL<N> series_dr_expinv(const MatL<N>& ad) {
  return matrix_series<N>(ad, [](int k) { return (k % 2 ? -1 : 1) * bernoulli_over_factorial(k); });
}
template <int N>
MatL<N> series_dl_expinv(const MatL<N>& ad) {
  return matrix_series<N>(ad, [](int k) { return bernoulli_over_factorial(k); });
}

// ad(a) and hat(a) in long double: the group rebound to long double (ad and hat are linear,
// so the rebinding adds no rounding beyond the exact widening of a).
template <class G>
using LongDoubleGroup = liekit::Rebind<G, long double>;

template <class G>
MatL<G::Dof> ad_l(const TangentOf<G>& a) {
  return LongDoubleGroup<G>::ad(a.template cast<long double>());
}
template <class G>
MatL<G::Dim> hat_l(const TangentOf<G>& a) {
  return LongDoubleGroup<G>::hat(a.template cast<long double>());
}

}  // namespace liekit_test
