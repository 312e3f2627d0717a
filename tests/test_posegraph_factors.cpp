// The rectified stereo landmark factor (posegraph/factors.hpp): the projection against a hand
// computation, the analytic right Jacobians against numerical ones, triangulation as the inverse
// of the projection, points behind the camera, and a small bundle adjustment solved by the
// sparse LM to a noise-consistent accuracy.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/factors.hpp"
#include "test_throws.hpp"

namespace test_posegraph_factors {

using liekit_test::ThrowsNaming;

using liekit::R3d;
using liekit::SE3d;
using liekit::SO3d;
namespace optim = liekit::optim;
namespace pg = liekit::posegraph;

pg::StereoCamera camera() {
  pg::StereoCamera c;
  c.fx = 520.0;
  c.fy = 510.0;
  c.cx = 320.0;
  c.cy = 240.0;
  c.baseline = 0.12;
  return c;
}

// A random pose and a world point in front of it (camera depth in [2, 10], inside the image).
struct Scene {
  SE3d P;
  Eigen::Vector3d l;
};
Scene random_scene(std::mt19937_64& urbg) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(2.0, 10.0);
  SE3d P = SE3d::Random(urbg);
  P.translation() *= 5.0;
  const double Z = depth(urbg);
  const Eigen::Vector3d p(0.5 * Z * u(urbg), 0.4 * Z * u(urbg), Z);
  return {P, P.act(p)};
}

// Independently of the header: the point in the left and right camera frames through 4x4
// matrices (right camera = left camera translated by +b along its x axis), then x/z, y/z.
Eigen::Vector3d hand_projection(const pg::StereoCamera& c, const SE3d& P,
                                const Eigen::Vector3d& l) {
  Eigen::Matrix4d right_from_left = Eigen::Matrix4d::Identity();
  right_from_left(0, 3) = -c.baseline;
  const Eigen::Vector4d pl = P.matrix().inverse() * l.homogeneous();
  const Eigen::Vector4d pr = right_from_left * pl;
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  const Eigen::Vector3d xl = K * pl.head<3>(), xr = K * pr.head<3>();
  return {xl(0) / xl(2), xr(0) / xr(2), xl(1) / xl(2)};
}

// The projection of a hand-placed point: p = (1, -0.5, 4) in front of the identity camera gives
// u_l = 520 / 4 + 320 = 450, u_r = 520 (1 - 0.12) / 4 + 320 = 434.4, v = -510 / 8 + 240 = 176.25.
TEST(StereoLandmark, ProjectsAPointByHand) {
  Eigen::Vector3d h;
  ASSERT_TRUE(pg::stereo_project(camera(), SE3d::Identity(), Eigen::Vector3d(1, -0.5, 4), h));
  EXPECT_NEAR(h(0), 450.0, 1e-12);
  EXPECT_NEAR(h(1), 434.4, 1e-12);
  EXPECT_NEAR(h(2), 176.25, 1e-12);
}

// Random poses and points: h agrees with the matrix computation to 1e-9 pixels (|h| ~ 1e3 and
// the 4x4 inverse loses a few digits); the residual is L (h - z).
TEST(StereoLandmark, MatchesHandProjection) {
  std::mt19937_64 urbg(11);
  const pg::StereoCamera c = camera();
  for (int trial = 0; trial < 200; ++trial) {
    const Scene s = random_scene(urbg);
    const Eigen::Vector3d expected = hand_projection(c, s.P, s.l);
    Eigen::Vector3d h;
    ASSERT_TRUE(pg::stereo_project(c, s.P, s.l, h));
    ASSERT_LE((h - expected).norm(), 1e-9) << h.transpose() << " vs " << expected.transpose();
    // disparity convention: u_l - u_r = fx b / Z > 0
    ASSERT_GT(h(0) - h(1), 0.0);

    const Eigen::Vector3d z(300.0, 290.0, 200.0);
    Eigen::Matrix3d L;
    L << 2.0, 0.1, 0.0, 0.0, 1.5, 0.2, 0.0, 0.0, 0.5;
    const pg::StereoLandmark factor(c, z, L);
    pg::StereoLandmark::Residual r;
    ASSERT_TRUE(factor(s.P, R3d::from_vector(s.l), r, nullptr, nullptr));
    ASSERT_LE((r - L * (expected - z)).norm(), 1e-8);
  }
}

