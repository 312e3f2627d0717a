// A quadrotor (control/models.hpp) flies through a handful of waypoints with Lee's geometric
// controller (control/quadrotor.hpp).  The reference is the uniform cubic B-spline on R3 that
// interpolates the waypoints at its knots and starts and ends with zero velocity; its velocity,
// acceleration and jerk are the controller's feedforward.  The vehicle starts 0.64 m off the
// first waypoint, tilted 23 degrees, and hovers there for 2 s before the spline starts; it hovers
// at the last waypoint for 3 s after.  The input is held over each 1 ms step.
//
// Usage: control_quadrotor [output.csv]   (with a path, writes every 10 ms:
//   t, x, y, z (position), xd, yd, zd (reference), err (|x - x_d|), thrust (N), Mx, My, Mz
//   (body torques, N m), for scripts/plot.py)
// stdout: the position error during the flight, the thrust range, the final hover error.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <liekit/control/quadrotor.hpp>
#include <liekit/ode.hpp>
#include <liekit/spline.hpp>
#include <numbers>
#include <vector>

namespace {

using liekit::R3d;
using liekit::SO3d;
using liekit::control::QuadrotorReference;
using Vec3 = Eigen::Vector3d;
using State = liekit::control::Quadrotor::Group;

// Control points c_0 .. c_{N+1} of the uniform cubic B-spline whose value at knot k is
// waypoint k, (c_k + 4 c_{k+1} + c_{k+2}) / 6 = p_k, with zero velocity at both ends,
// (c_2 - c_0) / (2 dt) = 0 and the same at the other end.  One small dense solve.
std::vector<R3d> interpolating_control_points(const std::vector<Vec3>& p) {
  const int N = static_cast<int>(p.size()), n = N + 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, 3);
  for (int k = 0; k < N; ++k) {
    A(k, k) = 1.0 / 6;
    A(k, k + 1) = 4.0 / 6;
    A(k, k + 2) = 1.0 / 6;
    b.row(k) = p[static_cast<std::size_t>(k)].transpose();
  }
  A(N, 0) = -1;
  A(N, 2) = 1;
  A(N + 1, n - 3) = -1;
  A(N + 1, n - 1) = 1;
  const Eigen::MatrixXd c = A.partialPivLu().solve(b);
  std::vector<R3d> ctrl;
  for (int i = 0; i < n; ++i) ctrl.push_back(R3d::from_vector(Vec3(c.row(i).transpose())));
  return ctrl;
}

using Spline = liekit::spline::BSpline<3, R3d>;

// The largest distance of the spline from the waypoints at its knots (rounding, by design).
double waypoint_miss(const Spline& spline, const std::vector<Vec3>& waypoints, double dt) {
  double miss = 0;
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    miss =
        std::max(miss, (spline.eval(static_cast<double>(k) * dt).coeffs() - waypoints[k]).norm());
  }
  return miss;
}

// The reference at t: the spline with its derivatives as feedforward; before it, hover at the
// first waypoint, after it at the last.
QuadrotorReference reference_at(const Spline& spline, double t) {
  QuadrotorReference r;
  if (t < 0.0 || t > spline.t_max()) {
    r.x = spline.eval(std::clamp(t, 0.0, spline.t_max())).coeffs();
    return r;
  }
  R3d::Tangent vel, acc, jerk;
  r.x = spline.eval(t, &vel, &acc, &jerk).coeffs();
  r.v = vel;
  r.a = acc;
  r.jerk = jerk;  // a cubic has no snap inside a segment
  return r;
}

struct FlightStats {
  double max_err = 0, sum_sq = 0, f_min = 1e9, f_max = -1e9, final_err = 0;
  int n_flight = 0;  // steps while the spline runs, where max_err and sum_sq are taken
};

// Flies from x over [t0, t1] in steps of h with the input held over each step; every 10th step
// goes to out when it is not null.
FlightStats fly(const liekit::control::Quadrotor& quad, const liekit::control::LeeQuadrotor& ctrl,
                const Spline& spline, State x, double t0, double t1, double h, std::FILE* out) {
  const int steps = static_cast<int>(std::lround((t1 - t0) / h));
  FlightStats s;
  for (int k = 0; k <= steps; ++k) {
    const double t = t0 + k * h;
    const QuadrotorReference r = reference_at(spline, t);
    const Eigen::Vector4d u = ctrl.input(x, r);
    const Vec3 p = x.get<0>().translation();
    const double err = (p - r.x).norm();
    if (t >= 0.0 && t <= spline.t_max()) {
      s.max_err = std::max(s.max_err, err);
      s.sum_sq += err * err;
      ++s.n_flight;
    }
    s.f_min = std::min(s.f_min, u(0));
    s.f_max = std::max(s.f_max, u(0));
    s.final_err = err;
    if (out && k % 10 == 0) {
      std::fprintf(out, "%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6g,%.6f,%.6g,%.6g,%.6g\n", t, p.x(),
                   p.y(), p.z(), r.x.x(), r.x.y(), r.x.z(), err, u(0), u(1), u(2), u(3));
    }
    if (k == steps) break;
    x = liekit::ode::step<liekit::ode::RKMK4>(
        [&](double tau, const State& y) { return quad(tau, y, u); }, t, x, h);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<Vec3> waypoints = {{0, 0, 1},      {2, 1, 1.5},   {3, -1, 2},
                                       {1, -2.5, 1.5}, {-1.5, -1, 1}, {0, 0, 1}};
  const double dt = 2.0;  // seconds between waypoints
  const Spline spline(0.0, dt, interpolating_control_points(waypoints));
  const double t_end = spline.t_max();

  const liekit::control::Quadrotor quad;
  const Vec3 kStart(0.4, -0.3, 0.6), kTilt(0.35, -0.2, 0.5);
  const auto ctrl = liekit::control::LeeQuadrotor::for_model(quad);
  const State x0 =
      State::from_parts(liekit::SE3d::from_parts(SO3d::exp(kTilt), kStart),
                        R3d::from_vector(Vec3::Zero()), R3d::from_vector(Vec3::Zero()));

  std::FILE* out = argc > 1 ? std::fopen(argv[1], "w") : nullptr;
  if (argc > 1 && !out) {
    std::fprintf(stderr, "control_quadrotor: cannot write %s\n", argv[1]);
    return 1;
  }
  if (out) std::fprintf(out, "t,x,y,z,xd,yd,zd,err,thrust,Mx,My,Mz\n");
  const FlightStats s = fly(quad, ctrl, spline, x0, -2.0, t_end + 3.0, 1e-3, out);
  if (out) std::fclose(out);

  const Eigen::Matrix3d R0 = SO3d::exp(kTilt).rotation_matrix();
  std::printf(
      "quadrotor (m = %.1f kg) through %zu waypoints by a cubic B-spline: %.0f s of "
      "flight after 2 s of hover from %.2f m off, tilted %.0f deg (waypoints met to %.0e m)\n",
      quad.mass, waypoints.size(), t_end, (kStart - waypoints[0]).norm(),
      std::acos(std::clamp(R0(2, 2), -1.0, 1.0)) * 180 / std::numbers::pi,
      waypoint_miss(spline, waypoints, dt));
  std::printf(
      "flight: position error max %.2e m, RMS %.2e m; thrust %.2f .. %.2f N; final hover "
      "error %.1e m\n",
      s.max_err, std::sqrt(s.sum_sq / s.n_flight), s.f_min, s.f_max, s.final_err);
  if (out) std::printf("wrote %s\n", argv[1]);
  return 0;
}
