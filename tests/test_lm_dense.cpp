// liekit/optim/lm_dense.hpp: the Moré-Garbow-Hillstrom test problems (MGH 1981, "Testing
// unconstrained optimization software", ACM TOMS 7) with analytic Jacobians from their standard
// starting points (and 10x / 100x where MINPACK's lmder test reports success), the lmpar and
// qrsolv kernels against the normal equations, and the failure paths (NaN at the start, a
// residual or Jacobian that fails at trial points, rank deficiency, limits).
//
// Reference minima.  f* below is MGH's sum of squares |r|^2; the solver's cost is f / 2.  Where
// the summary table of MINPACK's lmder1 test driver (53 runs, tol = sqrt(eps)) gives the final
// L2 norm to 8 digits, f* = norm^2; otherwise f* is MGH's 6-digit value.
//
// Tolerances.  At an Ftol stop the actual and predicted relative reductions of |r|^2 are below
// ftol = 1.5e-8, so the cost is within a few ftol of the local minimum; MINPACK's own final
// norms from the three starts of one problem agree to ~1e-7 relative in the cost, and an 8-digit
// norm carries a rounding of <= 1e-7 in f.  Hence a relative tolerance of 1e-6 on the cost for
// the 8-digit references and 1e-5 for MGH's 6-digit ones.  For f* = 0 the bound is absolute,
// cost <= 1e-20 (|r| <= 1.4e-10): the zero-residual problems converge quadratically (linearly
// for Powell singular, whose J is singular at x*) and end far below it (<= 2e-29 here; MINPACK's
// final norms are <= 1e-14), while every nonzero local minimum of these problems is far above.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "liekit/optim/lm_dense.hpp"
#include "test_throws.hpp"

namespace test_lm_dense {

using liekit_test::ThrowsNaming;

using Eigen::MatrixXd;
using Eigen::VectorXd;
using liekit::optim::DenseProblem;
using liekit::optim::Options;
using liekit::optim::TerminationReason;

// r(x) and, when J is not null, dr/dx.
using Residual = std::function<void(const VectorXd& x, VectorXd& r, MatrixXd* J)>;

DenseProblem<VectorXd> euclidean_problem(int m, int n, Residual residual) {
  DenseProblem<VectorXd> problem;
  problem.num_residuals = m;
  problem.tangent_dim = n;
  problem.evaluate = [residual](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    residual(x, r, J);
    return true;
  };
  problem.plus = [](const VectorXd& x, const VectorXd& d) -> VectorXd { return x + d; };
  problem.coordinates = [](const VectorXd& x) -> VectorXd { return x; };
  return problem;
}

VectorXd vec(std::initializer_list<double> values) {
  VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double value : values) v(i++) = value;
  return v;
}

// ---------------------------------------------------------------------------------------------
// MGH problems (numbering of MGH 1981).

// (1) Rosenbrock, m = n = 2, f* = 0 at (1, 1).
void rosenbrock(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  r << 10 * (x(1) - x(0) * x(0)), 1 - x(0);
  if (J) *J << -20 * x(0), 10, -1, 0;
}

// (2) Freudenstein and Roth, m = n = 2: f* = 0 at (5, 4), and a local minimum f = 48.9842537
// at (11.4125, -0.896805), which is where LM (and MINPACK, from 1x, 10x and 100x) go from the
// standard start (0.5, -2): the test asserts that local minimum.
void freudenstein_roth(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  r << -13 + x(0) + ((5 - x(1)) * x(1) - 2) * x(1), -29 + x(0) + ((x(1) + 1) * x(1) - 14) * x(1);
  if (J) *J << 1, x(1) * (10 - 3 * x(1)) - 2, 1, x(1) * (2 + 3 * x(1)) - 14;
}

// (3) Powell badly scaled, m = n = 2, f* = 0 at (1.098e-5, 9.106).
void powell_badly_scaled(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  r << 1e4 * x(0) * x(1) - 1, std::exp(-x(0)) + std::exp(-x(1)) - 1.0001;
  if (J) *J << 1e4 * x(1), 1e4 * x(0), -std::exp(-x(0)), -std::exp(-x(1));
}

// (4) Brown badly scaled, m = 3, n = 2, f* = 0 at (1e6, 2e-6).
void brown_badly_scaled(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  r << x(0) - 1e6, x(1) - 2e-6, x(0) * x(1) - 2;
  if (J) *J << 1, 0, 0, 1, x(1), x(0);
}

// (5) Beale, m = 3, n = 2, f* = 0 at (3, 0.5).
void beale(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const std::array<double, 3> y = {1.5, 2.25, 2.625};
  for (int i = 0; i < 3; ++i) {
    const double p = std::pow(x(1), i + 1);
    r(i) = y[i] - x(0) * (1 - p);
    if (J) {
      (*J)(i, 0) = -(1 - p);
      (*J)(i, 1) = x(0) * (i + 1) * std::pow(x(1), i);
    }
  }
}

// (6) Jennrich and Sampson, m = 10, n = 2, f* = 124.362 at x1 = x2 = 0.2578.
void jennrich_sampson(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  for (int i = 0; i < 10; ++i) {
    const double t = i + 1;
    r(i) = 2 + 2 * t - (std::exp(t * x(0)) + std::exp(t * x(1)));
    if (J) {
      (*J)(i, 0) = -t * std::exp(t * x(0));
      (*J)(i, 1) = -t * std::exp(t * x(1));
    }
  }
}

// (7) Helical valley, m = n = 3, f* = 0 at (1, 0, 0).
void helical_valley(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const double two_pi = 2 * std::numbers::pi;
  double theta = std::copysign(0.25, x(1));
  if (x(0) > 0) theta = std::atan(x(1) / x(0)) / two_pi;
  if (x(0) < 0) theta = std::atan(x(1) / x(0)) / two_pi + 0.5;
  const double rho2 = x(0) * x(0) + x(1) * x(1), rho = std::sqrt(rho2);
  r << 10 * (x(2) - 10 * theta), 10 * (rho - 1), x(2);
  if (J) {
    *J << 100 * x(1) / (two_pi * rho2), -100 * x(0) / (two_pi * rho2), 10,  //
        10 * x(0) / rho, 10 * x(1) / rho, 0,                                //
        0, 0, 1;
  }
}

