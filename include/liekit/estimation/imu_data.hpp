// IMU samples and recordings: what the simulator of imu.hpp writes and a dataset reader fills,
// and what an attitude metric scores.  Types only; the filters take the sample's vectors.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace liekit::estimation {

struct ImuSample {
  double t;                  // [s]
  Eigen::Vector3d gyr;       // [rad/s], sensor frame
  Eigen::Vector3d acc;       // [m/s^2], specific force, sensor frame
  Eigen::Vector3d mag;       // [uT], sensor frame
  Eigen::Quaterniond truth;  // sensor -> world reference; all NaN where it is unknown
  bool movement;             // in a phase the metric scores (BROAD scores only movement)
};

struct ImuRecording {
  std::string name;  // e.g. the file stem, "01_undisturbed_slow_rotation_A"
  double dt;         // [s], constant
  std::vector<ImuSample> samples;
};

}  // namespace liekit::estimation
