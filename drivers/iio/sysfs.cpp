// SPDX-License-Identifier: MIT
#include "sysfs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace att::iio {
namespace {

const char* skip_space(const char* p) {
  while (*p == ' ' || *p == '\t' || *p == '\n') ++p;
  return p;
}

// An unsigned decimal at *p, advancing it; false when there is none.
bool take_uint(const char** p, unsigned* out) {
  if (**p < '0' || **p > '9') return false;
  char* end = nullptr;
  const unsigned long v = std::strtoul(*p, &end, 10);
  if (v > 1024) return false;
  *out = static_cast<unsigned>(v);
  *p = end;
  return true;
}

long trim_read(long got, char* buf) {
  if (got <= 0) return got == 0 ? -ENODATA : got;
  while (got > 0 && (buf[got - 1] == '\n' || buf[got - 1] == ' ')) --got;
  buf[got] = '\0';
  return got == 0 ? -ENODATA : got;
}

}  // namespace

bool parse_scan_type(const char* text, ScanType* out) {
  ScanType t;
  const char* p = skip_space(text);
  if (std::strncmp(p, "be:", 3) == 0)
    t.big_endian = true;
  else if (std::strncmp(p, "le:", 3) != 0)
    return false;
  p += 3;
  if (*p == 's')
    t.is_signed = true;
  else if (*p != 'u')
    return false;
  ++p;
  if (!take_uint(&p, &t.bits) || *p++ != '/' || !take_uint(&p, &t.storage_bits)) return false;
  if (*p == 'X') {
    ++p;
    unsigned repeat = 0;
    if (!take_uint(&p, &repeat) || repeat != 1) return false;
  }
  if (p[0] != '>' || p[1] != '>') return false;
  p += 2;
  if (!take_uint(&p, &t.shift) || *skip_space(p) != '\0') return false;
  const unsigned sb = t.storage_bits;
  if (sb != 8 && sb != 16 && sb != 32 && sb != 64) return false;
  if (t.bits == 0 || t.bits + t.shift > sb) return false;
  *out = t;
  return true;
}

std::int64_t decode_element(const ScanType& t, const std::uint8_t* p) {
  const std::size_t n = t.bytes();
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t b = t.big_endian ? p[i] : p[n - 1 - i];
    v = (v << 8) | b;
  }
  v >>= t.shift;
  if (t.bits < 64) {
    const std::uint64_t mask = (std::uint64_t{1} << t.bits) - 1;
    v &= mask;
    if (t.is_signed && (v >> (t.bits - 1)) != 0) v |= ~mask;  // sign-extend
  }
  return static_cast<std::int64_t>(v);
}

bool parse_double(const char* text, double* out) {
  const char* p = skip_space(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(p, &end);
  if (end == p || errno == ERANGE || !std::isfinite(v) || *skip_space(end) != '\0') return false;
  *out = v;
  return true;
}

bool parse_int(const char* text, std::int64_t* out) {
  const char* p = skip_space(text);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(p, &end, 10);
  if (end == p || errno == ERANGE || *skip_space(end) != '\0') return false;
  *out = v;
  return true;
}

bool parse_mount_matrix(const char* text, std::array<double, 9>* m) {
  std::array<double, 9> v{};
  const char* p = skip_space(text);
  for (std::size_t i = 0; i < 9; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(p, &end);
    if (end == p || !std::isfinite(v[i])) return false;
    p = skip_space(end);
    const char want = i == 8 ? '\0' : (i % 3 == 2 ? ';' : ',');
    if (*p != want) return false;
    if (want != '\0') p = skip_space(p + 1);
  }
  *m = v;
  return true;
}

long read_attr(const char* path, char* buf, std::size_t n) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -errno;
  const long got = pread_attr(fd, buf, n);
  ::close(fd);
  return got;
}

long pread_attr(int fd, char* buf, std::size_t n) {
  if (n == 0) return -EINVAL;
  const ssize_t got = ::pread(fd, buf, n - 1, 0);
  if (got < 0) return -errno;
  return trim_read(static_cast<long>(got), buf);
}

int write_attr(const char* path, const char* text) {
  const int fd = ::open(path, O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) return -errno;
  const std::size_t len = std::strlen(text);
  const ssize_t put = ::write(fd, text, len);
  const int err = put < 0 ? errno : 0;
  ::close(fd);
  if (put < 0) return -err;
  return static_cast<std::size_t>(put) == len ? 0 : -EIO;
}

bool join_path(char* out, std::size_t n, const char* dir, const char* name) {
  const int w = std::snprintf(out, n, "%s/%s", dir, name);
  return w > 0 && static_cast<std::size_t>(w) < n;
}

}  // namespace att::iio
