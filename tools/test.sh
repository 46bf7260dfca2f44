#!/usr/bin/env bash
# Build everything with warnings as errors and run every test (CTest).
# Installs the Debian packages it needs first. Usage: tools/test.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-test}
start=$(date +%s)

bash tools/deps.sh test

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DATT_WERROR=ON >/dev/null
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2 --timeout 600

echo "tools/test.sh: all tests passed in $(( $(date +%s) - start )) s"
