// liekit spline component (CMake: find_package(liekit COMPONENTS spline), liekit::spline):
// splines on Lie groups (reference notes chapter 19), in namespace liekit::spline.
//
//   spline/bspline.hpp  cumulative B-splines of any degree, uniform or not, with Jacobians
//   spline/fit.hpp      their least-squares fit to samples, by the optim component's sparse LM
//   spline/bezier.hpp   piecewise Bezier curves, with C1 and C2 interpolation
#pragma once

#include "spline/bezier.hpp"
#include "spline/bspline.hpp"
#include "spline/fit.hpp"