// (8) Bard, m = 15, n = 3, f* = 8.21487e-3 (another local minimum 17.4286 at x2, x3 -> -inf,
// where MINPACK goes from 10x and 100x: only the standard start is tested).
void bard(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const std::array<double, 15> y = {0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39,
                                    0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39};
  for (int i = 0; i < 15; ++i) {
    const double u = i + 1, v = 15 - i, w = std::min(u, v);
    const double den = v * x(1) + w * x(2);
    r(i) = y[i] - (x(0) + u / den);
    if (J) {
      (*J)(i, 0) = -1;
      (*J)(i, 1) = u * v / (den * den);
      (*J)(i, 2) = u * w / (den * den);
    }
  }
}

// (9) Gaussian, m = 15, n = 3, f* = 1.12793e-8.
void gaussian(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const std::array<double, 15> y = {0.0009, 0.0044, 0.0175, 0.0540, 0.1295, 0.2420, 0.3521, 0.3989,
                                    0.3521, 0.2420, 0.1295, 0.0540, 0.0175, 0.0044, 0.0009};
  for (int i = 0; i < 15; ++i) {
    const double t = (8.0 - (i + 1)) / 2, d = t - x(2);
    const double e = std::exp(-x(1) * d * d / 2);
    r(i) = x(0) * e - y[i];
    if (J) {
      (*J)(i, 0) = e;
      (*J)(i, 1) = -x(0) * e * d * d / 2;
      (*J)(i, 2) = x(0) * e * x(1) * d;
    }
  }
}

// (10) Meyer, m = 16, n = 3, f* = 87.9458 (MINPACK runs out of maxfev from 10x: standard start
// only).
void meyer(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const std::array<double, 16> y = {34780, 28610, 23650, 19630, 16370, 13720, 11540, 9744,
                                    8261,  7030,  6005,  5147,  4427,  3820,  3307,  2872};
  for (int i = 0; i < 16; ++i) {
    const double den = 45 + 5 * (i + 1) + x(2);
    const double e = std::exp(x(1) / den);
    r(i) = x(0) * e - y[i];
    if (J) {
      (*J)(i, 0) = e;
      (*J)(i, 1) = x(0) * e / den;
      (*J)(i, 2) = -x(0) * e * x(1) / (den * den);
    }
  }
}

// (11) Gulf research and development, n = 3, m = 99 here, f* = 0 at (50, 25, 1.5).
void gulf(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  for (int i = 0; i < 99; ++i) {
    const double t = (i + 1) / 100.0;
    const double y = 25 + std::pow(-50 * std::log(t), 2.0 / 3.0);
    const double a = std::abs(y - x(1));
    const double ap = std::pow(a, x(2));
    const double e = std::exp(-ap / x(0));
    r(i) = e - t;
    if (J) {
      (*J)(i, 0) = e * ap / (x(0) * x(0));
      (*J)(i, 1) = a == 0 ? 0 : e * x(2) * ap / a * (y > x(1) ? 1 : -1) / x(0);
      (*J)(i, 2) = a == 0 ? 0 : -e * ap * std::log(a) / x(0);
    }
  }
}

// (12) Box three-dimensional, m = 10, n = 3, f* = 0 at (1, 10, 1) and elsewhere.
void box3d(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  for (int i = 0; i < 10; ++i) {
    const double t = 0.1 * (i + 1);
    const double c = std::exp(-t) - std::exp(-10 * t);
    r(i) = std::exp(-t * x(0)) - std::exp(-t * x(1)) - x(2) * c;
    if (J) {
      (*J)(i, 0) = -t * std::exp(-t * x(0));
      (*J)(i, 1) = t * std::exp(-t * x(1));
      (*J)(i, 2) = -c;
    }
  }
}

// (13) Powell singular, m = n = 4, f* = 0 at the origin, where J is singular.  MINPACK's lmder1
// runs into maxfev = 500 from the standard start (x -> 0 so |D x| -> 0 and xtol never fires,
// with |r| = 3e-167); here the gradient underflows first (GtolTooSmall), which the test accepts.
void powell_singular(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const double s5 = std::sqrt(5.0), s10 = std::sqrt(10.0);
  const double a = x(1) - 2 * x(2), b = x(0) - x(3);
  r << x(0) + 10 * x(1), s5 * (x(2) - x(3)), a * a, s10 * b * b;
  if (J) {
    *J << 1, 10, 0, 0,        //
        0, 0, s5, -s5,        //
        0, 2 * a, -4 * a, 0,  //
        2 * s10 * b, 0, 0, -2 * s10 * b;
  }
}

// (14) Wood, m = 6, n = 4, f* = 0 at (1, 1, 1, 1).
void wood(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const double s90 = std::sqrt(90.0), s10 = std::sqrt(10.0);
  r << 10 * (x(1) - x(0) * x(0)), 1 - x(0), s90 * (x(3) - x(2) * x(2)), 1 - x(2),
      s10 * (x(1) + x(3) - 2), (x(1) - x(3)) / s10;
  if (J) {
    *J << -20 * x(0), 10, 0, 0,      //
        -1, 0, 0, 0,                 //
        0, 0, -2 * s90 * x(2), s90,  //
        0, 0, -1, 0,                 //
        0, s10, 0, s10,              //
        0, 1 / s10, 0, -1 / s10;
  }
}

