// BROAD IMU trials: the CSV reader, the error metric and the authors' initial attitude.
//
// Data: D. Laidig, M. Caruso, A. Cereatti, T. Seel, "BROAD - A Benchmark for Robust Inertial
// Orientation Estimation", Data 6(7):72, 2021, https://doi.org/10.3390/data6070072, under
// CC BY 4.0.  liekit ships none of it; the CSV files (converted from the authors' .mat files,
// as the README beside the trials describes) are read where they lie.
//
// CSV columns: t, gyr_xyz [rad/s], acc_xyz [m/s^2], mag_xyz [uT] (all in the sensor frame),
// quat_wxyz (truth, sensor -> ENU, scalar first, all four 'nan' where the optical tracking was
// lost), movement (0/1).  One header line; dt is constant.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "liekit/estimation/imu_data.hpp"

namespace liekit::broad {

using estimation::ImuRecording;
using estimation::ImuSample;

// A malformed file; what() reads "path:line: expected ..., got '...'".
class ReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

inline constexpr std::string_view kHeader =
    "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z,movement";
inline constexpr int kColumns = 15;
using Row = std::array<double, kColumns>;

[[noreturn]] inline void fail(const std::string& path, std::size_t line, std::string_view expected,
                              std::string_view got) {
  if (got.size() > 120) got = got.substr(0, 120);  // a binary file has no useful "line"
  throw ReadError(path + ":" + std::to_string(line) + ": expected " + std::string(expected) +
                  ", got '" + std::string(got) + "'");
}

// The file stem: "dir/01_trial.csv" -> "01_trial".
inline std::string stem(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  const std::string file = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = file.rfind('.');
  return dot == std::string::npos || dot == 0 ? file : file.substr(0, dot);
}

// The lines of a text, numbered from 1, without their '\n' or "\r\n".
class Lines {
 public:
  explicit Lines(std::string_view text) : p_(text.data()), end_(text.data() + text.size()) {}
  bool done() const { return p_ >= end_; }
  std::size_t number() const { return line_; }
  std::string_view next() {
    const char* nl = static_cast<const char*>(std::memchr(p_, '\n', end_ - p_));
    const char* stop = nl ? nl : end_;
    std::string_view s(p_, stop - p_);
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    p_ = nl ? nl + 1 : end_;
    ++line_;
    return s;
  }

 private:
  const char* p_;
  const char* end_;
  std::size_t line_ = 0;
};

// The 15 numbers of a data row (std::from_chars, so 'nan' parses; it is accepted only in the
// quaternion columns, and only in all four at once) with movement in {0, 1}.
inline Row parse_row(std::string_view row, const std::string& path, std::size_t line) {
  Row v;
  const char* c = row.data();
  const char* const row_end = c + row.size();
  for (int k = 0; k < kColumns; ++k) {
    const char* cell_end = static_cast<const char*>(std::memchr(c, ',', row_end - c));
    if (!cell_end) cell_end = row_end;
    const bool last = k == kColumns - 1;
    if (last != (cell_end == row_end)) fail(path, line, "15 comma-separated cells", row);
    const auto [stop, ec] = std::from_chars(c, cell_end, v[k]);
    const std::string_view cell(c, cell_end - c);
    if (ec != std::errc() || stop != cell_end || cell.empty())
      fail(path, line, "a number in column " + std::to_string(k + 1), cell);
    const bool quat = k >= 10 && k <= 13;
    if (!quat && !std::isfinite(v[k]))
      fail(path, line, "a finite number in column " + std::to_string(k + 1), cell);
    c = cell_end + 1;
  }
  const bool nan_truth = std::isnan(v[10]);
  for (int k = 10; k <= 13; ++k) {
    if (std::isnan(v[k]) != nan_truth || std::isinf(v[k]))
      fail(path, line, "four finite quaternion cells or four 'nan'", row);
  }
  if (v[14] != 0.0 && v[14] != 1.0) fail(path, line, "movement 0 or 1", row);
  return v;
}

inline ImuSample sample_of(const Row& v) {
  ImuSample s;
  s.t = v[0];
  s.gyr = {v[1], v[2], v[3]};
  s.acc = {v[4], v[5], v[6]};
  s.mag = {v[7], v[8], v[9]};
  s.truth = Eigen::Quaterniond(v[10], v[11], v[12], v[13]);  // (w, x, y, z)
  s.movement = v[14] == 1.0;
  return s;
}

// The second row sets dt; every later one must lie on t_0 + (n - 1) dt to 0.1 % of dt.
inline void check_time_step(ImuRecording& rec, std::string_view row, const std::string& path,
                            std::size_t line) {
  const std::size_t n = rec.samples.size();
  const double t = rec.samples.back().t;
  if (n == 2) {
    rec.dt = t - rec.samples[0].t;
    if (!(rec.dt > 0.0)) fail(path, line, "increasing time", row);
  } else if (n > 2) {
    // Against the start, not the previous row, so a slow drift is caught too.
    const double expected = rec.samples[0].t + double(n - 1) * rec.dt;
    if (std::abs(t - expected) > 1e-3 * rec.dt)
      fail(path, line, "a constant time step (t = " + std::to_string(expected) + ")", row);
  }
}

}  // namespace detail

