# SPDX-License-Identifier: MIT
# Shared by tools/ci/cross.sh and tools/ci/package.sh (sourced from the repo root).

# Install Debian packages that are missing (as root, or through sudo).
ci_install() {
  local missing=() p sudo=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "ci: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Build-machine packages for a release build, its man pages and its package.
ci_host_packages=(cmake g++ make pkg-config python3 libeigen3-dev libtomlplusplus-dev
  nlohmann-json3-dev libi2c-dev libgpiod-dev libsystemd-dev libcli11-dev libgtest-dev libgmock-dev
  scdoc man-db dpkg-dev file systemd cyclonedds-dev cyclonedds-tools)

# The native tree: the main stage builds and tests it, the package and systemd stages
# package it (built again only for what a stage run alone lacks).
ci_tree=build-test

# Configure a release build with warnings as errors and without benchmarks, installed
# under /usr (the package's layout). "hardened" adds Debian's hardening flags
# (dpkg-buildflags, hardening=+all: what lintian checks on the amd64 package).
# Usage: ci_configure BUILD_DIR hardened|plain [cmake args...]
ci_configure() {
  local dir=$1 flags=$2; shift 2
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    local cxxflags="" ldflags=""
    if [ "$flags" = hardened ]; then
      # Without dpkg's -g: CPack strips the binaries (CPACK_STRIP_FILES), and debug info
      # is a third of the compile time.
      cxxflags="$(DEB_BUILD_MAINT_OPTIONS=hardening=+all dpkg-buildflags --get CXXFLAGS | sed 's/\(^\| \)-g\( \|$\)/\1/')"
      cxxflags+=" $(DEB_BUILD_MAINT_OPTIONS=hardening=+all dpkg-buildflags --get CPPFLAGS)"
      ldflags="$(DEB_BUILD_MAINT_OPTIONS=hardening=+all dpkg-buildflags --get LDFLAGS)"
    fi
    # Release without CMake's -O3: the optimisation is dpkg-buildflags' (-O2), as Debian builds.
    CXXFLAGS=$cxxflags LDFLAGS=$ldflags cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_FLAGS_RELEASE="-DNDEBUG" \
      -DATT_BUILD_BENCH=OFF -DATT_WERROR=ON -DCMAKE_INSTALL_PREFIX=/usr "$@" >/dev/null
  fi
  cmake -S . -B "$dir" "$@" >/dev/null
}

# Build the amd64 package as a release would (hardened flags, prefix /usr) in BUILD_DIR;
# sets ci_deb to its path. Only what the package contains is built (not the test
# suites): make install must not build "all" first. Used by tools/ci/package.sh and
# tools/ci/systemd-vm.sh.
# Usage: ci_build_deb BUILD_DIR [cmake args...]
ci_build_deb() {
  local dir=$1; shift
  ci_configure "$dir" hardened -DCMAKE_SKIP_INSTALL_ALL_DEPENDENCY=ON "$@" || return 1
  cmake --build "$dir" -j2 --target attituded attitudectl man att_pkg_changelog || return 1
  (cd "$dir" && rm -f attituded_*.deb && cpack -G DEB >/dev/null) || return 1
  ci_deb=$(ls "$(cd "$dir" && pwd)"/attituded_*_"$(dpkg --print-architecture)".deb) || return 1
}
