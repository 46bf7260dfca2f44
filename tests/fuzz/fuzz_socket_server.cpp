// SPDX-License-Identifier: MIT
// The socket server (daemon/io/socket_server.hpp) end to end over a real Unix socket:
// the input is what one client sends (split into writes at each 0xFF byte, so line
// framing across reads is exercised), with a published sample between writes.
// Properties: never crashes; every line the server sends is a JSON object with a
// "class"; the connection is closed once the client has closed and all its clients go.
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "socket_server.hpp"

namespace {

struct Fixture {
  std::string dir;
  std::unique_ptr<att::io::SocketServer> server;
  att::io::AttitudeSnapshot snap;

  Fixture() {
    char tmpl[] = "/tmp/fuzz-socket-XXXXXX";
    if (!mkdtemp(tmpl)) std::abort();
    dir = tmpl;
    att::io::SocketServerParams p;
    p.path = dir + "/s.sock";
    p.send_buffer_bytes = 4096;
    att::io::SocketServerCallbacks cb;
    cb.reload = [](att::io::ReloadDone done) {
      done(att::io::ReloadResult{false, "reload refused (fuzz)", {}});
    };
    server = std::make_unique<att::io::SocketServer>(p, std::move(cb));
    if (!server->ok()) std::abort();
    server->add_stats_section("loop", [] { return nlohmann::json{{"ticks", 1}}; });
  }

  int connect_client() const {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string path = dir + "/s.sock";
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) std::abort();
    return fd;
  }

  void tick() {
    ++snap.seq;
    snap.t_s += 0.005;
    server->on_sample(snap);
  }
};

// Every complete line is a JSON object with a string "class".
void check_lines(std::string* got) {
  std::size_t nl;
  while ((nl = got->find('\n')) != std::string::npos) {
    const auto j = nlohmann::json::parse(got->substr(0, nl), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("class") || !j["class"].is_string())
      std::abort();
    got->erase(0, nl + 1);
  }
}

void drain(int fd, std::string* got, bool* eof) {
  char buf[8192];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      got->append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0 || (n < 0 && errno == ECONNRESET)) *eof = true;
    break;
  }
  check_lines(got);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fx;
  const int fd = fx.connect_client();
  std::string got;
  bool eof = false;
  std::size_t pos = 0;
  while (pos < size && !eof) {
    const void* stop = std::memchr(data + pos, 0xFF, size - pos);
    const std::size_t end =
        stop ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(stop) - data) : size;
    std::size_t off = pos;
    while (off < end && !eof) {  // the server reads in between, so this never blocks
      const ssize_t n = ::send(fd, data + off, end - off, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0)
        off += static_cast<std::size_t>(n);
      else if (n < 0 && errno != EAGAIN)
        eof = true;
      fx.server->poll(0);
      drain(fd, &got, &eof);
    }
    fx.tick();
    fx.server->poll(0);
    drain(fd, &got, &eof);
    pos = end + 1;
  }
  ::shutdown(fd, SHUT_WR);
  for (int i = 0; i < 100 && !eof; ++i) {
    fx.server->poll(i == 0 ? 0 : 1);
    drain(fd, &got, &eof);
  }
  if (!eof) std::abort();          // the server must close a connection whose peer closed
  if (!got.empty()) std::abort();  // lines are never cut (proto: slow clients)
  ::close(fd);
  for (int i = 0; i < 100 && fx.server->clients() != 0; ++i) fx.server->poll(1);
  if (fx.server->clients() != 0) std::abort();
  return 0;
}