// The analytic right Jacobians against numerical_jacobian (Richardson-extrapolated central
// differences, error ~eps^(4/5) relative to the size of the derivatives ~ fx / Z ~ 1e2): agree
// to 1e-7 relative to the largest entry.
TEST(StereoLandmark, JacobiansMatchNumerical) {
  std::mt19937_64 urbg(12);
  const pg::StereoCamera c = camera();
  Eigen::Matrix3d L;
  L << 1.0, 0.3, 0.0, 0.0, 2.0, 0.0, -0.2, 0.0, 0.7;
  for (int trial = 0; trial < 200; ++trial) {
    const Scene s = random_scene(urbg);
    const pg::StereoLandmark factor(c, hand_projection(c, s.P, s.l) + Eigen::Vector3d(1, -2, 3), L);
    const R3d l = R3d::from_vector(s.l);
    pg::StereoLandmark::Residual r;
    Eigen::Matrix<double, 3, 6> J_P;
    Eigen::Matrix3d J_l;
    ASSERT_TRUE(factor(s.P, l, r, &J_P, &J_l));
    const auto residual = [&](const SE3d& P, const R3d& x) {
      pg::StereoLandmark::Residual out;
      EXPECT_TRUE(factor(P, x, out, nullptr, nullptr));
      return out;
    };
    const Eigen::Matrix<double, 3, 6> N_P =
        liekit::numerical_jacobian([&](const SE3d& P) { return residual(P, l); }, s.P);
    const Eigen::Matrix3d N_l =
        liekit::numerical_jacobian([&](const R3d& x) { return residual(s.P, x); }, l);
    ASSERT_LE((J_P - N_P).cwiseAbs().maxCoeff(), 1e-7 * N_P.cwiseAbs().maxCoeff())
        << J_P << "\n vs \n"
        << N_P;
    ASSERT_LE((J_l - N_l).cwiseAbs().maxCoeff(), 1e-7 * N_l.cwiseAbs().maxCoeff())
        << J_l << "\n vs \n"
        << N_l;
  }
}

// triangulate inverts h: the depth comes from the disparity, the point is back to 1e-9 relative
// to its distance from the camera (the inversion loses a factor of ~Z / b in the depth).
TEST(StereoLandmark, TriangulateInvertsProjection) {
  std::mt19937_64 urbg(13);
  const pg::StereoCamera c = camera();
  for (int trial = 0; trial < 200; ++trial) {
    const Scene s = random_scene(urbg);
    Eigen::Vector3d h;
    ASSERT_TRUE(pg::stereo_project(c, s.P, s.l, h));
    const auto l = pg::triangulate(c, s.P, h);
    ASSERT_TRUE(l.has_value());
    const double range = (s.l - s.P.translation()).norm();
    ASSERT_LE((*l - s.l).norm(), 1e-9 * range) << l->transpose() << " vs " << s.l.transpose();
  }
  // no positive disparity: no point
  EXPECT_FALSE(pg::triangulate(c, SE3d::Identity(), Eigen::Vector3d(300, 300, 200)).has_value());
  EXPECT_FALSE(pg::triangulate(c, SE3d::Identity(), Eigen::Vector3d(300, 310, 200)).has_value());
}

