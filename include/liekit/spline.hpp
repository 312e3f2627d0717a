// Splines on Lie groups (reference notes chapter 19): cumulative B-splines of any degree, their
// least-squares fit, and piecewise Bezier curves with C1 / C2 interpolation.  The fit and the C2
// interpolation use the optim component's sparse solver (header-only; Eigen only unless
// LIEKIT_HAS_CHOLMOD).
#pragma once

#include "spline/bezier.hpp"
#include "spline/bspline.hpp"
#include "spline/fit.hpp"