// (15) Kowalik and Osborne, m = 11, n = 4, f* = 3.07505e-4 (from 10x MINPACK goes to the local
// minimum 1.02734e-3 at infinity, from 100x it runs out of maxfev: standard start only).
void kowalik_osborne(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const std::array<double, 11> y = {0.1957, 0.1947, 0.1735, 0.1600, 0.0844, 0.0627,
                                    0.0456, 0.0342, 0.0323, 0.0235, 0.0246};
  const std::array<double, 11> u = {4, 2, 1, 0.5, 0.25, 0.167, 0.125, 0.1, 0.0833, 0.0714, 0.0625};
  for (int i = 0; i < 11; ++i) {
    const double num = u[i] * (u[i] + x(1)), den = u[i] * (u[i] + x(2)) + x(3);
    r(i) = y[i] - x(0) * num / den;
    if (J) {
      (*J)(i, 0) = -num / den;
      (*J)(i, 1) = -x(0) * u[i] / den;
      (*J)(i, 2) = x(0) * num * u[i] / (den * den);
      (*J)(i, 3) = x(0) * num / (den * den);
    }
  }
}

// (16) Brown and Dennis, m = 20, n = 4, f* = 85822.2.
void brown_dennis(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  for (int i = 0; i < 20; ++i) {
    const double t = (i + 1) / 5.0;
    const double a = x(0) + t * x(1) - std::exp(t), b = x(2) + std::sin(t) * x(3) - std::cos(t);
    r(i) = a * a + b * b;
    if (J) {
      (*J)(i, 0) = 2 * a;
      (*J)(i, 1) = 2 * a * t;
      (*J)(i, 2) = 2 * b;
      (*J)(i, 3) = 2 * b * std::sin(t);
    }
  }
}

// (17) Osborne 1, m = 33, n = 5, f* = 5.46489e-5.
void osborne1(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const std::array<double, 33> y = {0.844, 0.908, 0.932, 0.936, 0.925, 0.908, 0.881, 0.850, 0.818,
                                    0.784, 0.751, 0.718, 0.685, 0.658, 0.628, 0.603, 0.580, 0.558,
                                    0.538, 0.522, 0.506, 0.490, 0.478, 0.467, 0.457, 0.448, 0.438,
                                    0.431, 0.424, 0.420, 0.414, 0.411, 0.406};
  for (int i = 0; i < 33; ++i) {
    const double t = 10.0 * i;
    const double e4 = std::exp(-t * x(3)), e5 = std::exp(-t * x(4));
    r(i) = y[i] - (x(0) + x(1) * e4 + x(2) * e5);
    if (J) {
      (*J)(i, 0) = -1;
      (*J)(i, 1) = -e4;
      (*J)(i, 2) = -e5;
      (*J)(i, 3) = t * x(1) * e4;
      (*J)(i, 4) = t * x(2) * e5;
    }
  }
}

// (18) Biggs EXP6, m = 13, n = 6: f* = 0 at (1, 10, 1, 5, 4, 3) (and its permutations), also a
// local minimum 5.65565e-3; from the standard start the solver reaches f = 0.
void biggs_exp6(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  for (int i = 0; i < 13; ++i) {
    const double t = 0.1 * (i + 1);
    const double y = std::exp(-t) - 5 * std::exp(-10 * t) + 3 * std::exp(-4 * t);
    const double e1 = std::exp(-t * x(0)), e2 = std::exp(-t * x(1)), e5 = std::exp(-t * x(4));
    r(i) = x(2) * e1 - x(3) * e2 + x(5) * e5 - y;
    if (J) {
      (*J)(i, 0) = -t * x(2) * e1;
      (*J)(i, 1) = t * x(3) * e2;
      (*J)(i, 2) = e1;
      (*J)(i, 3) = -e2;
      (*J)(i, 4) = -t * x(5) * e5;
      (*J)(i, 5) = e5;
    }
  }
}

// (19) Osborne 2, m = 65, n = 11, f* = 4.01377e-2.
void osborne2(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const std::array<double, 65> y = {
      1.366, 1.191, 1.112, 1.013, 0.991, 0.885, 0.831, 0.847, 0.786, 0.725, 0.746, 0.679, 0.608,
      0.655, 0.616, 0.606, 0.602, 0.626, 0.651, 0.724, 0.649, 0.649, 0.694, 0.644, 0.624, 0.661,
      0.612, 0.558, 0.533, 0.495, 0.500, 0.423, 0.395, 0.375, 0.372, 0.391, 0.396, 0.405, 0.428,
      0.429, 0.523, 0.562, 0.607, 0.653, 0.672, 0.708, 0.633, 0.668, 0.645, 0.632, 0.591, 0.559,
      0.597, 0.625, 0.739, 0.710, 0.729, 0.720, 0.636, 0.581, 0.428, 0.292, 0.162, 0.098, 0.054};
  for (int i = 0; i < 65; ++i) {
    const double t = i / 10.0;
    const double d2 = t - x(8), d3 = t - x(9), d4 = t - x(10);
    const double e1 = std::exp(-t * x(4)), e2 = std::exp(-d2 * d2 * x(5)),
                 e3 = std::exp(-d3 * d3 * x(6)), e4 = std::exp(-d4 * d4 * x(7));
    r(i) = y[i] - (x(0) * e1 + x(1) * e2 + x(2) * e3 + x(3) * e4);
    if (J) {
      (*J)(i, 0) = -e1;
      (*J)(i, 1) = -e2;
      (*J)(i, 2) = -e3;
      (*J)(i, 3) = -e4;
      (*J)(i, 4) = t * x(0) * e1;
      (*J)(i, 5) = x(1) * d2 * d2 * e2;
      (*J)(i, 6) = x(2) * d3 * d3 * e3;
      (*J)(i, 7) = x(3) * d4 * d4 * e4;
      (*J)(i, 8) = -2 * x(1) * x(5) * d2 * e2;
      (*J)(i, 9) = -2 * x(2) * x(6) * d3 * e3;
      (*J)(i, 10) = -2 * x(3) * x(7) * d4 * e4;
    }
  }
}