// Z <= min_depth: the functor returns false (the solver rejects the step) and writes nothing.
TEST(StereoLandmark, BehindTheCameraFails) {
  const pg::StereoCamera c = camera();
  const pg::StereoLandmark factor(c, Eigen::Vector3d(320, 310, 240));
  pg::StereoLandmark::Residual r = pg::StereoLandmark::Residual::Constant(7.0);
  Eigen::Matrix<double, 3, 6> J_P = Eigen::Matrix<double, 3, 6>::Constant(7.0);
  Eigen::Matrix3d J_l = Eigen::Matrix3d::Constant(7.0);
  const SE3d P = SE3d::exp((Eigen::Matrix<double, 6, 1>() << 1, 2, 3, 0.1, -0.2, 0.3).finished());
  for (const double Z : {-5.0, -1e-3, 0.0, 1e-7}) {
    const R3d l = R3d::from_vector(P.act(Eigen::Vector3d(0.2, 0.1, Z)));
    EXPECT_FALSE(factor(P, l, r, &J_P, &J_l)) << "Z = " << Z;
  }
  EXPECT_TRUE((r.array() == 7.0).all());
  EXPECT_TRUE((J_P.array() == 7.0).all());
  EXPECT_TRUE((J_l.array() == 7.0).all());
  EXPECT_TRUE(factor(P, R3d::from_vector(P.act(Eigen::Vector3d(0.2, 0.1, 1e-3))), r, &J_P, &J_l));
}

TEST(StereoLandmark, BadCameraThrows) {
  pg::StereoCamera c = camera();
  c.baseline = -0.1;
  // the message names the camera and gives the values
  const auto rejects = [&](const char* what) {
    EXPECT_TRUE(
        ThrowsNaming<std::invalid_argument>([&] { pg::StereoLandmark(c, Eigen::Vector3d::Zero()); },
                                            {"posegraph::StereoCamera", what}));
  };
  rejects("baseline = -0.1");
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::triangulate(c, SE3d::Identity(), Eigen::Vector3d(1, 0, 0)); },
      {"posegraph::StereoCamera", "baseline = -0.1"}));
  c = camera();
  c.fx = 0;
  rejects("fx = 0");
  c = camera();
  c.cy = std::nan("");
  rejects("cy = nan");
}

