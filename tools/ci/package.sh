#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Build the amd64 Debian package with CPack (the main stage's tree, build-test), run lintian on it, and, as
# root, install it on this machine, check it and purge it (tests/package/install_test.sh).
# Usage: tools/ci/package.sh    (cross packages: tools/ci/cross.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
. tools/ci/pkg-common.sh
start=$(date +%s)
ci_install "${ci_host_packages[@]}" lintian

ci_build_deb "$ci_tree"
deb=$ci_deb
echo "package.sh: built $deb"
dpkg-deb -I "$deb" | sed -n '/Package:/,$p'

# lintian: errors fail; every tag it prints is explained in docs/packaging.md.
lintian --fail-on error --tag-display-limit 0 "$deb" | tee $ci_tree/lintian.txt
echo "package.sh: lintian: $(grep -c '^E:' $ci_tree/lintian.txt || true) errors, $(grep -c '^W:' $ci_tree/lintian.txt || true) warnings"

bash tests/package/install_test.sh "$deb"
echo "package.sh: all passed in $(( $(date +%s) - start )) s"
