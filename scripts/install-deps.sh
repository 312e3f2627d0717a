#!/usr/bin/env bash
# Installs the Debian 12 packages liekit's build, tests, demo and tools use.
# Fast when everything is present: apt-get runs only if a package is missing.
set -euo pipefail

packages=(
  build-essential
  cmake
  ninja-build
  libeigen3-dev       # the only dependency of the core
  libceres-dev        # component ceres
  libsuitesparse-dev  # component optim (sparse solver)
  libopenblas0-serial # CHOLMOD's BLAS: Debian makes it libblas.so.3 (docs/posegraph.md, "BLAS")
  libgtest-dev
  libgmock-dev
  libbenchmark-dev
  python3-matplotlib  # plots in docs/ and the benchmark tools
  lcov                # scripts/coverage.sh
  clang-format
  clang               # the unit and sanitizer presets (./scripts/test.sh) compile with Clang
  libclang-rt-14-dev  # Clang's ASan + UBSan runtimes (Debian 12's clang is Clang 14)
)

missing=()
for pkg in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: missing: ${missing[*]}"
if [[ $(id -u) -eq 0 ]]; then
  sudo=()
elif command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
else
  echo "install-deps: not root and no sudo; please install them with:" >&2
  echo "  apt-get install ${missing[*]}" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
