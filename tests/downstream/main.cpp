// Downstream smoke test: uses only the public umbrella header of an installed liekit.
#include <cstdio>
#include <liekit/liekit.hpp>

int main() {
  const liekit::SO3d R = liekit::SO3d::exp(Eigen::Vector3d(0.1, 0.2, 0.3));
  const double err = (R.inverse() * R).log().norm();
  if (!(err < 1e-12)) {
    std::fprintf(stderr, "downstream FAILED: |log(R^-1 R)| = %g\n", err);
    return 1;
  }
  std::puts("downstream ok");
  return 0;
}
