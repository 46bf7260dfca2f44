// SPDX-License-Identifier: MIT
// attitudectl record: the daemon's RAW stream to a raw CSV in the replay format. Rows
// go to a temporary file beside the output, renamed over it only when the recording
// ends (fsync first), so a crash never leaves a half file at the final name.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "csv.hpp"
#include "output_file.hpp"
#include "raw_stream.hpp"

namespace att::ctl {

namespace {

// The row's mag cells: the field, or three empty cells on a row without one; nothing
// when the daemon has no magnetometer. False on a write error.
bool write_mag_cells(std::FILE* f, bool with_mag, const std::optional<MagSample>& mag,
                     std::size_t* fields) {
  if (!with_mag) return true;
  if (!mag) return std::fputs(",,,", f) >= 0;
  ++*fields;
  return std::fprintf(f, ",%.4f,%.4f,%.4f", mag->field_uT.x(), mag->field_uT.y(),
                      mag->field_uT.z()) >= 0;
}

}  // namespace

int run_record(const ClientOptions& c, const RecordOptions& o) {
  if (is_stdout(o.output)) {  // not a file named "-"
    std::cerr << "attitudectl: record: '-' (standard output) is for the offline commands; "
                 "record writes its CSV atomically into a file\n";
    return kExitUsage;
  }
  RawStream raw;
  if (int rc = start_raw_stream(&raw, c.socket, o.rate_hz)) return rc;
  std::string err;
  AtomicFile out;
  if (!out.open(o.output, &err, "part")) {
    std::cerr << "attitudectl: " << err << "\n";
    return 1;
  }
  std::FILE* f = out.stream();
  // With a magnetometer the rows carry its field (empty cells on rows without one).
  const bool with_mag = raw.has_mag();
  std::fprintf(f, "%s\n", with_mag ? kRawCsvMagHeader : kRawCsvHeader);

  const bool tty = isatty(STDERR_FILENO) == 1;
  char rate[48] = "every sample";
  if (raw.rate_hz() > 0) std::snprintf(rate, sizeof rate, "%g Hz", raw.rate_hz());
  std::cerr << "recording RAW at " << rate << " to " << o.output
            << (o.duration_s > 0 ? "" : "; Ctrl-C stops") << "\n";
  const double t0 = monotonic_s();
  double last_print = -1e9, temp_min = INFINITY, temp_max = -INFINITY, temp = NAN;
  std::size_t n = 0;
  int rc = 0;
  int write_errno = 0;  // the first failed write's errno: the disk is full, stop now
  ImuSample s;
  std::optional<MagSample> mag;
  std::size_t fields = 0;
  while (!stop_requested()) {
    const double elapsed = monotonic_s() - t0;
    if (o.duration_s > 0 && elapsed >= o.duration_s) break;
    const auto r = raw.next(200, &s, &mag, &err);
    if (r == RawStream::Next::error) {
      std::cerr << (tty ? "\n" : "") << "attitudectl: " << err << "; recording stopped, keeping "
                << n << " samples\n";
      rc = kExitNoDaemon;
      break;
    }
    if (r == RawStream::Next::sample) {
      if (std::fprintf(f, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f", s.t_s, s.accel_g.x(),
                       s.accel_g.y(), s.accel_g.z(), s.gyro_dps.x(), s.gyro_dps.y(), s.gyro_dps.z(),
                       s.temp_c) < 0 ||
          !write_mag_cells(f, with_mag, mag, &fields) || std::fputc('\n', f) == EOF) {
        write_errno = errno;
        break;
      }
      ++n;
      temp = s.temp_c;
      temp_min = std::min(temp_min, temp);
      temp_max = std::max(temp_max, temp);
    }
    // One updating line on a terminal, a line every 10 s in a log.
    if (elapsed - last_print >= (tty ? 0.25 : 10.0)) {
      last_print = elapsed;
      char buf[200];
      std::snprintf(buf, sizeof buf, "%8.1f s  %9zu samples  %7.2f °C  seq gaps %zu", elapsed, n,
                    temp, raw.gaps().gaps);
      std::cerr << (tty ? "\r" : "") << buf << (tty ? "\033[K" : "\n") << std::flush;
    }
  }
  if (tty) std::cerr << "\n";
  if (write_errno == 0 && std::fflush(f) != 0) write_errno = errno;
  if (write_errno != 0 || std::ferror(f)) {
    std::cerr << "attitudectl: write " << out.temp_path() << ": "
              << (write_errno ? std::strerror(write_errno) : "write error") << "; " << o.output
              << " not written\n";
    return 1;  // the AtomicFile removes the partial file
  }
  if (n == 0) {
    std::cerr << "attitudectl: no RAW samples received; " << o.output << " not written\n";
    return rc ? rc : 1;
  }
  if (!out.commit(&err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return 1;
  }
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "record: %zu samples in %.1f s, %.2f..%.2f °C, %zu seq gap(s) (~%llu samples missed)", n,
      monotonic_s() - t0, temp_min, temp_max, raw.gaps().gaps,
      static_cast<unsigned long long>(raw.gaps().missing));
  std::cerr << buf;
  if (with_mag) std::cerr << ", " << fields << " magnetometer fields";
  std::cerr << "; wrote " << o.output << "\n";
  if (raw.gaps().gaps)
    std::cerr << "attitudectl: warning: the RAW stream had gaps (slow client or daemon restart); "
                 "see stats socket.dropped_messages and loop.stream_overruns\n";
  if (raw.skipped())
    std::cerr << "attitudectl: warning: " << raw.skipped()
              << " RAW lines without numeric values skipped\n";
  return rc;
}

}  // namespace att::ctl
