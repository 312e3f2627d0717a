// liekit estimation component (CMake: find_package(liekit COMPONENTS estimation),
// liekit::estimation): state estimation on Lie groups (reference notes chapters 7 and 16), in
// namespace liekit::estimation.
//
//   estimation/imu_data.hpp        IMU samples and recordings (types only)
//   estimation/imu.hpp             the IMU measurement model and IMU data simulated along a spline
//   estimation/mahony.hpp          the Mahony complementary attitude filter on SO3 and S3
//   estimation/eskf.hpp            an error-state Kalman filter for attitude and gyro bias
//   estimation/gaussian.hpp        Gaussians on groups and the propagation of their uncertainty
//   estimation/preintegration.hpp  on-manifold IMU preintegration and the IMU factor
#pragma once

#include "estimation/eskf.hpp"
#include "estimation/gaussian.hpp"
#include "estimation/imu.hpp"
#include "estimation/imu_data.hpp"
#include "estimation/mahony.hpp"
#include "estimation/preintegration.hpp"
