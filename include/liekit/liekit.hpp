// One include for every core group of liekit.
#pragma once

#include "bundle.hpp"
#include "lie_group_base.hpp"
#include "numerical_diff.hpp"
#include "rn.hpp"
#include "rxso3.hpp"
#include "s3.hpp"
#include "se2.hpp"
#include "se3.hpp"
#include "sek3.hpp"
#include "sgal3.hpp"
#include "sim3.hpp"
#include "so2.hpp"
#include "so3.hpp"
#include "u1.hpp"