// (20) Watson, m = 31, n in {6, 9, 12}: f* = 2.28767e-3, 1.39976e-6, 4.72238e-10.
void watson(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const Eigen::Index n = x.size();
  for (int i = 0; i < 29; ++i) {
    const double t = (i + 1) / 29.0;
    double s1 = 0, s2 = 0, tp = 1;  // tp = t^(j-1) for 1-based j
    for (Eigen::Index j = 0; j < n; ++j) {
      s2 += tp * x(j);
      if (j + 1 < n) s1 += static_cast<double>(j + 1) * tp * x(j + 1);
      tp *= t;
    }
    r(i) = s1 - s2 * s2 - 1;
    if (J) {
      double tj = 1 / t;  // t^(j-2)
      for (Eigen::Index j = 0; j < n; ++j) {
        (*J)(i, j) = tj * (static_cast<double>(j) - 2 * t * s2);
        tj *= t;
      }
    }
  }
  r(29) = x(0);
  r(30) = x(1) - x(0) * x(0) - 1;
  if (J) {
    J->row(29).setZero();
    J->row(30).setZero();
    (*J)(29, 0) = 1;
    (*J)(30, 0) = -2 * x(0);
    (*J)(30, 1) = 1;
  }
}

// (27) Brown almost-linear, m = n, f* = 0 (at (a, ..., a, a^(1-n)) for the a of MGH).
void brown_almost_linear(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const Eigen::Index n = x.size();
  const double sum = x.sum();
  for (Eigen::Index i = 0; i + 1 < n; ++i) r(i) = x(i) + sum - static_cast<double>(n + 1);
  r(n - 1) = x.prod() - 1;
  if (J) {
    J->setOnes();
    J->diagonal().array() += 1;
    for (Eigen::Index j = 0; j < n; ++j) {
      double prod = 1;
      for (Eigen::Index k = 0; k < n; ++k) {
        if (k != j) prod *= x(k);
      }
      (*J)(n - 1, j) = prod;
    }
  }
}

// (32) Linear function, full rank, m >= n, f* = m - n.
Residual linear_full_rank(int m) {
  return [m](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    const Eigen::Index n = x.size();
    const double s = 2 * x.sum() / m + 1;
    r.setConstant(-s);
    r.head(n) += x;
    if (J) {
      J->setConstant(-2.0 / m);
      J->topRows(n).diagonal().array() += 1;
    }
  };
}

// (33) Linear function, rank 1: r_i = i sum_j j x_j - 1, f* = m (m - 1) / (2 (2 m + 1)).
Residual linear_rank1(int m) {
  return [m](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    const Eigen::Index n = x.size();
    double s = 0;
    for (Eigen::Index j = 0; j < n; ++j) s += static_cast<double>(j + 1) * x(j);
    for (int i = 0; i < m; ++i) {
      r(i) = (i + 1) * s - 1;
      if (J) {
        for (Eigen::Index j = 0; j < n; ++j) (*J)(i, j) = (i + 1) * static_cast<double>(j + 1);
      }
    }
  };
}

// (34) Linear function, rank 1 with zero columns and rows: f* = (m^2 + 3 m - 6) / (2 (2 m - 3)).
Residual linear_rank1_zero(int m) {
  return [m](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    const Eigen::Index n = x.size();
    double s = 0;
    for (Eigen::Index j = 1; j + 1 < n; ++j) s += static_cast<double>(j + 1) * x(j);
    if (J) J->setZero();
    for (int i = 0; i < m; ++i) {
      const bool inner = i > 0 && i + 1 < m;
      r(i) = inner ? i * s - 1 : -1;
      if (J && inner) {
        for (Eigen::Index j = 1; j + 1 < n; ++j) (*J)(i, j) = i * static_cast<double>(j + 1);
      }
    }
  };
}

// (35) Chebyquad, m = n here: f* = 0 (n = 9), 3.51687e-3 (n = 8), 6.50395e-3 (n = 10).
void chebyquad(const VectorXd& x, VectorXd& r, MatrixXd* J) {
  const Eigen::Index n = x.size(), m = r.size();
  r.setZero();
  if (J) J->setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    // Shifted Chebyshev T_i(2 x - 1) and its x-derivative by the three-term recurrence.
    const double y = 2 * x(j) - 1;
    double t_prev = 1, t = y, dt_prev = 0, dt = 2;
    for (Eigen::Index i = 0; i < m; ++i) {
      r(i) += t / static_cast<double>(n);
      if (J) (*J)(i, j) = dt / static_cast<double>(n);
      const double t_next = 2 * y * t - t_prev, dt_next = 4 * t + 2 * y * dt - dt_prev;
      t_prev = t;
      t = t_next;
      dt_prev = dt;
      dt = dt_next;
    }
  }
  for (Eigen::Index i = 1; i < m; i += 2) {  // even degree i + 1: integral -1 / ((i+1)^2 - 1)
    const double k = static_cast<double>(i + 1);
    r(i) += 1 / (k * k - 1);
  }
}

struct MghCase {
  std::string name;
  int m, n;
  Residual residual;
  VectorXd x0;
  double f_star;     // MGH's minimum of |r|^2 (cost = f / 2)
  double rel_tol;    // on the cost when f* > 0 (see the top of the file)
  int minpack_nfev;  // lmder1's residual evaluations on this case, 0 if not in its table
};

constexpr double kMinpackTol = 1e-6;  // 8-digit reference from MINPACK's table
constexpr double kMghTol = 1e-5;      // 6-digit reference from MGH
constexpr double kZeroCost = 1e-20;   // absolute bound when f* = 0

double sq(double v) {
  return v * v;
}

