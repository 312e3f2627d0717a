// Validation used by the checked factories (never by the hot path).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace liekit::detail {

// Throws std::invalid_argument("liekit::<where>: <what>") when ok is false.
template <class... Parts>
void require(bool ok, const char* where, const Parts&... what) {
  if (ok) return;
  std::ostringstream message;
  message << "liekit::" << where << ": ";
  (message << ... << what);
  throw std::invalid_argument(message.str());
}

// True when every coefficient is finite (NaN and Inf are rejected by the factories).
template <class Derived>
bool all_finite(const Derived& m) {
  return m.allFinite();
}

// Default tolerance on orthonormality / unit norm for the checked factories: loose enough
// for data written with 7 to 9 significant digits (g2o files), tight enough to reject a
// matrix that is not a rotation.
template <class Real>
constexpr Real factory_tolerance() {
  return std::is_same_v<Real, float> ? Real(1e-4) : Real(1e-6);
}

}  // namespace liekit::detail