// Reads one BROAD CSV trial.  Checks the header, 15 cells per row, every cell a number
// (detail::parse_row), at least two rows and a constant time step (to 0.1 % of dt).  Throws
// ReadError naming the line.
inline ImuRecording read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path + ": cannot open the file");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};

  ImuRecording rec{detail::stem(path), 0.0, {}};
  rec.samples.reserve(text.size() / 150 + 1);  // BROAD rows are ~170 bytes
  detail::Lines lines(text);
  if (const std::string_view header = lines.next(); header != detail::kHeader)
    detail::fail(path, 1, "the BROAD header '" + std::string(detail::kHeader) + "'", header);
  while (!lines.done()) {
    const std::string_view row = lines.next();
    if (row.empty() && lines.done()) break;  // the final newline
    rec.samples.push_back(detail::sample_of(detail::parse_row(row, path, lines.number())));
    detail::check_time_step(rec, row, path, lines.number());
  }
  if (rec.samples.size() < 2) detail::fail(path, lines.number(), "at least two data rows", "");
  return rec;
}

// The BROAD error angles of one estimate against the truth, both sensor -> earth, in radians
// (example_code/broad_utils.py::calculateRMSE): with both normalised,
// e = q_est conj(q_ref) = (w, x, y, z), the error in the earth frame, normalised, and
//   total = 2 acos(min(|w|, 1)),  heading = 2 atan(|z / w|),
//   inclination = 2 acos(min(sqrt(w^2 + z^2), 1)),
// the heading part being the rotation about the vertical and the inclination what is left.
struct AttitudeError {
  double total, heading, inclination;
};

inline AttitudeError attitude_error(const Eigen::Quaterniond& estimate,
                                    const Eigen::Quaterniond& truth) {
  const Eigen::Quaterniond e =
      (estimate.normalized() * truth.normalized().conjugate()).normalized();
  const double w = e.w(), z = e.z();
  return {2 * std::acos(std::min(std::abs(w), 1.0)), 2 * std::atan(std::abs(z / w)),
          2 * std::acos(std::min(std::sqrt(w * w + z * z), 1.0))};
}

// The BROAD metric: the RMSE of each angle over the movement samples, in degrees.  Rows whose
// truth is NaN are left out (the reference's nanmean).  A NaN estimate on a row with valid
// truth is NOT left out: it makes the result NaN, so a diverged filter never scores well.
struct AttitudeRmse {
  double total_deg, heading_deg, inclination_deg;
  std::size_t count;  // samples that entered the mean
};

inline AttitudeRmse rmse(const ImuRecording& rec,
                         const std::vector<Eigen::Quaterniond>& estimate_enu) {
  if (estimate_enu.size() != rec.samples.size())
    throw std::invalid_argument("broad::rmse: " + std::to_string(estimate_enu.size()) +
                                " estimates for " + std::to_string(rec.samples.size()) +
                                " samples of " + rec.name);
  double s_total = 0, s_heading = 0, s_incl = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < rec.samples.size(); ++i) {
    const ImuSample& s = rec.samples[i];
    if (!s.movement || !s.truth.coeffs().allFinite()) continue;
    const AttitudeError err = attitude_error(estimate_enu[i], s.truth);
    s_total += err.total * err.total;
    s_heading += err.heading * err.heading;
    s_incl += err.inclination * err.inclination;
    ++count;
  }
  constexpr double kDeg = 180.0 / std::numbers::pi;
  const double n = double(count);  // count = 0 gives NaN, as nanmean of nothing
  return {kDeg * std::sqrt(s_total / n), kDeg * std::sqrt(s_heading / n),
          kDeg * std::sqrt(s_incl / n), count};
}

// The BROAD authors' initial attitude (their quatFromAccMag), used as the filter's NWU state:
//   z = acc, x = (z x -mag) x z, y = z x x, R = [x/|x| y/|y| z/|z|], q from R by the
// copysign formulas.  It is the true acc/mag attitude only near the ENU axes (see the BROAD
// benchmark's README); it is kept verbatim because the published numbers depend on it.
inline Eigen::Quaterniond quat_from_acc_mag(const Eigen::Vector3d& acc,
                                            const Eigen::Vector3d& mag) {
  const Eigen::Vector3d z = acc;
  const Eigen::Vector3d x = z.cross(-mag).cross(z);
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x.normalized(), y.normalized(), z.normalized();
  // max(0, .) only guards rounding below zero; the four squares sum to 1.
  auto root = [](double a) { return std::sqrt(std::max(0.0, a) / 4); };
  return Eigen::Quaterniond(
      root(1 + R(0, 0) + R(1, 1) + R(2, 2)),
      std::copysign(root(1 + R(0, 0) - R(1, 1) - R(2, 2)), R(2, 1) - R(1, 2)),
      std::copysign(root(1 - R(0, 0) + R(1, 1) - R(2, 2)), R(0, 2) - R(2, 0)),
      std::copysign(root(1 - R(0, 0) - R(1, 1) + R(2, 2)), R(1, 0) - R(0, 1)));
}

}  // namespace liekit::broad