std::vector<MghCase> mgh_cases() {
  std::vector<MghCase> c;
  const VectorXd ros0 = vec({-1.2, 1});
  c.push_back({"Rosenbrock", 2, 2, rosenbrock, ros0, 0, 0, 21});
  c.push_back({"Rosenbrock_x10", 2, 2, rosenbrock, 10 * ros0, 0, 0, 8});
  c.push_back({"Rosenbrock_x100", 2, 2, rosenbrock, 100 * ros0, 0, 0, 6});
  const VectorXd fr0 = vec({0.5, -2});
  c.push_back(
      {"FreudensteinRoth_local", 2, 2, freudenstein_roth, fr0, sq(6.9988752), kMinpackTol, 14});
  c.push_back({"FreudensteinRoth_local_x10", 2, 2, freudenstein_roth, 10 * fr0, sq(6.9988752),
               kMinpackTol, 19});
  c.push_back({"FreudensteinRoth_local_x100", 2, 2, freudenstein_roth, 100 * fr0, sq(6.9988752),
               kMinpackTol, 24});
  c.push_back({"PowellBadlyScaled", 2, 2, powell_badly_scaled, vec({0, 1}), 0, 0, 0});
  c.push_back({"BrownBadlyScaled", 3, 2, brown_badly_scaled, vec({1, 1}), 0, 0, 0});
  c.push_back({"Beale", 3, 2, beale, vec({1, 1}), 0, 0, 0});
  c.push_back({"JennrichSampson", 10, 2, jennrich_sampson, vec({0.3, 0.4}), sq(11.151779),
               kMinpackTol, 21});
  const VectorXd hv0 = vec({-1, 0, 0});
  c.push_back({"HelicalValley", 3, 3, helical_valley, hv0, 0, 0, 11});
  c.push_back({"HelicalValley_x10", 3, 3, helical_valley, 10 * hv0, 0, 0, 20});
  c.push_back({"HelicalValley_x100", 3, 3, helical_valley, 100 * hv0, 0, 0, 19});
  c.push_back({"Bard", 15, 3, bard, vec({1, 1, 1}), sq(9.0635960e-2), kMinpackTol, 6});
  c.push_back({"Gaussian", 15, 3, gaussian, vec({0.4, 1, 0}), 1.12793e-8, kMghTol, 0});
  c.push_back({"Meyer", 16, 3, meyer, vec({0.02, 4000, 250}), sq(9.3779451), kMinpackTol, 126});
  c.push_back({"Gulf", 99, 3, gulf, vec({5, 2.5, 0.15}), 0, 0, 0});
  c.push_back({"Box3D", 10, 3, box3d, vec({0, 10, 20}), 0, 0, 7});
  const VectorXd ps0 = vec({3, -1, 0, 1});
  c.push_back({"PowellSingular", 4, 4, powell_singular, ps0, 0, 0, 500});
  c.push_back({"PowellSingular_x10", 4, 4, powell_singular, 10 * ps0, 0, 0, 76});
  c.push_back({"PowellSingular_x100", 4, 4, powell_singular, 100 * ps0, 0, 0, 77});
  c.push_back({"Wood", 6, 4, wood, vec({-3, -1, -3, -1}), 0, 0, 0});
  c.push_back({"KowalikOsborne", 11, 4, kowalik_osborne, vec({0.25, 0.39, 0.415, 0.39}),
               sq(1.7535838e-2), kMinpackTol, 18});
  const VectorXd bd0 = vec({25, 5, -5, -1});
  c.push_back({"BrownDennis", 20, 4, brown_dennis, bd0, sq(2.9295429e2), kMinpackTol, 254});
  c.push_back({"BrownDennis_x10", 20, 4, brown_dennis, 10 * bd0, sq(2.9295429e2), kMinpackTol, 53});
  c.push_back(
      {"BrownDennis_x100", 20, 4, brown_dennis, 100 * bd0, sq(2.9295429e2), kMinpackTol, 237});
  c.push_back({"Osborne1", 33, 5, osborne1, vec({0.5, 1.5, -1, 0.01, 0.02}), sq(7.3924926e-3),
               kMinpackTol, 18});
  c.push_back({"BiggsExp6", 13, 6, biggs_exp6, vec({1, 2, 1, 1, 1, 1}), 0, 0, 0});
  c.push_back({"Osborne2", 65, 11, osborne2, vec({1.3, 0.65, 0.65, 0.7, 0.6, 3, 5, 7, 2, 4.5, 5.5}),
               sq(2.0034404e-1), kMinpackTol, 16});
  const std::array<int, 3> watson_n = {6, 9, 12};
  const std::array<double, 3> watson_norm = {4.7829594e-2, 1.1831146e-3, 2.1731040e-5};
  const std::array<std::array<int, 3>, 3> watson_nfev = {{{8, 14, 15}, {8, 19, 19}, {10, 13, 34}}};
  for (int k = 0; k < 3; ++k) {
    const int n = watson_n[k];
    const std::string base = "Watson" + std::to_string(n);
    const double f = sq(watson_norm[k]);
    c.push_back({base, 31, n, watson, VectorXd::Zero(n), f, kMinpackTol, watson_nfev[k][0]});
    // MINPACK's multiples of the zero start are x_j = 10 and x_j = 100.
    c.push_back({base + "_x10", 31, n, watson, VectorXd::Constant(n, 10), f, kMinpackTol,
                 watson_nfev[k][1]});
    c.push_back({base + "_x100", 31, n, watson, VectorXd::Constant(n, 100), f, kMinpackTol,
                 watson_nfev[k][2]});
  }
  const VectorXd bal0 = VectorXd::Constant(10, 0.5);
  c.push_back({"BrownAlmostLinear10", 10, 10, brown_almost_linear, bal0, 0, 0, 14});
  c.push_back({"BrownAlmostLinear10_x10", 10, 10, brown_almost_linear, 10 * bal0, 0, 0, 13});
  c.push_back({"BrownAlmostLinear10_x100", 10, 10, brown_almost_linear, 100 * bal0, 0, 0, 22});
  c.push_back(
      {"LinearFullRank", 10, 5, linear_full_rank(10), VectorXd::Ones(5), 5, kMinpackTol, 3});
  c.push_back(
      {"LinearRank1", 10, 5, linear_rank1(10), VectorXd::Ones(5), 90.0 / 42.0, kMinpackTol, 3});
  c.push_back({"LinearRank1ZeroColumns", 10, 5, linear_rank1_zero(10), VectorXd::Ones(5),
               124.0 / 34.0, kMinpackTol, 3});
  auto cheby0 = [](int n) {
    VectorXd x(n);
    for (int j = 0; j < n; ++j) x(j) = (j + 1.0) / (n + 1.0);
    return x;
  };
  c.push_back({"Chebyquad8", 8, 8, chebyquad, cheby0(8), sq(5.9303236e-2), kMinpackTol, 39});
  c.push_back({"Chebyquad9", 9, 9, chebyquad, cheby0(9), 0, 0, 12});
  c.push_back({"Chebyquad10", 10, 10, chebyquad, cheby0(10), sq(8.0647100e-2), kMinpackTol, 25});
  return c;
}

