// SPDX-License-Identifier: MIT
#pragma once
// The pieces of the kernel's IIO sysfs ABI (Documentation/ABI/testing/sysfs-bus-iio) the
// IIO driver reads, as small pure functions over fixed buffers: no allocation, so that the
// driver may call them again from the real-time loop when it re-opens a device.
//
//   in_<type>_<axis>_raw        integer counts
//   in_<type>[_<axis>]_scale    units per count: m/s^2 (accel), rad/s (anglvel), milli degC (temp)
//   in_<type>[_<axis>]_offset   counts added before the scale (default 0)
//   in_<type>_mount_matrix      "a, b, c; d, e, f; g, h, i": rows, sensor frame -> device frame
//   scan_elements/in_*_type     "[be|le]:[s|u]bits/storagebits[Xrepeat]>>shift"
#include <array>
#include <cstddef>
#include <cstdint>

namespace att::iio {

inline constexpr std::size_t kPathMax = 384;  // bytes of a sysfs path, with its NUL

// One scan element's byte layout (in_*_type).
struct ScanType {
  bool big_endian = false;
  bool is_signed = false;
  unsigned bits = 0;          // bits the value has
  unsigned storage_bits = 0;  // bits it occupies in the scan: 8, 16, 32 or 64
  unsigned shift = 0;         // right shift before masking to `bits`
  std::size_t bytes() const { return storage_bits / 8; }
};

// Parses in_*_type. False on any other shape (a repeat count other than 1 is refused:
// no IMU channel uses it).
bool parse_scan_type(const char* text, ScanType* out);

// The value of one element whose storage starts at p.
std::int64_t decode_element(const ScanType& t, const std::uint8_t* p);

// Parses a mount matrix, row-major into m. False unless nine finite numbers in the ABI's
// "x, y, z; x, y, z; x, y, z" shape.
bool parse_mount_matrix(const char* text, std::array<double, 9>* m);

// A sysfs number: optional whitespace, the number, optional whitespace (the newline).
bool parse_double(const char* text, double* out);
bool parse_int(const char* text, std::int64_t* out);

// Reads a small attribute file whole (NUL-terminated, trailing newline removed) into buf.
// The number of bytes, or -errno (-ENODATA for an empty file).
long read_attr(const char* path, char* buf, std::size_t n);
// As read_attr() on an open fd, from offset 0 (pread): the raw channels' fast path.
long pread_attr(int fd, char* buf, std::size_t n);
// Writes text to an attribute (open O_WRONLY|O_TRUNC, write, close). 0 or -errno.
int write_attr(const char* path, const char* text);

// snprintf of "dir/name" into out; false when it does not fit.
bool join_path(char* out, std::size_t n, const char* dir, const char* name);

}  // namespace att::iio
