// What reading an arbitrary byte string as a g2o file may do: return a graph that satisfies the
// reader's promises, or throw a G2oError whose message names the file.  Anything else (another
// exception, a crash, a NaN in the result) is a bug.  Shared by the libFuzzer target
// (fuzz_g2o.cpp, outside CI) and the seeded mutation test (test_g2o_fuzz.cpp, in CI).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "liekit/posegraph/g2o.hpp"

namespace liekit_fuzz {

[[noreturn]] inline void bug(const std::string& what) {
  std::fprintf(stderr, "g2o fuzz: %s\n", what.c_str());
  std::abort();
}

template <class G>
bool read_and_check(const std::string& text) {
  std::istringstream in(text);
  liekit::posegraph::G2oFile<G> file;
  try {
    file = liekit::posegraph::read_g2o<G>(in, "fuzz.g2o");
  } catch (const liekit::posegraph::G2oError& e) {
    if (std::string(e.what()).find("fuzz.g2o") == std::string::npos) {
      bug(std::string("error without the file name: ") + e.what());
    }
    return false;
  } catch (const std::exception& e) {
    bug(std::string("unexpected exception: ") + e.what());
  }
  const auto& g = file.graph;
  const int n = g.num_poses();
  if (n < 1 || g.edges.empty()) bug("a graph without poses or edges was returned");
  if (!g.ids.empty() && static_cast<int>(g.ids.size()) != n) bug("ids do not match the poses");
  for (const G& x : g.initial) {
    if (!x.coeffs().allFinite()) bug("a non-finite pose was returned");
  }
  for (const int f : g.fixed) {
    if (f < 0 || f >= n) bug("a fixed index out of range");
  }
  for (const auto& e : g.edges) {
    if (e.i < 0 || e.i >= n || e.j < 0 || e.j >= n || e.i == e.j) bug("an edge index is wrong");
    if (!e.measurement.coeffs().allFinite() || !e.information.allFinite() ||
        !e.sqrt_information.allFinite()) {
      bug("a non-finite edge was returned");
    }
    // Max norms: the repaired matrices can be as small as DBL_MIN, whose squares underflow.
    const double scale = e.information.template lpNorm<Eigen::Infinity>();
    if (!(scale > 0) ||
        (e.information - e.information.transpose()).template lpNorm<Eigen::Infinity>() >
            1e-12 * scale) {
      std::ostringstream m;
      m << e.information;
      bug("an information matrix is zero or not symmetric:\n" + m.str());
    }
    const auto LtL = e.sqrt_information.transpose() * e.sqrt_information;
    if ((LtL - e.information).template lpNorm<Eigen::Infinity>() > 1e-9 * scale) {
      bug("sqrt_information does not square back");
    }
    // The file's own matrix is kept exactly when it was repaired: finite, symmetric as read.
    if (e.information_in_file && (!e.information_in_file->allFinite() ||
                                  *e.information_in_file != e.information_in_file->transpose())) {
      bug("information_in_file is not finite or not symmetric");
    }
  }
  return true;
}

// Both readers on the same bytes; true if either accepted them.
inline bool check(const std::string& text) {
  const bool a = read_and_check<liekit::SE2d>(text);
  const bool b = read_and_check<liekit::SE3d>(text);
  return a || b;
}

}  // namespace liekit_fuzz