class Mgh : public ::testing::TestWithParam<MghCase> {};

TEST_P(Mgh, ReachesTheKnownMinimum) {
  const MghCase& c = GetParam();
  const auto problem = euclidean_problem(c.m, c.n, c.residual);
  const auto [x, summary] = liekit::optim::solve(problem, c.x0);
  std::cout << std::left << std::setw(30) << c.name << " iterations " << std::setw(4)
            << summary.iterations << " nfev " << std::setw(4) << summary.num_residual_evaluations
            << " (MINPACK " << std::setw(3) << c.minpack_nfev << ") njev " << std::setw(4)
            << summary.num_jacobian_evaluations << " " << std::setw(13)
            << to_string(summary.termination) << " cost " << std::setprecision(10)
            << summary.final_cost << "\n";
  EXPECT_TRUE(summary.converged()) << to_string(summary.termination);
  EXPECT_TRUE(x.allFinite());
  const double cost_star = c.f_star / 2;
  if (c.f_star == 0) {
    EXPECT_LE(summary.final_cost, kZeroCost);
  } else {
    EXPECT_NEAR(summary.final_cost, cost_star, c.rel_tol * cost_star);
  }
  // The history starts at x0, ends at the result and never increases (only accepted steps).
  ASSERT_EQ(summary.cost_history.size(), static_cast<size_t>(summary.iterations) + 1);
  EXPECT_EQ(summary.cost_history.front(), summary.initial_cost);
  EXPECT_EQ(summary.cost_history.back(), summary.final_cost);
  for (size_t k = 1; k < summary.cost_history.size(); ++k) {
    EXPECT_LE(summary.cost_history[k], summary.cost_history[k - 1]);
  }
  VectorXd r(c.m);
  c.residual(x, r, nullptr);
  EXPECT_NEAR(0.5 * r.squaredNorm(), summary.final_cost, 1e-12 * (1 + summary.final_cost));
  // The iterates are lmder's up to rounding (Eigen's QR for qrfac), so the work should be close
  // to MINPACK's; 1.5 x + 5 leaves room for trajectories that part after a near-tie.
  if (c.minpack_nfev > 0) {
    EXPECT_LE(summary.num_residual_evaluations, 1.5 * c.minpack_nfev + 5);
  }
}

INSTANTIATE_TEST_SUITE_P(MoreGarbowHillstrom, Mgh, ::testing::ValuesIn(mgh_cases()),
                         [](const ::testing::TestParamInfo<MghCase>& info) {
                           return info.param.name;
                         });

// ---------------------------------------------------------------------------------------------
// lmpar and qrsolv against the normal equations.

// A fixed, well-conditioned 8 x 4 matrix and right-hand side.
MatrixXd sample_jacobian() {
  MatrixXd J(8, 4);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 4; ++j) J(i, j) = std::sin(1.0 + 4 * i + j) + (i == j ? 2.0 : 0.0);
  }
  J.col(2) *= 30;  // columns of different scale, as the scaling D is meant for
  return J;
}
VectorXd sample_residual() {
  VectorXd r(8);
  for (int i = 0; i < 8; ++i) r(i) = std::cos(0.7 * i) + 0.3;
  return r;
}

TEST(LmDenseKernels, QrsolvSolvesTheDampedNormalEquations) {
  const MatrixXd J = sample_jacobian();
  const VectorXd r = sample_residual();
  const VectorXd d = VectorXd::LinSpaced(4, 0.5, 2.0);
  const auto qr = liekit::optim::detail::factorize(J, r);
  VectorXd x;
  MatrixXd S;
  liekit::optim::detail::qrsolv(qr, d, x, S);
  // x minimises |J x - r|^2 + |diag(d) x|^2: (J^T J + diag(d)^2) x = J^T r.
  const MatrixXd A = J.transpose() * J + MatrixXd(d.cwiseAbs2().asDiagonal());
  EXPECT_LT((A * x - J.transpose() * r).norm(), 1e-12 * A.norm() * x.norm());
  // P^T A P = S^T S with S upper triangular.
  const Eigen::PermutationMatrix<Eigen::Dynamic> P(qr.perm);
  const MatrixXd U = S.triangularView<Eigen::Upper>();
  EXPECT_LT((P.transpose() * A * P - U.transpose() * U).norm(), 1e-12 * A.norm());
}

TEST(LmDenseKernels, QrsolvOnARankDeficientMatrixStaysFinite) {
  MatrixXd J = sample_jacobian();
  J.col(3) = J.col(1);  // exactly dependent columns
  const VectorXd r = sample_residual();
  const auto qr = liekit::optim::detail::factorize(J, r);
  VectorXd x;
  MatrixXd S;
  liekit::optim::detail::qrsolv(qr, VectorXd::Zero(4), x, S);  // no damping: singular S
  EXPECT_TRUE(x.allFinite());
  liekit::optim::detail::qrsolv(qr, VectorXd::Constant(4, 1e-3), x, S);
  const MatrixXd A = J.transpose() * J + 1e-6 * MatrixXd::Identity(4, 4);
  EXPECT_LT((A * x - J.transpose() * r).norm(), 1e-9 * A.norm() * x.norm());
}

