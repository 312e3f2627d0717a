// liekit control component (CMake: find_package(liekit COMPONENTS control), liekit::control):
// controllers on Lie groups (reference notes chapter 15).
//
//   control/models.hpp     second-order system, rigid body, unicycle, car, quadrotor
//   control/pd.hpp         geometric PD tracking on any group (15.1)
//   control/attitude.hpp   Lee's and the direction-driven attitude controllers on SO3 (15.2-15.5)
//   control/quadrotor.hpp  Lee's geometric quadrotor controller with its position loop
//   control/mpc.hpp        model-predictive control on groups by SQP (15.8), on optim/qp.hpp
#pragma once

#include "control/attitude.hpp"
#include "control/models.hpp"
#include "control/mpc.hpp"
#include "control/pd.hpp"
#include "control/quadrotor.hpp"
