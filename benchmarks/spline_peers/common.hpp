// bench_spline_peers: liekit's cumulative B-splines (spline/bspline.hpp) against basalt-headers'
// So3Spline (Sommer et al., CVPR 2020) on the same control points and query times, in one run.
// One translation unit per library (basalt needs the Sophus it pins, which must not meet
// another Sophus); benchmarks/spline_peers.py reads the run.
//
// Benchmarks, K the degree (basalt's order N = K + 1), lib one of
//   basalt          So3Spline<K + 1> (Sophus SO3: a unit quaternion), from its knots
//   SO3_raw, S3_raw liekit's eval_segment from the K + 1 raw control points of the segment, on
//                   SO3 (a 3x3 matrix) and S3 (a unit quaternion): the K logs and their
//                   Jacobians computed per call, as basalt does and as a residual over control
//                   point blocks does (like for like)
//   SO3_cached, S3_cached  liekit's BSpline::eval, whose v_j and their dr/dl_expinv are
//                   computed once at construction (cached: not like for like)
//
//   spline/K<k>/value/<lib>          x(t)
//   spline/K<k>/value_vel_acc/<lib>  x(t), body velocity and acceleration (basalt: evaluate and
//                                    accelerationBody, two calls)
//   spline/K<k>/value_jac/<lib>      x(t) and its Jacobians with respect to the K + 1 control
//                                    points (basalt: evaluate with its JacobianStruct)
//   spline/K<k>/all/<lib>            x(t), vel, acc and the Jacobians of all three (basalt:
//                                    evaluate and accelerationBody with both JacobianStructs)
//   exp/<lib>                        one exp of the library's rotation (liekit SO3, S3; Sophus)
//
// main() checks before timing that every library gives the same outputs at every query time
// (right Jacobians, x_m -> x_m exp(delta), read on the right of x(t)) and aborts if not.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace spline_peers {

constexpr int kControlPoints = 40;
constexpr int kSamples = 256;                // query times, cycled through
constexpr std::int64_t kDtNs = 100'000'000;  // knot spacing 0.1 s, in basalt's nanoseconds

// The shared inputs: control points as unit quaternions (x, y, z, w) and query times in ns from
// the first knot, inside the valid interval of a degree-K spline.
struct Inputs {
  std::vector<Eigen::Vector4d> ctrl;
  std::array<std::int64_t, kSamples> t_ns;
  std::array<Eigen::Vector3d, kSamples> tangents;  // exp inputs
};
const Inputs& inputs(int K);

// What one evaluation gives, in liekit's conventions, for the check.
struct Outputs {
  Eigen::Matrix3d value;  // the rotation matrix
  Eigen::Vector3d vel, acc;
  std::vector<Eigen::Matrix3d> J_value, J_vel, J_acc;
};

void register_liekit();
void register_basalt();
Outputs liekit_outputs(int K, bool cached, bool s3, int sample);
Outputs basalt_outputs(int K, int sample);

}  // namespace spline_peers
