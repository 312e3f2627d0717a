// Landmark factors for optim::Problem with analytic right Jacobians.
//
// Rectified stereo landmark (reference notes 18.2.3).  Variables: P in SE3 the pose of the left
// camera (world from camera) and l in R3 the landmark in the world.  Known: the pinhole
// intrinsics fx, fy, cx, cy shared by both cameras and the baseline b.  The point in the left
// camera frame is p = (X, Y, Z) = P^-1 l (camera z forward, x right, y down, as in OpenCV).
//
//   Baseline sign: the right camera is the left one translated by +b along the left camera's
//   x axis (P_rl = translation (-b, 0, 0): the point in the right frame is (X - b, Y, Z)), so
//   b > 0 and the disparity u_l - u_r = fx b / Z is positive in front of the cameras.
//
//   h(P, l) = (u_l, u_r, v) = (fx X/Z + cx,  fx (X - b)/Z + cx,  fy Y/Z + cy)
//   r       = L (h(P, l) - z),   L the square-root information (L^T L = Sigma^-1, (17.8))
//
// With dh/dp = [fx/Z 0 -fx X/Z^2; fx/Z 0 -fx (X - b)/Z^2; 0 fy/Z -fy Y/Z^2] and the right
// perturbations P exp(delta), delta = [v; w], and l + e:
//   p(delta) = exp(-delta) P^-1 l = p - v + hat(p) w + O(delta^2)  =>  dp/ddelta = [-I  hat(p)]
//   p(e) = R^T (l + e - t)                                          =>  dp/de = R^T
// so J_P = L dh/dp [-I  hat(p)] and J_l = L dh/dp R^T.
//
// Behind the camera: when Z <= camera.min_depth the projection is undefined and the functor
// returns false; optim's solvers then reject the trial step (its evaluation at the initial
// guess fails the solve), so start with every landmark in front of its cameras (triangulate).
//
// triangulate(camera, P, z) inverts h: Z = fx b / (u_l - u_r), X = (u_l - cx) Z / fx,
// Y = (v - cy) Z / fy, l = P p; std::nullopt when the disparity is not positive.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "../detail/checks.hpp"
#include "../optim/problem.hpp"
#include "../rn.hpp"
#include "../se3.hpp"

namespace liekit::posegraph {

struct StereoCamera {
  double fx = 1.0, fy = 1.0;  // focal lengths, pixels
  double cx = 0.0, cy = 0.0;  // principal point, pixels
  double baseline = 1.0;      // b > 0: the right camera at +b along the left camera's x axis
  double min_depth = 1e-6;    // points with Z <= min_depth are behind the camera

  // Throws std::invalid_argument unless fx, fy, baseline > 0, min_depth >= 0, all finite.
  void validate() const {
    const bool ok = fx > 0 && fy > 0 && baseline > 0 && min_depth >= 0 &&
                    Eigen::Vector4d(fx, fy, baseline, min_depth).allFinite() &&
                    Eigen::Vector2d(cx, cy).allFinite();
    liekit::detail::require(
        ok, "posegraph::StereoCamera",
        "need finite values with fx, fy, baseline > 0 and min_depth >= 0, got fx = ", fx,
        ", fy = ", fy, ", cx = ", cx, ", cy = ", cy, ", baseline = ", baseline,
        ", min_depth = ", min_depth);
  }
};

// h(P, l) of the top of the file, with the optional right Jacobians (unscaled by L); false when
// the point is behind the camera (h and the Jacobians are then left unchanged).
inline bool stereo_project(const StereoCamera& camera, const SE3d& P, const Eigen::Vector3d& l,
                           Eigen::Vector3d& h, Eigen::Matrix<double, 3, 6>* J_P = nullptr,
                           Eigen::Matrix3d* J_l = nullptr) {
  const Eigen::Matrix3d Rt = P.rotation_matrix().transpose();
  const Eigen::Vector3d p = Rt * (l - P.translation());
  const double X = p(0), Y = p(1), Z = p(2);
  if (!(Z > camera.min_depth)) return false;
  const double iz = 1.0 / Z, b = camera.baseline;
  h << camera.fx * X * iz + camera.cx, camera.fx * (X - b) * iz + camera.cx,
      camera.fy * Y * iz + camera.cy;
  if (J_P || J_l) {
    Eigen::Matrix3d dh_dp;
    dh_dp << camera.fx * iz, 0.0, -camera.fx * X * iz * iz,   //
        camera.fx * iz, 0.0, -camera.fx * (X - b) * iz * iz,  //
        0.0, camera.fy * iz, -camera.fy * Y * iz * iz;
    if (J_P) {
      J_P->leftCols<3>() = -dh_dp;
      J_P->rightCols<3>() = dh_dp * liekit::detail::skew(p);
    }
    if (J_l) *J_l = dh_dp * Rt;
  }
  return true;
}

// The stereo landmark residual r = L (h(P, l) - z) as an analytic functor for
// optim::Problem::add_analytic_residual<3>(StereoLandmark(...), pose, landmark).
struct StereoLandmark {
  using Residual = Eigen::Matrix<double, 3, 1>;

  StereoLandmark(const StereoCamera& camera_, const Eigen::Vector3d& measurement_,
                 const Eigen::Matrix3d& L = Eigen::Matrix3d::Identity())
      : camera(camera_), measurement(measurement_), sqrt_information(L) {
    camera.validate();
  }

  bool operator()(const SE3d& P, const R3d& l, Residual& r, Eigen::Matrix<double, 3, 6>* J_P,
                  Eigen::Matrix<double, 3, 3>* J_l) const {
    Eigen::Vector3d h;
    if (!stereo_project(camera, P, l.vector(), h, J_P, J_l)) return false;
    r = sqrt_information * (h - measurement);
    if (J_P) *J_P = sqrt_information * *J_P;
    if (J_l) *J_l = sqrt_information * *J_l;
    return true;
  }

  StereoCamera camera;
  Eigen::Vector3d measurement;  // (u_l, u_r, v)
  Eigen::Matrix3d sqrt_information;
};

// problem.add_analytic_residual<3>(StereoLandmark(camera, z, L), P, l), spelled shorter.
inline int add_stereo_landmark(optim::Problem& problem, optim::Var<SE3d> P, optim::Var<R3d> l,
                               const StereoCamera& camera, const Eigen::Vector3d& z,
                               const Eigen::Matrix3d& L = Eigen::Matrix3d::Identity()) {
  return problem.add_analytic_residual<3>(StereoLandmark(camera, z, L), P, l);
}

// The world point seen at z = (u_l, u_r, v) by the stereo camera at P (the inverse of h);
// std::nullopt when the disparity u_l - u_r is not positive or the depth is <= min_depth.
inline std::optional<Eigen::Vector3d> triangulate(const StereoCamera& camera, const SE3d& P,
                                                  const Eigen::Vector3d& z) {
  camera.validate();
  const double disparity = z(0) - z(1);
  if (!(disparity > 0)) return std::nullopt;
  const double Z = camera.fx * camera.baseline / disparity;
  if (!(Z > camera.min_depth) || !std::isfinite(Z)) return std::nullopt;
  const Eigen::Vector3d p((z(0) - camera.cx) * Z / camera.fx, (z(2) - camera.cy) * Z / camera.fy,
                          Z);
  return P.act(p);
}

}  // namespace liekit::posegraph
