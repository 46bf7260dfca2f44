// SPDX-License-Identifier: MIT
#include "text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace att {

std::string size_limit_text(std::size_t bytes) {
  if (bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0)
    return std::to_string(bytes >> 20) + " MiB";
  if (bytes >= 1024 && bytes % 1024 == 0) return std::to_string(bytes >> 10) + " KiB";
  return std::to_string(bytes) + " bytes";
}

bool read_regular_file(const std::string& path, std::string* text, std::string* error,
                       std::size_t max_bytes) {
  auto fail = [&](const std::string& what) {
    if (error) *error = path + ": " + what;
    return false;
  };
  // O_NONBLOCK: opening a FIFO without writer returns at once instead of waiting.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return fail(std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return fail("not a regular file");
  }
  const auto too_big = [&](unsigned long long size) {
    ::close(fd);
    return fail(std::to_string(size) + " bytes, more than the " + size_limit_text(max_bytes) +
                " limit for this file");
  };
  if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    return too_big(static_cast<unsigned long long>(st.st_size));
  text->clear();
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      return fail(std::string("read error: ") + std::strerror(e));
    }
    if (n == 0) break;
    text->append(buf, static_cast<std::size_t>(n));
    // A file that grows while it is read is held to the same limit.
    if (text->size() > max_bytes) return too_big(text->size());
  }
  ::close(fd);
  return true;
}

}  // namespace att
