// Rn: the vector space R^N as a Lie group under addition, so that vectors join products.
//
//   storage   x in R^N;  tangent a in R^N;  matrix [I x; 0 1] ((N+1) x (N+1))
//   exp(a) = a,  log(x) = x,  x y = x + y,  x^-1 = -x
//   Ad = I,  ad = 0,  dr_exp = dr_expinv = I
//   act       p -> p + x,  d/dx = I,  d/dp = I
#pragma once

#include <array>
#include <cstddef>

#include "lie_group_base.hpp"

namespace liekit {

namespace detail {
// "R" followed by the digits of N, as a constant string for RnKernel::name.
template <int N>
inline constexpr std::array<char, 12> rn_name = [] {
  std::array<char, 12> s{'R'};
  int digits = 1;
  for (int n = N; n >= 10; n /= 10) ++digits;
  for (int i = digits, n = N; i >= 1; --i, n /= 10)
    s[static_cast<std::size_t>(i)] = char('0' + n % 10);
  return s;
}();
}  // namespace detail

template <class Derived>
class RnInterface;

template <class Scalar_, int N>
struct RnKernel {
  static_assert(N >= 1, "Rn needs a fixed dimension N >= 1");
  using Scalar = Scalar_;
  static constexpr int Dof = N, RepSize = N, Dim = N + 1, PointDim = N;
  template <class T>
  using Rebind = RnKernel<T, N>;
  template <class Derived>
  using Interface = RnInterface<Derived>;
  static constexpr std::string_view name{detail::rn_name<N>.data()};
  static constexpr TangentBlock rotation{0, 0};
  static constexpr bool commutative = true;
  static constexpr double log_radius = std::numeric_limits<double>::infinity();

  using S = Scalar;
  using Vec = Eigen::Matrix<S, N, 1>;
  using Mat = Eigen::Matrix<S, N, N>;
  using MatrixType = Eigen::Matrix<S, N + 1, N + 1>;

  static Vec identity() { return Vec::Zero(); }
  template <class X, class Y>
  static Vec compose(const X& x, const Y& y) {
    return x + y;
  }
  template <class X>
  static Vec inverse(const X& x) {
    return -x;
  }
  static Vec exp(const Vec& a, Mat* J) {
    if (J) J->setIdentity();
    return a;
  }
  template <class X>
  static Vec log(const X& x, Mat* J) {
    if (J) J->setIdentity();
    return x;
  }
  template <class X>
  static Mat Ad(const X&) {
    return Mat::Identity();
  }
  static Mat ad(const Vec&) { return Mat::Zero(); }
  static MatrixType hat(const Vec& a) {
    MatrixType A = MatrixType::Zero();
    A.template topRightCorner<N, 1>() = a;
    return A;
  }
  static Vec vee(const MatrixType& A) { return A.template topRightCorner<N, 1>(); }
  template <class X>
  static MatrixType matrix(const X& x) {
    MatrixType M = MatrixType::Identity();
    M.template topRightCorner<N, 1>() = x;
    return M;
  }
  template <class X>
  static Vec act(const X& x, const Vec& p, Mat* J_x, Mat* J_p) {
    if (J_x) J_x->setIdentity();
    if (J_p) J_p->setIdentity();
    return p + x;
  }
  template <class X>
  static Mat plus_jacobian(const X&) {
    return Mat::Identity();
  }
  template <class X>
  static Mat minus_jacobian(const X&) {
    return Mat::Identity();
  }
  static Mat dr_exp(const Vec&) { return Mat::Identity(); }
  static Mat dr_expinv(const Vec&) { return Mat::Identity(); }
  template <class Urbg>
  static Vec random(Urbg& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Vec x;
    for (int i = 0; i < N; ++i) x(i) = S(u(urbg));
    return x;
  }
  static void normalize(Vec&) {}
};

template <class Derived>
class RnInterface : public LieGroupBase<Derived> {
  using Base = LieGroupBase<Derived>;

 public:
  using typename Base::Group;

  // The vector itself (writable through an owning element or a mutable Map).
  decltype(auto) vector() { return this->coeffs(); }
  decltype(auto) vector() const { return this->coeffs(); }
  template <class D>
  static Group from_vector(const Eigen::MatrixBase<D>& v) {
    return Group::from_coeffs_unchecked(v);
  }
};

template <class Scalar, int N>
using Rn = LieGroup<RnKernel<Scalar, N>>;
template <int N>
using Rnd = Rn<double, N>;
template <int N>
using Rnf = Rn<float, N>;
using R1d = Rn<double, 1>;
using R2d = Rn<double, 2>;
using R3d = Rn<double, 3>;
using R6d = Rn<double, 6>;
using R1f = Rn<float, 1>;
using R2f = Rn<float, 2>;
using R3f = Rn<float, 3>;
using R6f = Rn<float, 6>;

}  // namespace liekit
