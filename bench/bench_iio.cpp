// SPDX-License-Identifier: MIT
// Cost of one raw-mode read of the IIO driver (sensor.driver = "iio", mode = "raw"): the
// seven in_*_raw files kept open, one pread each, parsed, scaled and turned by the mount
// matrices, against a fake IIO tree in a temporary directory (the syscall and parsing
// floor: on the real kernel each pread also runs the chip driver's register read).
// Beside it, the same seven values read the way libiio's local backend reads an
// attribute (open, read, close per file), the cost the driver's open fds avoid.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "drivers/clock.hpp"
#include "drivers/iio/iio_imu.hpp"
#include "drivers/iio/sysfs.hpp"

namespace {

namespace fs = std::filesystem;

const char* const kChannels[] = {"accel_x",   "accel_y",   "accel_z", "anglvel_x",
                                 "anglvel_y", "anglvel_z", "temp"};

struct Tree {
  fs::path root;
  Tree() {
    char tmpl[] = "/tmp/att-bench-iio-XXXXXX";
    root = ::mkdtemp(tmpl);
    const fs::path d = root / "iio:device0";
    fs::create_directories(d);
    auto put = [&](const std::string& f, const std::string& t) { std::ofstream(d / f) << t; };
    put("name", "mpu6050\n");
    put("in_accel_scale", "0.000598\n");
    put("in_anglvel_scale", "0.001064724\n");
    put("in_temp_offset", "12420\n");
    put("in_temp_scale", "2.941176\n");
    for (const char* c : kChannels) put(std::string("in_") + c + "_raw", "-12345\n");
  }
  ~Tree() { fs::remove_all(root); }
};

void BM_IioRawRead(benchmark::State& state) {
  Tree tree;
  att::ManualClock clock;
  att::iio::IioConfig cfg;
  cfg.devices_dir = tree.root.string();
  cfg.mode = att::iio::Mode::raw;
  att::iio::IioImu imu(clock, cfg);
  if (!imu.init()) {
    state.SkipWithError(std::string(imu.last_error()).c_str());
    return;
  }
  att::SensorBatch batch;
  for (auto _ : state) {
    imu.read(&batch);
    benchmark::DoNotOptimize(batch.samples[0]);
  }
  if (batch.size != 1) state.SkipWithError("no sample");
}
BENCHMARK(BM_IioRawRead);

void BM_IioOpenReadClose(benchmark::State& state) {
  Tree tree;
  std::string paths[7];
  for (int i = 0; i < 7; ++i)
    paths[i] = (tree.root / "iio:device0" / (std::string("in_") + kChannels[i] + "_raw")).string();
  char buf[32];
  for (auto _ : state)
    for (const std::string& p : paths)
      benchmark::DoNotOptimize(att::iio::read_attr(p.c_str(), buf, sizeof buf));
}
BENCHMARK(BM_IioOpenReadClose);

}  // namespace

BENCHMARK_MAIN();