// A small bundle adjustment: 4 stereo poses along a line looking at 50 landmarks, measurements
// with sigma = 0.5 px, the first pose fixed (the baseline fixes the scale).  Start: poses
// perturbed by ~5 cm / 0.02 rad, landmarks triangulated from the first camera.  At the optimum
// (a) 2 cost ~ chi^2(m - n), accepted within 5 standard deviations; (b) the estimation error
// e = truth (-) estimate is ~N(0, H^-1) with H = J^T J, so e^T H e ~ chi^2(n): accepted below
// n + 5 sqrt(2 n); (c) every coordinate of e is within 5 of its standard deviations
// sqrt((H^-1)_cc), and the rotations of the poses within 5 mrad (a sanity bound: 0.5 px over a
// 520 px focal length and 50 points).
TEST(StereoLandmark, BundleAdjustmentRecoversTruth) {
  std::mt19937_64 urbg(14);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(3.0, 8.0);
  const pg::StereoCamera c = camera();
  const double sigma = 0.5;
  const int num_poses = 4, num_landmarks = 50;

  std::vector<SE3d> truth_poses;
  for (int k = 0; k < num_poses; ++k) {
    Eigen::Matrix<double, 6, 1> a;
    a << 0.4 * k, 0.05 * k, 0.1 * k, 0.02 * k, -0.05 * k, 0.01 * k;
    truth_poses.push_back(SE3d::exp(a));
  }
  std::vector<Eigen::Vector3d> truth_landmarks;
  for (int i = 0; i < num_landmarks; ++i) {
    const double Z = depth(urbg);
    truth_landmarks.push_back(Eigen::Vector3d(0.6 + 0.4 * Z * u(urbg), 0.3 * Z * u(urbg), Z));
  }
  // z[k][i], noisy
  std::vector<std::vector<Eigen::Vector3d>> z(static_cast<std::size_t>(num_poses));
  for (int k = 0; k < num_poses; ++k) {
    for (int i = 0; i < num_landmarks; ++i) {
      Eigen::Vector3d h;
      ASSERT_TRUE(pg::stereo_project(c, truth_poses[static_cast<std::size_t>(k)],
                                     truth_landmarks[static_cast<std::size_t>(i)], h));
      z[static_cast<std::size_t>(k)].push_back(
          h + sigma * Eigen::Vector3d(normal(urbg), normal(urbg), normal(urbg)));
    }
  }

  std::vector<SE3d> poses;
  for (int k = 0; k < num_poses; ++k) {
    Eigen::Matrix<double, 6, 1> d;
    d << 0.05 * normal(urbg), 0.05 * normal(urbg), 0.05 * normal(urbg), 0.02 * normal(urbg),
        0.02 * normal(urbg), 0.02 * normal(urbg);
    poses.push_back(k == 0 ? truth_poses[0] : truth_poses[static_cast<std::size_t>(k)].rplus(d));
  }
  std::vector<R3d> landmarks;
  for (int i = 0; i < num_landmarks; ++i) {
    const auto l = pg::triangulate(c, poses[0], z[0][static_cast<std::size_t>(i)]);
    ASSERT_TRUE(l.has_value());
    landmarks.push_back(R3d::from_vector(*l));
  }

  optim::Problem problem;
  std::vector<optim::Var<SE3d>> pv;
  std::vector<optim::Var<R3d>> lv;
  for (SE3d& p : poses) pv.push_back(problem.add_variable(p));
  for (R3d& l : landmarks) lv.push_back(problem.add_variable(l));
  problem.set_constant(pv[0]);
  const Eigen::Matrix3d L = Eigen::Matrix3d::Identity() / sigma;
  for (int k = 0; k < num_poses; ++k) {
    for (int i = 0; i < num_landmarks; ++i) {
      pg::add_stereo_landmark(problem, pv[static_cast<std::size_t>(k)],
                              lv[static_cast<std::size_t>(i)], c,
                              z[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)], L);
    }
  }
  optim::SparseOptions options;
  options.ftol = 1e-12;
  const optim::SparseSummary summary = optim::solve_sparse(problem, options);
  ASSERT_TRUE(summary.converged()) << summary.message;

  const int n = problem.tangent_dim(), m = problem.num_residuals();
  ASSERT_EQ(n, 6 * (num_poses - 1) + 3 * num_landmarks);
  const double dof = m - n;
  EXPECT_LE(std::abs(2 * summary.final_cost - dof), 5 * std::sqrt(2 * dof))
      << "2 cost " << 2 * summary.final_cost << ", dof " << dof;

  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ASSERT_TRUE(optim::evaluate(problem, r, &J));
  Eigen::VectorXd e(n);  // in the order of addition of the free variables
  int offset = 0;
  for (int k = 1; k < num_poses; ++k) {
    const auto d =
        truth_poses[static_cast<std::size_t>(k)].rminus(poses[static_cast<std::size_t>(k)]);
    e.segment<6>(offset) = d;
    offset += 6;
    EXPECT_LT(d.tail<3>().norm(), 0.005) << "pose " << k;
  }
  for (int i = 0; i < num_landmarks; ++i) {
    e.segment<3>(offset) = truth_landmarks[static_cast<std::size_t>(i)] -
                           landmarks[static_cast<std::size_t>(i)].vector();
    offset += 3;
  }
  const Eigen::MatrixXd H = J.transpose() * J;
  const double mahalanobis = e.dot(H * e);
  const Eigen::VectorXd sd = H.inverse().diagonal().cwiseSqrt();
  for (int k = 0; k < n; ++k) EXPECT_LE(std::abs(e(k)), 5 * sd(k)) << "coordinate " << k;
  EXPECT_LE(mahalanobis, n + 5 * std::sqrt(2.0 * n)) << "n " << n;
  EXPECT_GT(mahalanobis, 0.0);
}

}  // namespace test_posegraph_factors
