#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Cross-build attituded for arm64 and/or armhf with Debian's cross compilers and the
# target's multiarch libraries, run every CTest test of the foreign build under
# qemu-user (tools/ci/foreign_ctest.py), compare its estimator with the build machine's
# (tests/cross), and build its .deb. Usage: tools/ci/cross.sh [arm64|armhf|all]
# (default arm64). Build dirs: build-test (native reference, the main stage's tree), build-<arch>.
set -euo pipefail
cd "$(dirname "$0")/../.."
. tools/ci/pkg-common.sh
start=$(date +%s)
case ${1:-arm64} in
  arm64|armhf) arches=(${1:-arm64}) ;;
  all) arches=(arm64 armhf) ;;
  *) echo "usage: tools/ci/cross.sh [arm64|armhf|all]" >&2; exit 2 ;;
esac
triplet() { case $1 in arm64) echo aarch64-linux-gnu ;; armhf) echo arm-linux-gnueabihf ;; esac; }
qemu() { case $1 in arm64) echo qemu-aarch64-static ;; armhf) echo qemu-arm-static ;; esac; }

# Target libraries from Debian multiarch (Eigen, CLI11 and nlohmann-json are arch: all).
pkgs=("${ci_host_packages[@]}" qemu-user-static)
for a in "${arches[@]}"; do
  if ! dpkg --print-foreign-architectures | grep -qx "$a"; then
    [ "$(id -u)" -eq 0 ] && dpkg --add-architecture "$a" || sudo dpkg --add-architecture "$a"
  fi
  pkgs+=("g++-$(triplet "$a")" "libi2c-dev:$a" "libgpiod-dev:$a" "libsystemd-dev:$a" "libtomlplusplus-dev:$a"
         "libgtest-dev:$a" "libgmock-dev:$a" "cyclonedds-dev:$a")
done
ci_install "${pkgs[@]}"

# The build machine's estimator, the reference for tests/cross.
ci_configure "$ci_tree" hardened
cmake --build "$ci_tree" -j2 --target print_attitude
native=$PWD/$ci_tree/tests/cross/print_attitude

# Tests left out under emulation, and why (printed in the verdict):
# - attituded_Load, attituded_Basics, attituded_Faults assert real-time behaviour of the
#   host: zero loop overruns, no gap in the 200 Hz RAW stream, faults raised within timed
#   windows. Under qemu-user (5-10 times slower) on a shared 2-core machine they failed on
#   exactly those timing assertions; they say nothing about the target. The other
#   integration groups (Reload, BadInput, Attitudectl, CheckConfig) run.
# - attituded_OverrunJudge: checks the tests' judge of overruns (a host cyclictest
#   witness against a 100 ms blocking read) in host real time, as above.
# - LinuxI2cBusOpen.GivenCharDeviceThatIsNotI2c_*: expects the kernel's ENOTTY for
#   ioctl(I2C_SLAVE) on /dev/null; qemu-user does not translate the i2c-dev ioctls and
#   answers ENOSYS itself. (The other i2c-dev tests interpose ioctl in the test binary.)
# - robustness_SocketLoad: the same (client churn against max_clients in real time).
# - client_RealDaemon: the Python client (host Python, nothing of the target) against the
#   emulated daemon's 200 Hz streams: no gap in RAW, live delivery, timed stalls; the
#   host timing again. client_Reconnect and the others run.
# - e2e_vm: boots an amd64 VM with the build's binaries: only meaningful natively.
# - calib_cli_Offline: its no-gnuplot case expects attitudectl's own "gnuplot not
#   found"; under qemu-user the spawn reports exit 127 instead (open: see the report).
# - calib_cli_Daemon: records the emulated daemon's 200 Hz RAW stream and judges its
#   gaps by the host's witness (the emulated loop missed 5 periods in 3 s): host timing.
# - ros2_fastdds_daemon: the daemon's DDS received by Fast DDS, whose target libraries
#   the cross tree does not install (fastddsgen and Fast DDS per architecture would add
#   minutes); the wire is the same on every architecture, and the main stage checks it.
exclude='^ros2_fastdds_daemon$|^attituded_(Load|Basics|Faults|OverrunJudge)$|^robustness_SocketLoad$|^client_RealDaemon$|^e2e_vm(_timing)?$|^calib_cli_(Offline|Daemon)$|^LinuxI2cBusOpen\.GivenCharDeviceThatIsNotI2c_'
verdict=()
for a in "${arches[@]}"; do
  t=$(triplet "$a")
  b=build-$a
  t0=$(date +%s)
  # Plain flags: the test suites under -Werror (-Wcast-align bites on armhf only).
  ci_configure "$b" plain -DCMAKE_TOOLCHAIN_FILE=cmake/$t.cmake \
    -DATT_NATIVE_PRINT_ATTITUDE="$native"
  cmake --build "$b" -j2
  t1=$(date +%s)
  python3 tools/ci/foreign_ctest.py "$b" -E "$exclude" -- "$(command -v "$(qemu "$a")")"
  t2=$(date +%s)
  (cd "$b" && rm -f attituded_*.deb && cpack -G DEB >/dev/null)
  deb=$(ls "$b"/attituded_*_"$a".deb)
  dpkg-deb -f "$deb" Architecture | grep -qx "$a"
  dpkg-deb -x "$deb" "$b/deb-root"
  file "$b/deb-root/usr/sbin/attituded" | grep -q "ELF.*$( [ "$a" = arm64 ] && echo 'ARM aarch64' || echo 'ARM, EABI5')"
  rm -rf "$b/deb-root"
  verdict+=("$a: build $((t1 - t0)) s, tests under $(qemu "$a") $((t2 - t1)) s, package $deb")
done

printf 'cross.sh: %s\n' "${verdict[@]}"
echo "cross.sh: excluded under emulation: attituded_Load/Basics/Faults/OverrunJudge, robustness_SocketLoad, client_RealDaemon (host real-time timing)," \
     "e2e_vm and e2e_vm_timing (amd64 VM), calib_cli_Daemon (host timing), calib_cli_Offline (gnuplot spawn under qemu), LinuxI2cBusOpen.GivenCharDeviceThatIsNotI2c_* (qemu-user answers ENOSYS to i2c-dev ioctls)"
echo "cross.sh: all passed for ${arches[*]} in $(( $(date +%s) - start )) s"
