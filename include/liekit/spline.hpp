// Splines on Lie groups (reference notes chapter 19): cumulative B-splines of any degree and their
// least-squares fit (which uses the optim component's sparse solver; header-only, Eigen only
// unless LIEKIT_HAS_CHOLMOD).
#pragma once

#include "spline/bspline.hpp"
#include "spline/fit.hpp"
