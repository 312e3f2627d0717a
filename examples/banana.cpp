// The banana distribution (Long, Wolfe, Mashner, Chirikjian, "The Banana Distribution is
// Gaussian: A Localization Study with Exponential Coordinates", RSS 2012).
//
// A unicycle on SE2 drives at v = 1 m/s with a nominal turn rate of 0.1 rad/s for 10 s; white
// noise on its speed and, mostly, on its turn rate makes the end position spread along an arc.
// The pose is propagated as a Gaussian in exponential coordinates (liekit's right convention,
// x = mean exp(eps)) with liekit::estimation::propagate, one step x -> x exp(h (v, 0, w)) at a
// time, and compared with Monte Carlo:
//   * the first-order Cartesian ellipse of the position (from the Jacobian of x . 0) misses the
//     curved tails;
//   * the same Gaussian, mapped through mean (+) (.) and marginalized over the heading, is the
//     banana: its 86.5 % contour (the 2-sigma level of a 2D Gaussian) holds ~86.5 % of the
//     samples.
//
// Usage: banana [output.csv]   (default ./banana.csv).  The CSV is long-format, columns
// kind,x,y,value:  kind 0 Monte Carlo end positions, 1 the first-order ellipse (2 sigma),
// 2 the mean path, 3 the banana's density grid (value = density of the position, row-major,
// y fastest), 4 its dimensions (x = nx, y = ny), 5 the contour level (value).  scripts/plot.py
// draws it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "liekit/estimation/gaussian.hpp"
#include "liekit/liekit.hpp"