// lmpar's contract: lambda = 0 and |D x| <= 1.1 Delta, or lambda > 0 and |D x| within 10% of
// Delta, with x the damped least-squares solution for that lambda.
TEST(LmDenseKernels, LmparHitsTheTrustRegionBoundary) {
  const MatrixXd J = sample_jacobian();
  const VectorXd r = sample_residual();
  const VectorXd D = J.colwise().norm().transpose();
  const auto qr = liekit::optim::detail::factorize(J, r);
  const VectorXd x_gn = J.colPivHouseholderQr().solve(r);
  const double gn_norm = D.cwiseProduct(x_gn).norm();
  for (double fraction : {1e-4, 1e-2, 0.3, 0.95, 1.05, 3.0, 1e3}) {
    const double delta = fraction * gn_norm;
    for (double par0 : {0.0, 1e-6, 1.0, 1e6}) {
      VectorXd x;
      const double par = liekit::optim::detail::lmpar(qr, D, delta, par0, x);
      const double dxnorm = D.cwiseProduct(x).norm();
      ASSERT_TRUE(x.allFinite());
      ASSERT_GE(par, 0.0);
      if (par == 0) {
        EXPECT_LE(dxnorm, 1.1 * delta) << fraction;
        EXPECT_LT((x - x_gn).norm(), 1e-12 * x_gn.norm());
      } else {
        EXPECT_LE(std::abs(dxnorm - delta), 0.1 * delta) << fraction << " " << par0;
        const MatrixXd A = J.transpose() * J + par * MatrixXd(D.cwiseAbs2().asDiagonal());
        EXPECT_LT((A * x - J.transpose() * r).norm(), 1e-10 * A.norm() * x.norm());
      }
      if (fraction > 1.1) {
        EXPECT_EQ(par, 0.0);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Failure paths.

DenseProblem<VectorXd> rosenbrock_problem() {
  return euclidean_problem(2, 2, rosenbrock);
}

TEST(LmDense, NanResidualAtStartReturnsTheInputUnchanged) {
  auto problem = rosenbrock_problem();
  problem.evaluate = [](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    rosenbrock(x, r, J);
    r(1) = std::numeric_limits<double>::quiet_NaN();
    return true;
  };
  const VectorXd x0 = vec({-1.2, 1});
  const auto [x, summary] = liekit::optim::solve(problem, x0);
  EXPECT_EQ(summary.termination, TerminationReason::NonFiniteAtStart);
  EXPECT_FALSE(summary.converged());
  EXPECT_FALSE(summary.message.empty());
  EXPECT_EQ(x, x0);
  EXPECT_EQ(summary.num_residual_evaluations, 1);
  EXPECT_EQ(summary.iterations, 0);
  EXPECT_TRUE(summary.cost_history.empty());
  EXPECT_TRUE(std::isnan(summary.initial_cost));
}

TEST(LmDense, InfiniteJacobianAtStartReturnsTheInputUnchanged) {
  auto problem = rosenbrock_problem();
  problem.evaluate = [](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    rosenbrock(x, r, J);
    if (J) (*J)(0, 1) = std::numeric_limits<double>::infinity();
    return true;
  };
  const VectorXd x0 = vec({-1.2, 1});
  const auto [x, summary] = liekit::optim::solve(problem, x0);
  EXPECT_EQ(summary.termination, TerminationReason::NonFiniteAtStart);
  EXPECT_EQ(x, x0);
}

TEST(LmDense, EvaluationFailureAtStartIsAUserFailure) {
  auto problem = rosenbrock_problem();
  problem.evaluate = [](const VectorXd&, VectorXd&, MatrixXd*) { return false; };
  const VectorXd x0 = vec({-1.2, 1});
  const auto [x, summary] = liekit::optim::solve(problem, x0);
  EXPECT_EQ(summary.termination, TerminationReason::UserFailure);
  EXPECT_EQ(x, x0);
}

TEST(LmDense, WrongResidualSizeIsAUserFailureNotAThrow) {
  auto problem = rosenbrock_problem();
  problem.evaluate = [](const VectorXd&, VectorXd& r, MatrixXd*) {
    r = VectorXd::Zero(3);
    return true;
  };
  const VectorXd x0 = vec({-1.2, 1});
  liekit::optim::SolveResult<VectorXd> result{x0, {}};
  EXPECT_NO_THROW(result = liekit::optim::solve(problem, x0));
  EXPECT_EQ(result.summary.termination, TerminationReason::UserFailure);
  EXPECT_EQ(result.x, x0);
}

TEST(LmDense, ValidationThrowsForMalformedProblemsAndOptions) {
  const VectorXd x0 = vec({-1.2, 1});
  auto no_residuals = rosenbrock_problem();
  no_residuals.num_residuals = 0;
  const auto rejects = [&](const auto& problem, const Options& options, const char* what) {
    EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
        [&] { liekit::optim::solve(problem, x0, options); }, {"optim::lm_dense", what}));
  };
  rejects(no_residuals, Options(), "num_residuals");
  auto no_plus = rosenbrock_problem();
  no_plus.plus = nullptr;
  rejects(no_plus, Options(), "plus is not set");
  auto bad_chart = rosenbrock_problem();
  bad_chart.coordinates = [](const VectorXd&) -> VectorXd { return VectorXd::Zero(3); };
  rejects(bad_chart, Options(), "coordinates(x0) has size 3");
  Options bad_options;
  bad_options.ftol = -1;
  rejects(rosenbrock_problem(), bad_options, "ftol = -1");
}

// r = (sqrt(x0) - 0.1, x1 - x0) from x0 = (4, 4): the first Gauss-Newton step lands at x0 < 0,
// where r is NaN (evaluate still returns true) or cannot be evaluated (evaluate returns false).
// Either way the step is rejected, Delta shrinks, and the solver reaches r = 0 at (0.01, 0.01).
class DomainError : public ::testing::TestWithParam<bool> {};

TEST_P(DomainError, SolverShrinksTheRadiusAndConverges) {
  const bool report_failure = GetParam();
  DenseProblem<VectorXd> problem = euclidean_problem(2, 2, nullptr);
  problem.evaluate = [report_failure](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    if (report_failure && x(0) < 0) return false;
    const double s = std::sqrt(x(0));  // NaN for x0 < 0
    r << s - 0.1, x(1) - x(0);
    if (J) *J << 0.5 / s, 0, -1, 1;
    return true;
  };
  const auto [x, summary] = liekit::optim::solve(problem, vec({4, 4}));
  EXPECT_TRUE(summary.converged()) << to_string(summary.termination);
  ASSERT_TRUE(x.allFinite());
  EXPECT_GT(x(0), 0);
  EXPECT_NEAR(x(0), 0.01, 1e-10);
  EXPECT_NEAR(x(1), 0.01, 1e-10);
  EXPECT_LE(summary.final_cost, kZeroCost);
  EXPECT_TRUE(std::isfinite(summary.final_cost));
  // At least one trial point was rejected (each accepted step costs one evaluation).
  EXPECT_GT(summary.num_residual_evaluations, summary.iterations + 1);
  for (double cost : summary.cost_history) EXPECT_TRUE(std::isfinite(cost));
}

INSTANTIATE_TEST_SUITE_P(LmDense, DomainError, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "EvaluateReturnsFalse" : "ResidualIsNaN";
                         });

// r = x^2 - 4 from x = 1: the Gauss-Newton step to 2.5 reduces |r|, but J is NaN for x > 2.2.
// The point must not be accepted (a Jacobian is needed to continue from it); the step is
// retried shorter and the solver converges to x = 2.
TEST(LmDense, NonFiniteJacobianAtATrialPointIsAFailedStep) {
  auto problem = euclidean_problem(1, 1, [](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    r(0) = x(0) * x(0) - 4;
    if (J) (*J)(0, 0) = x(0) > 2.2 ? std::numeric_limits<double>::quiet_NaN() : 2 * x(0);
  });
  const auto [x, summary] = liekit::optim::solve(problem, vec({1}));
  EXPECT_TRUE(summary.converged()) << to_string(summary.termination);
  EXPECT_NEAR(x(0), 2, 1e-10);
  EXPECT_GT(summary.num_jacobian_evaluations, summary.iterations + 1);
}

// Two identical columns everywhere: J has rank 1 at every x.  The solver must still converge
// to the zero-residual line x0 + x1 = 2 without producing NaN.
TEST(LmDense, RankDeficientJacobianConvergesWithoutNaN) {
  auto problem = euclidean_problem(2, 2, [](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    const double s = x(0) + x(1);
    r << s - 2, s * s - 4;
    if (J) *J << 1, 1, 2 * s, 2 * s;
  });
  const auto [x, summary] = liekit::optim::solve(problem, vec({3, 4}));
  EXPECT_TRUE(summary.converged()) << to_string(summary.termination);
  ASSERT_TRUE(x.allFinite());
  EXPECT_NEAR(x(0) + x(1), 2, 1e-10);
  EXPECT_LE(summary.final_cost, kZeroCost);
}

// J = 0 at the start: the gradient is zero, x0 is stationary, and the solver says so (Gtol)
// instead of dividing by the zero column norms.
TEST(LmDense, ZeroJacobianIsAStationaryPoint) {
  auto problem = euclidean_problem(1, 2, [](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    r(0) = x(0) * x(0) + x(1) * x(1) + 1;
    if (J) *J << 2 * x(0), 2 * x(1);
  });
  const auto [x, summary] = liekit::optim::solve(problem, vec({0, 0}));
  EXPECT_EQ(summary.termination, TerminationReason::Gtol);
  EXPECT_EQ(x, vec({0, 0}));
  EXPECT_EQ(summary.final_cost, 0.5);
}

// Fewer residuals than unknowns (m < n): R is padded to n x n; any point of the plane is a
// minimiser.
TEST(LmDense, UnderdeterminedProblemConverges) {
  auto problem = euclidean_problem(1, 3, [](const VectorXd& x, VectorXd& r, MatrixXd* J) {
    r(0) = x(0) + 2 * x(1) + 3 * x(2) - 6;
    if (J) *J << 1, 2, 3;
  });
  const auto [x, summary] = liekit::optim::solve(problem, vec({0.5, -1, 4}));
  EXPECT_TRUE(summary.converged()) << to_string(summary.termination);
  ASSERT_TRUE(x.allFinite());
  EXPECT_LE(summary.final_cost, kZeroCost);
}

// ---------------------------------------------------------------------------------------------
// Limits and options.

TEST(LmDense, MaxIterationsStopsAfterThatManyAcceptedSteps) {
  Options options;
  options.max_iterations = 3;
  const auto [x, summary] = liekit::optim::solve(rosenbrock_problem(), vec({-1.2, 1}), options);
  EXPECT_EQ(summary.termination, TerminationReason::MaxIterations);
  EXPECT_EQ(summary.iterations, 3);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_TRUE(x.allFinite());
}

TEST(LmDense, MaxEvaluationsStopsAtThatManyResidualEvaluations) {
  Options options;
  options.max_evaluations = 5;
  const auto [x, summary] = liekit::optim::solve(rosenbrock_problem(), vec({-1.2, 1}), options);
  EXPECT_EQ(summary.termination, TerminationReason::MaxEvaluations);
  EXPECT_EQ(summary.num_residual_evaluations, 5);
  EXPECT_GE(summary.elapsed_seconds, 0.0);
}

// Without coordinates, |D x| is taken as |D 1| (unit-size tangent directions); the solver still
// converges, only the xtol scale differs.
TEST(LmDense, ConvergesWithoutCoordinates) {
  auto problem = rosenbrock_problem();
  problem.coordinates = nullptr;
  const auto [x, summary] = liekit::optim::solve(problem, vec({-1.2, 1}));
  EXPECT_TRUE(summary.converged()) << to_string(summary.termination);
  EXPECT_NEAR(x(0), 1, 1e-8);
  EXPECT_NEAR(x(1), 1, 1e-8);
}

// A positive gtol ends a nonzero-residual problem on the cosine test.
TEST(LmDense, GtolEndsOnAFlatGradient) {
  Options options;
  options.ftol = 0;
  options.xtol = 0;
  options.gtol = 1e-8;
  const MghCase c = mgh_cases()[9];  // Jennrich and Sampson, f* = 124.362
  ASSERT_EQ(c.name, "JennrichSampson");
  const auto [x, summary] =
      liekit::optim::solve(euclidean_problem(c.m, c.n, c.residual), c.x0, options);
  EXPECT_EQ(summary.termination, TerminationReason::Gtol);
  EXPECT_NEAR(summary.final_cost, c.f_star / 2, kMinpackTol * c.f_star / 2);
}

}  // namespace test_lm_dense
