#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Static analysis of the project's own code (daemon/, drivers/, tools/):
#   clang-tidy-14 with the checked-in .clang-tidy (every finding an error),
#   cppcheck (warning, performance, portability; --error-exitcode), and the SPDX line
#   of every source file (tools/ci/spdx.py).
# Uses compile_commands.json of a clang configure in build-tidy (nothing is compiled).
# Usage: tools/ci/static-analysis.sh [--format] [build-dir]
#   --format  also check clang-format-14 (.clang-format) on the C++ sources (tools/test.sh
#             passes it; the tree is formatted).
set -euo pipefail
cd "$(dirname "$0")/../.."
format=0
if [ "${1:-}" = --format ]; then format=1; shift; fi
build=${1:-build-tidy}
start=$(date +%s)

bash tools/deps.sh build
bash tools/ci/ensure-packages.sh clang-14 clang-tidy-14 clang-tools-14 clang-format-14 cppcheck

CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DATT_BUILD_TESTS=OFF -DATT_BUILD_BENCH=OFF >/dev/null
# The ROS 2 output includes the C types Cyclone's idlc generates: made first. Generated
# files (under the build tree) are not analysed.
cmake --build "$build" --target att_ros2_idl_generate >/dev/null
status=0

# clang-tidy: every translation unit of daemon/, drivers/, tools/ in the database.
files=$(python3 -c '
import json, sys
root = __import__("os").path.abspath(sys.argv[1]) + "/"
for e in json.load(open(sys.argv[1] + "/compile_commands.json")):
    f = e["file"]
    if any("/%s/" % d in f for d in ("daemon", "drivers", "tools")) and not f.startswith(root):
        print(f)' "$build" | sort -u)
echo "static-analysis.sh: clang-tidy on $(wc -w <<<"$files") files"
if ! run-clang-tidy-14 -p "$build" -j "${TIDY_JOBS:-2}" -quiet $files >"$build/clang-tidy.log" 2>&1; then
  grep -E "(warning|error):" "$build/clang-tidy.log" | sort -u | head -100 >&2
  echo "static-analysis.sh: clang-tidy FAILED (full log $build/clang-tidy.log)" >&2
  status=1
else
  echo "static-analysis.sh: clang-tidy clean"
fi

# cppcheck: the same translation units (a filtered copy of the database); headers from
# -isystem paths (Eigen, toml++, nlohmann) are not analysed.
python3 -c '
import json, sys
root = __import__("os").path.abspath(sys.argv[1]) + "/"
db = [e for e in json.load(open(sys.argv[1] + "/compile_commands.json"))
      if any("/%s/" % d in e["file"] for d in ("daemon", "drivers", "tools"))
      and not e["file"].startswith(root)]
json.dump(db, open(sys.argv[1] + "/compile_commands.own.json", "w"))' "$build"
if ! cppcheck --project="$build/compile_commands.own.json" --std=c++20 -j 2 --quiet \
       --enable=warning,performance,portability --inline-suppr --error-exitcode=1 \
       --suppress=missingIncludeSystem --suppress='*:/usr/*' \
       >"$build/cppcheck.log" 2>&1; then
  cat "$build/cppcheck.log" >&2
  echo "static-analysis.sh: cppcheck FAILED" >&2
  status=1
else
  echo "static-analysis.sh: cppcheck clean"
fi

# Licence: every source file carries its SPDX line (a new file without one fails here).
if python3 tools/ci/spdx.py; then :; else status=1; fi

if [ $format -eq 1 ]; then
  if git ls-files '*.cpp' '*.hpp' | xargs clang-format-14 --dry-run --Werror >"$build/format.log" 2>&1; then
    echo "static-analysis.sh: clang-format clean"
  else
    grep -E "error:" "$build/format.log" | cut -d: -f1 | sort -u | head -50 >&2
    echo "static-analysis.sh: clang-format FAILED (run clang-format-14 -i on those files)" >&2
    status=1
  fi
fi

dur=$(( $(date +%s) - start ))
if [ $status -ne 0 ]; then echo "tools/ci/static-analysis.sh: FAILED after ${dur} s" >&2; exit 1; fi
echo "tools/ci/static-analysis.sh: clean in ${dur} s"
