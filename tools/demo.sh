#!/usr/bin/env bash
# The main job: build attitudectl and replay a bundled real MPU-6050 recording through
# the daemon's pipeline, printing attitude twice a second of recording time.
# Installs the Debian packages it needs first. Usage: tools/demo.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bash tools/deps.sh build
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DATT_BUILD_TESTS=OFF -DATT_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j2 --target attitudectl >/dev/null
echo "replaying tests/data/mpu6050-roll-and-tilt.csv (real MPU-6050, moved by hand)"
printf '%8s %8s %8s %8s  %s\n' t_s roll_deg pitch_deg yaw_deg flags
"$build/tools/attitudectl/attitudectl" replay --input tests/data/mpu6050-roll-and-tilt.csv \
  --output - --config tests/data/mpu6050-roll-and-tilt.toml |
  awk -F, 'NR > 1 && $1 >= next_t { printf "%8.2f %8.1f %8.1f %8.1f  %s\n", $1, $2, $3, $4, $5; next_t = $1 + 0.5 }'
