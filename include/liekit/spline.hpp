// Splines on Lie groups (reference notes chapter 19): cumulative B-splines of any degree.
#pragma once

#include "spline/bspline.hpp"
