// The control models of control/models.hpp: analytic Jacobians against central differences on
// the manifold, and each right-hand side against what its physics says.
#include <gtest/gtest.h>

#include <liekit/control/models.hpp>
#include <liekit/numerical_diff.hpp>
#include <liekit/ode.hpp>
#include <random>

namespace test_control_models {

using namespace liekit;
using namespace liekit::control;

// Central differences of step 1e-6 on smooth right-hand sides of unit scale: about 1e-9 of
// truncation and rounding; 1e-7 leaves room for the 1/J factors of the quadrotor (J ~ 0.01).
constexpr double kJacTol = 1e-7;

template <class Model>
void check_jacobians(const Model& f, const typename Model::Group& x,
                     const typename Model::Input& u) {
  using G = typename Model::Group;
  using U = typename Model::Input;
  typename G::Jacobian J_x;
  Eigen::Matrix<double, G::Dof, Model::NU> J_u;
  const typename G::Tangent d = f(0.0, x, u, &J_x, &J_u);
  EXPECT_TRUE(d.isApprox(f(0.0, x, u)));
  const auto N_x = numerical_jacobian([&](const G& y) { return f(0.0, y, u); }, x);
  const auto N_u = numerical_jacobian([&](const U& v) { return f(0.0, x, v); }, u);
  EXPECT_LT((J_x - N_x).norm(), kJacTol * (1 + N_x.norm())) << "J_x\n" << J_x << "\n\n" << N_x;
  EXPECT_LT((J_u - N_u).norm(), kJacTol * (1 + N_u.norm())) << "J_u\n" << J_u << "\n\n" << N_u;
}

TEST(ControlModels, JacobiansMatchCentralDifferences) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    RigidBody body;
    body.inertia << 0.5, 0.02, -0.01, 0.02, 0.8, 0.03, -0.01, 0.03, 1.1;
    check_jacobians(body, RigidBody::Group::Random(rng), Eigen::Vector3d::Random());
    check_jacobians(Unicycle{}, SE2d::Random(rng), Eigen::Vector2d::Random());
    check_jacobians(Car{2.5}, SE2d::Random(rng), Eigen::Vector2d::Random());
    Quadrotor quad;
    check_jacobians(quad, Quadrotor::Group::Random(rng),
                    Eigen::Vector4d(quad.hover() + 0.3 * Eigen::Vector4d::Random()));
    check_jacobians(SecondOrder<SE3d>{}, SecondOrder<SE3d>::Group::Random(rng),
                    Eigen::Matrix<double, 6, 1>::Random());
  }
}

// Torque-free rigid body: the energy w.J w / 2 and the world angular momentum R J w are constant;
// RK4 at h = 1e-3 over 5 s keeps them to ~1e-11 (error h^4 per unit time); asserted at 1e-8.
TEST(ControlModels, TorqueFreeBodyConservesEnergyAndMomentum) {
  RigidBody body;
  body.inertia = Eigen::Vector3d(0.5, 0.8, 1.1).asDiagonal();
  const auto x0 = RigidBody::Group::from_parts(SO3d::Identity(),
                                               R3d::from_vector(Eigen::Vector3d(0.3, 2.0, -0.4)));
  auto energy = [&](const RigidBody::Group& x) {
    const Eigen::Vector3d w = x.get<1>().coeffs();
    return 0.5 * w.dot(body.inertia * w);
  };
  auto momentum = [&](const RigidBody::Group& x) -> Eigen::Vector3d {
    return x.get<0>().act(Eigen::Vector3d(body.inertia * x.get<1>().coeffs()));
  };
  const auto f = [&](double t, const auto& x) { return body(t, x, Eigen::Vector3d::Zero()); };
  const auto x1 = ode::integrate<ode::RKMK4>(f, 0.0, x0, 5.0, 5000);
  EXPECT_NEAR(energy(x1), energy(x0), 1e-8);
  EXPECT_LT((momentum(x1) - momentum(x0)).norm(), 1e-8);
}

// Hover input holds the quadrotor still; a pure thrust excess accelerates it along body z.
TEST(ControlModels, QuadrotorHoverAndThrust) {
  Quadrotor quad;
  const SE3d pose =
      SE3d::exp((Eigen::Matrix<double, 6, 1>() << 1, 2, 3, 0.2, -0.4, 0.7).finished());
  const auto x = Quadrotor::Group::from_parts(pose, R3d::Identity(), R3d::Identity());
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  const auto d_hover = quad(0.0, x, quad.hover());
  // still only when level: the thrust of a tilted vehicle is R e3 m g
  EXPECT_LT((d_hover.segment<3>(6) - quad.gravity * (pose.rotation_matrix() * e3 - e3)).norm(),
            1e-14);
  const auto level = Quadrotor::Group::Identity();
  EXPECT_LT(quad(0.0, level, quad.hover()).norm(), 1e-14);
  const Eigen::Vector4d up(quad.mass * (quad.gravity + 2.0), 0, 0, 0);
  EXPECT_LT((quad(0.0, level, up).segment<3>(6) - 2.0 * e3).norm(), 1e-14);
}

// The car turns on a circle of radius L / tan(delta).
TEST(ControlModels, CarTurnsOnItsCircle) {
  const Car car{2.0};
  const double delta = 0.3, v = 1.5, radius = car.wheelbase / std::tan(delta);
  const auto f = [&](double t, const auto& x) { return car(t, x, Eigen::Vector2d(v, delta)); };
  const double period = 2 * M_PI * radius / v;
  const SE2d x = ode::integrate<ode::RKMK4>(f, 0.0, SE2d::Identity(), period / 4, 200);
  // a quarter turn to the left from the origin heading +x: at (r, r), heading +y
  EXPECT_NEAR(x.translation()(0), radius, 1e-9);
  EXPECT_NEAR(x.translation()(1), radius, 1e-9);
  EXPECT_NEAR(x.log()(2), M_PI / 2, 1e-9);
}

}  // namespace test_control_models
