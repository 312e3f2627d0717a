// Planar rotation helpers shared by U1, SO2 and SE2 (reference notes chapter 10).
#pragma once

#include <Eigen/Core>

namespace liekit::detail {

// J = [0 -1; 1 0], the generator of planar rotations: J p rotates p by +90 degrees.
template <class Derived>
Eigen::Matrix<typename Derived::Scalar, 2, 1> perp(const Eigen::MatrixBase<Derived>& p) {
  return Eigen::Matrix<typename Derived::Scalar, 2, 1>(-p(1), p(0));
}

// The rotation matrix [c -s; s c] of the unit complex number c + i s.
template <class S>
Eigen::Matrix<S, 2, 2> planar_matrix(const S& c, const S& s) {
  Eigen::Matrix<S, 2, 2> R;
  R << c, -s, s, c;
  return R;
}

}  // namespace liekit::detail
