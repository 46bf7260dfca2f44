#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The amd64 package under systemd as PID 1: builds the .deb as tools/ci/package.sh
# does (build-test, shared with it and the main stage) and runs tests/systemd-vm/run.sh on it (a minimal
# Debian 12 from mmdebstrap, booted under QEMU with i2c-stub and vcan0).
# Exit 0 pass, 1 fail, 77 skipped (qemu or mmdebstrap not installable).
# Usage: tools/ci/systemd-vm.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
. tools/ci/pkg-common.sh
start=$(date +%s)
ci_install "${ci_host_packages[@]}"
ci_build_deb "$ci_tree"
echo "systemd-vm.sh: testing $ci_deb"
rc=0
bash tests/systemd-vm/run.sh "$ci_deb" "$ci_tree/systemd-vm" || rc=$?
echo "systemd-vm.sh: exit $rc after $(( $(date +%s) - start )) s"
exit $rc