namespace {

using liekit::SE2d;
using liekit::estimation::Gaussian;

constexpr double kSpeed = 1.0, kTurnRate = 0.1;          // m/s, rad/s
constexpr double kSigmaSpeed = 0.05, kSigmaTurn = 0.15;  // white-noise densities, per sqrt(s)
constexpr double kDuration = 10.0;
constexpr int kSteps = 200;
constexpr int kSamples = 10000;
constexpr double kLevel = 0.8647;  // 1 - exp(-2): mass inside Mahalanobis 2 of a 2D Gaussian

// The pose Gaussian after kSteps steps x -> x exp(a + n_k), to first order in exponential
// coordinates: n_k, of covariance h diag(s_v^2, 0, s_w^2), enters as dr_exp(a) n_k.  Also
// returns the mean's path.
Gaussian<SE2d> propagate_pose(const Eigen::Vector3d& a, double h,
                              std::vector<Eigen::Vector2d>& mean_path) {
  Eigen::Matrix3d J_a;
  SE2d::exp(a, &J_a);
  const Eigen::Matrix3d Q =
      J_a *
      Eigen::Vector3d(h * kSigmaSpeed * kSigmaSpeed, 0, h * kSigmaTurn * kSigmaTurn).asDiagonal() *
      J_a.transpose();
  Gaussian<SE2d> x(SE2d::Identity(), Eigen::Matrix3d::Zero());
  mean_path.assign(1, x.mean().translation());
  for (int k = 0; k < kSteps; ++k) {
    x = liekit::estimation::propagate(
        x, [&](const SE2d& s, SE2d::Jacobian* J) { return s.rplus(a, J); }, Q);
    mean_path.push_back(x.mean().translation());
  }
  return x;
}

// Monte Carlo of the same discrete model: the end poses of kSamples runs.
std::vector<SE2d> monte_carlo(const Eigen::Vector3d& a, double h) {
  std::mt19937_64 urbg(20120709);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<SE2d> ends;
  ends.reserve(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    SE2d s = SE2d::Identity();
    for (int k = 0; k < kSteps; ++k) {
      const Eigen::Vector3d n(std::sqrt(h) * kSigmaSpeed * normal(urbg), 0,
                              std::sqrt(h) * kSigmaTurn * normal(urbg));
      s += Eigen::Vector3d(a + n);
    }
    ends.push_back(s);
  }
  return ends;
}

// The 2-sigma ellipse of a position Gaussian (mean m, covariance P).
std::vector<Eigen::Vector2d> ellipse_of(const Eigen::Vector2d& m, const Eigen::Matrix2d& P) {
  const Eigen::Matrix2d L = P.llt().matrixL();
  std::vector<Eigen::Vector2d> ellipse;
  for (int i = 0; i <= 120; ++i) {
    const double t = 2 * std::numbers::pi * i / 120;
    ellipse.push_back(m + 2 * L * Eigen::Vector2d(std::cos(t), std::sin(t)));
  }
  return ellipse;
}

// A grid of nx x ny positions over [x0, x1] x [y0, y1] and a value at each (row-major, y fastest).
struct Grid {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  int nx = 100, ny = 100;
  std::vector<double> value;
  double x(int i) const { return x0 + (x1 - x0) * i / (nx - 1); }
  double y(int j) const { return y0 + (y1 - y0) * j / (ny - 1); }
  // The value at the grid point nearest to p.
  double at(const Eigen::Vector2d& p) const {
    const int i = int(std::lround((p.x() - x0) / (x1 - x0) * (nx - 1)));
    const int j = int(std::lround((p.y() - y0) / (y1 - y0) * (ny - 1)));
    return value[i * ny + j];
  }
};

// The bounding box of the samples with a 10 % margin.
Grid grid_around(const std::vector<SE2d>& ends) {
  Grid g;
  for (const SE2d& s : ends) {
    g.x0 = std::min(g.x0, s.translation().x()), g.x1 = std::max(g.x1, s.translation().x());
    g.y0 = std::min(g.y0, s.translation().y()), g.y1 = std::max(g.y1, s.translation().y());
  }
  const double mx = 0.1 * (g.x1 - g.x0), my = 0.1 * (g.y1 - g.y0);
  g.x0 -= mx, g.x1 += mx, g.y0 -= my, g.y1 += my;
  return g;
}

// The banana: the density of the position under x = mean exp(eps), eps ~ N(0, cov), i.e.
// N(eps; 0, cov) / |det dr_exp(eps)| in (x, y, theta) (Haar measure dx dy dtheta of SE2),
// integrated over theta (nt points over +-5 sigma) on the grid.
void banana_density(const Gaussian<SE2d>& x, Grid& g) {
  const int nt = 60;
  const double heading = x.mean().angle(), sigma_t = std::sqrt(x.cov()(2, 2));
  const Eigen::Matrix3d Cinv = x.cov().inverse();
  g.value.assign(g.nx * g.ny, 0.0);
  for (int i = 0; i < g.nx; ++i) {
    for (int j = 0; j < g.ny; ++j) {
      double sum = 0;
      for (int k = 0; k < nt; ++k) {
        const double th = heading + sigma_t * (-5 + 10.0 * k / (nt - 1));
        const Eigen::Vector3d eps = SE2d::from_xy_theta(g.x(i), g.y(j), th) - x.mean();
        sum += std::exp(-0.5 * eps.dot(Cinv * eps)) / std::abs(SE2d::dr_exp(eps).determinant());
      }
      g.value[i * g.ny + j] = sum;
    }
  }
}

// The level whose super-level set holds kLevel of the grid's mass.
double contour_level(const std::vector<double>& density) {
  std::vector<double> sorted = density;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  double total = 0, level = 0;
  for (double d : sorted) total += d;
  for (double acc = 0; double d : sorted) {
    acc += d;
    level = d;
    if (acc >= kLevel * total) break;
  }
  return level;
}

bool write_csv(const std::string& path, const std::vector<SE2d>& ends,
               const std::vector<Eigen::Vector2d>& ellipse,
               const std::vector<Eigen::Vector2d>& mean_path, const Grid& g, double level) {
  std::ofstream csv(path);
  if (!csv) return false;
  csv << "kind,x,y,value\n";
  for (std::size_t i = 0; i < ends.size(); i += 4)  // 2500 points are enough for a picture
    csv << 0 << ',' << ends[i].translation().x() << ',' << ends[i].translation().y() << ",0\n";
  for (const auto& e : ellipse) csv << 1 << ',' << e.x() << ',' << e.y() << ",0\n";
  for (const auto& m : mean_path) csv << 2 << ',' << m.x() << ',' << m.y() << ",0\n";
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      csv << 3 << ',' << g.x(i) << ',' << g.y(j) << ',' << g.value[i * g.ny + j] << '\n';
  csv << 4 << ',' << g.nx << ',' << g.ny << ",0\n";
  csv << 5 << ",0,0," << level << '\n';
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "banana.csv";
  const double h = kDuration / kSteps;
  const Eigen::Vector3d a(h * kSpeed, 0, h * kTurnRate);

  std::vector<Eigen::Vector2d> mean_path;
  const Gaussian<SE2d> x = propagate_pose(a, h, mean_path);
  const std::vector<SE2d> ends = monte_carlo(a, h);

  // The first-order Cartesian position Gaussian (from the Jacobian of x . 0) and the banana.
  const auto p = x.act(Eigen::Vector2d::Zero());
  const Eigen::Matrix2d Pinv = p.cov().inverse();
  const std::vector<Eigen::Vector2d> ellipse = ellipse_of(p.mean().coeffs(), p.cov());
  Grid grid = grid_around(ends);
  banana_density(x, grid);
  const double level = contour_level(grid.value);

  // How many samples each region holds.
  int in_ellipse = 0, in_banana = 0;
  for (const SE2d& s : ends) {
    const Eigen::Vector2d e = s.translation() - p.mean().coeffs();
    in_ellipse += e.dot(Pinv * e) <= 4;
    in_banana += grid.at(s.translation()) >= level;
  }
  if (!write_csv(path, ends, ellipse, mean_path, grid, level)) {
    std::cerr << "banana: cannot write " << path << "\n";
    return 1;
  }

  const double heading = x.mean().angle(), sigma_t = std::sqrt(x.cov()(2, 2));
  std::printf("end pose mean (%.3f, %.3f, %.3f rad), heading sd %.3f rad\n",
              x.mean().translation().x(), x.mean().translation().y(), heading, sigma_t);
  std::printf("Monte Carlo end positions inside the 86.5%% region of\n");
  std::printf("  the first-order Cartesian ellipse: %.1f %%\n", 100.0 * in_ellipse / kSamples);
  std::printf("  the exponential-coordinates Gaussian (banana): %.1f %%\n",
              100.0 * in_banana / kSamples);
  std::printf("wrote %s\n", path.c_str());
  return 0;
}
