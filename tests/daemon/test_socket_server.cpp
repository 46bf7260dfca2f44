// SPDX-License-Identifier: MIT
// SocketServer in-process over a real Unix socket: expectations come from
// proto/socket-protocol.md (line format, classes, field names, limits), the snapshot
// time base is synthetic (200 Hz loop), and the client side uses plain syscalls.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "euler_quat.hpp"
#include "flag_names.hpp"
#include "socket_server.hpp"

namespace att::io {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kLoopDt = 0.005;  // 200 Hz

AttitudeSnapshot snap(std::uint64_t seq) {
  AttitudeSnapshot s;
  s.seq = seq;
  s.t_s = 1000.0 + static_cast<double>(seq) * kLoopDt;
  s.dt_s = kLoopDt;
  s.q_nb = test::quat_from_euler_deg(1.5, -2.25, 90.125);
  s.rate_dps = {0.5, -0.25, 3.0};
  s.accel_g = {0.01, 0.02, -0.99};
  s.temp_c = 31.5;
  s.flags = kFlagAccelRejected | kFlagAtRest;
  s.raw_accel_g = {0.1, 0.2, -1.1};
  s.raw_gyro_dps = {-1.5, 2.5, 0.75};
  return s;
}

int connect_to(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ADD_FAILURE() << "connect " << path << ": " << std::strerror(errno);
  }
  return fd;
}

// Connects with the effective uid `uid` (the server reads it with SO_PEERCRED). Linux
// keeps credentials per thread and the raw syscall changes only the calling one, so a
// short-lived thread connects as that user while the test stays root.
int connect_as(unsigned uid, const std::string& path) {
  int fd = -1;
  std::thread t([&] {
    if (::syscall(SYS_setresuid, -1, uid, -1) != 0) {
      ADD_FAILURE() << "setresuid: " << std::strerror(errno);
      return;
    }
    fd = connect_to(path);
  });
  t.join();
  return fd;
}

void write_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::send(fd, data.data(), data.size(), MSG_NOSIGNAL);
    if (n <= 0) {
      ADD_FAILURE() << "send: " << std::strerror(errno);
      return;
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

// Client side of one connection: buffers bytes, hands out whole lines.
struct Peer {
  explicit Peer(int fd_in) : fd(fd_in) {}
  int fd = -1;
  std::string buf;
  bool eof = false;

  // Reads what is there now (non-blocking). Returns complete lines.
  std::vector<std::string> drain() {
    char tmp[65536];
    for (;;) {
      const ssize_t n = ::recv(fd, tmp, sizeof tmp, MSG_DONTWAIT);
      if (n > 0) {
        buf.append(tmp, static_cast<std::size_t>(n));
        continue;
      }
      if (n == 0) eof = true;
      break;
    }
    std::vector<std::string> lines;
    std::size_t nl;
    while ((nl = buf.find('\n')) != std::string::npos) {
      lines.push_back(buf.substr(0, nl));
      buf.erase(0, nl + 1);
    }
    return lines;
  }
};

class SocketServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/att_io_test_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    params_.path = dir_ + "/attituded.sock";
  }
  void TearDown() override {
    for (auto& p : peers_) {
      if (p.fd >= 0) ::close(p.fd);
    }
    server_.reset();
    ::unlink(params_.path.c_str());
    ::rmdir(dir_.c_str());
  }

  void start(SocketServerCallbacks cb = {}) {
    server_ = std::make_unique<SocketServer>(params_, std::move(cb));
    ASSERT_TRUE(server_->ok()) << server_->error();
  }

  // Peers of other uids need root, and a socket they may reach.
  bool can_connect_as_others() {
    if (::geteuid() != 0) return false;
    ::chmod(dir_.c_str(), 0755);
    ::chmod(params_.path.c_str(), 0666);
    return true;
  }

  // Connects (as root when uid is 0, or the test's user) and returns the peer index;
  // the VERSION line is consumed and checked.
  std::size_t connect_peer(bool expect_version = true, unsigned uid = 0) {
    peers_.push_back(Peer(uid != 0 ? connect_as(uid, params_.path) : connect_to(params_.path)));
    const std::size_t i = peers_.size() - 1;
    if (expect_version) {
      const json v = next(i);
      EXPECT_EQ(v.value("class", ""), "VERSION");
    }
    return i;
  }

  // Polls the server until peer i has a line (or 2 s pass).
  json next(std::size_t i) {
    const auto deadline = Clock::now() + std::chrono::seconds(2);
    while (Clock::now() < deadline) {
      server_->poll(1);
      if (pending_[i].empty()) {
        for (auto& l : peers_[i].drain()) pending_[i].push_back(std::move(l));
      }
      if (!pending_[i].empty()) {
        std::string line = pending_[i].front();
        pending_[i].erase(pending_[i].begin());
        json j = json::parse(line, nullptr, false);
        EXPECT_FALSE(j.is_discarded()) << "not JSON: " << line;
        return j;
      }
      if (peers_[i].eof) break;
    }
    ADD_FAILURE() << "no line for peer " << i;
    return json{};
  }

  // Polls until peer i sees EOF (server closed it).
  bool closed_by_server(std::size_t i) {
    const auto deadline = Clock::now() + std::chrono::seconds(2);
    while (Clock::now() < deadline && !peers_[i].eof) {
      server_->poll(1);
      for (auto& l : peers_[i].drain()) pending_[i].push_back(std::move(l));
    }
    return peers_[i].eof;
  }

  json command(std::size_t i, std::string_view line) {
    write_all(peers_[i].fd, std::string(line) + "\n");
    return next(i);
  }

  // Runs `seconds` of the 200 Hz loop; returns the lines each peer got, by class.
  std::vector<std::vector<json>> run(double seconds, std::uint64_t* seq) {
    std::vector<std::vector<json>> got(peers_.size());
    const int n = static_cast<int>(seconds / kLoopDt + 0.5);
    for (int k = 0; k < n; ++k) {
      server_->on_sample(snap(++*seq));
      server_->poll(0);
      collect(&got);
    }
    for (int k = 0; k < 5; ++k) {  // let the tail arrive
      server_->poll(1);
      collect(&got);
    }
    return got;
  }

  void collect(std::vector<std::vector<json>>* got) {
    for (std::size_t i = 0; i < peers_.size(); ++i) {
      for (auto& l : peers_[i].drain()) (*got)[i].push_back(json::parse(l, nullptr, false));
    }
  }

  static int count_class(const std::vector<json>& lines, const char* cls) {
    int n = 0;
    for (const auto& j : lines) n += (j.is_object() && j.value("class", "") == cls) ? 1 : 0;
    return n;
  }

  std::string dir_;
  SocketServerParams params_;
  std::unique_ptr<SocketServer> server_;
  std::vector<Peer> peers_;
  std::vector<std::string> pending_[8];
};

TEST_F(SocketServerTest, VersionOnConnect) {
  start();
  peers_.push_back(Peer(connect_to(params_.path)));
  const json v = next(0);
  EXPECT_EQ(v.at("class"), "VERSION");
  EXPECT_EQ(v.at("release"), ATT_PROJECT_VERSION);
  EXPECT_EQ(v.at("proto"), 1);
  EXPECT_EQ(server_->clients(), 1u);
  EXPECT_EQ(server_->counters().connects, 1u);
}

TEST_F(SocketServerTest, SocketFileModeAndRemovalAtStop) {
  params_.mode = 0600;
  start();
  struct stat st {};
  ASSERT_EQ(::lstat(params_.path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  server_->stop();
  EXPECT_NE(::lstat(params_.path.c_str(), &st), 0);
}

TEST_F(SocketServerTest, DefaultModeIs0660) {
  start();
  struct stat st {};
  ASSERT_EQ(::lstat(params_.path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

TEST_F(SocketServerTest, StaleSocketIsReplacedLiveOneAndRegularFileAreNot) {
  {  // a socket file left behind by a dead server
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, params_.path.c_str(), params_.path.size());
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);
  }
  start();
  connect_peer();
  SocketServer second(params_);  // the first one is alive there
  EXPECT_FALSE(second.ok());
  EXPECT_NE(second.error().find("another server"), std::string::npos) << second.error();
  server_.reset();
  ASSERT_EQ(::close(::creat(params_.path.c_str(), 0600)), 0);
  SocketServer third(params_);
  EXPECT_FALSE(third.ok());
  EXPECT_NE(third.error().find("not a socket"), std::string::npos) << third.error();
}

TEST_F(SocketServerTest, AdoptsAListeningFd) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, params_.path.c_str(), params_.path.size());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 4), 0);
  server_ = std::make_unique<SocketServer>(fd, params_);
  ASSERT_TRUE(server_->ok()) << server_->error();
  connect_peer();
  server_->stop();
  struct stat st {};
  EXPECT_EQ(::lstat(params_.path.c_str(), &st), 0) << "adopted socket file is systemd's";
  SocketServer bad(-1, params_);
  EXPECT_FALSE(bad.ok());
}

TEST_F(SocketServerTest, GetReturnsTheLatestAttitude) {
  start();
  const auto c = connect_peer();
  const json none = command(c, R"({"cmd":"get"})");
  EXPECT_EQ(none.at("class"), "ERROR");
  server_->on_sample(snap(7));
  const json a = command(c, R"({"cmd":"get"})");
  const AttitudeSnapshot s = snap(7);
  EXPECT_EQ(a.at("class"), "ATTITUDE");
  EXPECT_EQ(a.at("seq"), 7);
  EXPECT_DOUBLE_EQ(a.at("t").get<double>(), s.t_s);
  // Euler angles from the snapshot's quaternion: within 1e-9 deg of those it was made of.
  EXPECT_NEAR(a.at("roll").get<double>(), 1.5, 1e-9);
  EXPECT_NEAR(a.at("pitch").get<double>(), -2.25, 1e-9);
  EXPECT_NEAR(a.at("yaw").get<double>(), 90.125, 1e-9);
  EXPECT_EQ(a.at("rate"), json::parse("[0.5,-0.25,3.0]"));
  EXPECT_EQ(a.at("accel"), json::parse("[0.01,0.02,-0.99]"));
  EXPECT_DOUBLE_EQ(a.at("temp").get<double>(), 31.5);
  EXPECT_DOUBLE_EQ(a.at("dt").get<double>(), 0.005);
  EXPECT_EQ(a.at("flags"), json::parse(R"(["accel_rejected","at_rest"])"));
}

TEST_F(SocketServerTest, SeveralCommandsInOneWriteAnsweredInOrder) {
  start();
  const auto c = connect_peer();
  server_->on_sample(snap(1));
  write_all(peers_[c].fd, "{\"cmd\":\"get\"}\n\n{\"cmd\":\"stats\"}\r\n{\"cmd\":\"get\"}\n");
  EXPECT_EQ(next(c).at("class"), "ATTITUDE");
  EXPECT_EQ(next(c).at("class"), "STATS");
  EXPECT_EQ(next(c).at("class"), "ATTITUDE");
}

TEST_F(SocketServerTest, WatchStreamsAtTheRequestedRateThenStops) {
  start();
  const auto c = connect_peer();
  const json ack = command(c, R"({"cmd":"watch","rate_hz":50})");
  EXPECT_EQ(ack.at("class"), "WATCH");
  EXPECT_EQ(ack.at("attitude").at("enable"), true);
  EXPECT_DOUBLE_EQ(ack.at("attitude").at("rate_hz").get<double>(), 50.0);
  std::uint64_t seq = 0;
  auto got = run(4.0, &seq);  // 4 s of loop time at 200 Hz
  const int n = count_class(got[c], "ATTITUDE");
  EXPECT_NEAR(n, 200, 20) << "50 Hz for 4 s, +-10 %";
  // Successive lines are 4 loop ticks apart (decimation by seq/time from the latest).
  std::vector<std::uint64_t> seqs;
  for (const auto& j : got[c]) seqs.push_back(j.at("seq").get<std::uint64_t>());
  for (std::size_t k = 1; k < seqs.size(); ++k) EXPECT_EQ(seqs[k] - seqs[k - 1], 4u);

  EXPECT_EQ(command(c, R"({"cmd":"watch","enable":false})").at("attitude").at("enable"), false);
  got = run(1.0, &seq);
  EXPECT_EQ(got[c].size(), 0u);
}

TEST_F(SocketServerTest, NextOutputDueIsTheEarliestStreamOfAnyClient) {
  start();
  EXPECT_EQ(server_->next_output_due_s(), HUGE_VAL);  // nobody connected
  const auto a = connect_peer();
  const auto b = connect_peer();
  server_->poll(10);
  EXPECT_EQ(server_->next_output_due_s(), HUGE_VAL);  // connected, no stream on
  command(a, R"({"cmd":"watch","rate_hz":10})");
  EXPECT_EQ(server_->next_output_due_s(), -HUGE_VAL);  // the first sample goes out
  server_->on_sample(snap(1));                         // t = 1000.005
  EXPECT_DOUBLE_EQ(server_->next_output_due_s(), 1000.005 + 0.1);
  command(b, R"({"cmd":"raw","rate_hz":40})");
  server_->on_sample(snap(2));  // b's first RAW: its next at 1000.010 + 0.025
  EXPECT_DOUBLE_EQ(server_->next_output_due_s(), 1000.010 + 0.025);
  command(b, R"({"cmd":"raw","enable":false})");
  EXPECT_DOUBLE_EQ(server_->next_output_due_s(), 1000.005 + 0.1);
}

TEST_F(SocketServerTest, WatchRateIsCappedAtTheLoopRate) {
  start();
  const auto c = connect_peer();
  const json ack = command(c, R"({"cmd":"watch","rate_hz":5000})");
  EXPECT_DOUBLE_EQ(ack.at("attitude").at("rate_hz").get<double>(), 200.0);
  std::uint64_t seq = 0;
  EXPECT_EQ(count_class(run(1.0, &seq)[c], "ATTITUDE"), 200);
}

TEST_F(SocketServerTest, RawStreamsChipFrameValues) {
  start();
  const auto c = connect_peer();
  EXPECT_EQ(command(c, R"({"cmd":"raw","rate_hz":100})").at("raw").at("enable"), true);
  std::uint64_t seq = 0;
  auto got = run(2.0, &seq);
  EXPECT_NEAR(count_class(got[c], "RAW"), 200, 20);
  EXPECT_EQ(count_class(got[c], "ATTITUDE"), 0);
  ASSERT_FALSE(got[c].empty());
  const json& r = got[c].front();
  EXPECT_EQ(r.at("accel"), json::parse("[0.1,0.2,-1.1]"));
  EXPECT_EQ(r.at("gyro"), json::parse("[-1.5,2.5,0.75]"));
  EXPECT_DOUBLE_EQ(r.at("temp").get<double>(), 31.5);
  EXPECT_TRUE(r.contains("t"));
  EXPECT_TRUE(r.contains("seq"));

  // No rate: every sample, none lost.
  command(c, R"({"cmd":"raw"})");
  got = run(1.0, &seq);
  EXPECT_EQ(count_class(got[c], "RAW"), 200);
  command(c, R"({"cmd":"raw","enable":false})");
  EXPECT_EQ(run(0.5, &seq)[c].size(), 0u);
}

TEST_F(SocketServerTest, ABatchOfSamplesGoesOutAtItsEndInOrder) {
  // ATTITUDE and RAW of three samples drained at once: nothing reaches the client until
  // end_of_samples(), then all six lines in seq order, ATTITUDE before RAW per sample.
  start();
  const auto c = connect_peer();
  command(c, R"({"cmd":"watch","rate_hz":200})");
  command(c, R"({"cmd":"raw","rate_hz":200})");
  for (std::uint64_t k = 1; k <= 3; ++k) server_->on_sample(snap(k));
  EXPECT_TRUE(peers_[c].drain().empty());
  server_->end_of_samples();
  std::vector<std::string> lines;
  for (int k = 0; k < 100 && lines.size() < 6; ++k) {
    for (auto& l : peers_[c].drain()) lines.push_back(std::move(l));
  }
  ASSERT_EQ(lines.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    const json j = json::parse(lines[i]);
    EXPECT_EQ(j.at("class"), i % 2 == 0 ? "ATTITUDE" : "RAW") << i;
    EXPECT_EQ(j.at("seq"), i / 2 + 1) << i;
  }
}

TEST_F(SocketServerTest, ABatchBeyondTheBacklogCapIsOfferedToTheKernelNotDropped) {
  // 40 samples (about 13 KB of ATTITUDE) in one batch, backlog cap 4096 bytes, a client
  // whose kernel buffer has room: each time the queue would pass the cap it goes to the
  // kernel, so all 40 arrive and none is counted dropped.
  params_.send_buffer_bytes = 4096;
  start();
  const auto c = connect_peer();
  command(c, R"({"cmd":"watch","rate_hz":200})");
  for (std::uint64_t k = 1; k <= 40; ++k) server_->on_sample(snap(k));
  server_->end_of_samples();
  std::size_t got = 0;
  for (int k = 0; k < 100 && got < 40; ++k) got += peers_[c].drain().size();
  EXPECT_EQ(got, 40u);
  EXPECT_EQ(server_->counters().dropped_messages, 0u);
}

TEST_F(SocketServerTest, StatsCarriesSectionsAndClientCounters) {
  start();
  server_->add_stats_section("loop", [] { return json{{"rate_hz", 200.0}, {"overruns", 3}}; });
  server_->add_stats_section("can", [] { return json{{"state", "down"}}; });
  server_->add_stats_section("socket", [this] { return server_->stats_json(); });
  const auto c = connect_peer();
  connect_peer();
  const json s = command(c, R"({"cmd":"stats"})");
  EXPECT_EQ(s.at("class"), "STATS");
  EXPECT_EQ(s.at("loop").at("overruns"), 3);
  EXPECT_EQ(s.at("can").at("state"), "down");
  const json& sock = s.at("socket");
  EXPECT_EQ(sock.at("clients"), 2);
  EXPECT_EQ(sock.at("connects"), 2);
  EXPECT_EQ(sock.at("dropped_messages"), 0);
  EXPECT_EQ(sock.at("errors"), 0);
}

TEST_F(SocketServerTest, ThrowingStatsSectionIsAnErrorNotACrash) {
  start();
  server_->add_stats_section("bad", []() -> json { throw std::runtime_error("boom"); });
  const auto c = connect_peer();
  const json e = command(c, R"({"cmd":"stats"})");
  EXPECT_EQ(e.at("class"), "ERROR");
  EXPECT_EQ(command(c, R"({"cmd":"watch","enable":false})").at("class"), "WATCH");
}

TEST_F(SocketServerTest, ReloadOkAndError) {
  int calls = 0;
  ReloadResult next_result{true, "", {}};
  SocketServerCallbacks cb;
  cb.reload = [&](ReloadDone done) {
    ++calls;
    done(next_result);
  };
  start(cb);
  const auto c = connect_peer();
  const json ok = command(c, R"({"cmd":"reload"})");
  EXPECT_EQ(ok.at("class"), "RELOAD");
  EXPECT_EQ(ok.at("ok"), true);
  next_result = ReloadResult{false, "attituded.toml:3: filter.tau_s: must be > 0", {}};
  const json bad = command(c, R"({"cmd":"reload"})");
  EXPECT_EQ(bad.at("class"), "ERROR");
  EXPECT_EQ(bad.at("message"), "attituded.toml:3: filter.tau_s: must be > 0");
  EXPECT_EQ(calls, 2);
}

TEST_F(SocketServerTest, ALaterReloadAnswerKeepsTheRepliesInOrder) {
  // The daemon answers a reload once its files are parsed off the I/O thread: the
  // server serves others meanwhile, and the client's next command waits for the answer.
  ReloadDone pending;
  SocketServerCallbacks cb;
  cb.reload = [&](ReloadDone done) { pending = std::move(done); };
  start(cb);
  const auto a = connect_peer();
  const auto b = connect_peer();
  write_all(peers_[a].fd, "{\"cmd\":\"reload\"}\n{\"cmd\":\"config\"}\n");
  EXPECT_EQ(command(b, R"({"cmd":"config"})").at("class"), "ERROR");  // b is served
  ASSERT_TRUE(pending);
  for (int i = 0; i < 20; ++i) server_->poll(1);
  EXPECT_TRUE(peers_[a].drain().empty()) << "a reply before the reload's answer";
  pending(ReloadResult{false, "tempcal: broken", {}});
  const json r = next(a);
  EXPECT_EQ(r.at("class"), "ERROR");
  EXPECT_EQ(r.at("message"), "tempcal: broken");
  EXPECT_EQ(next(a).at("message"), "config not supported");  // then the waiting command
  // An answer for a client gone meanwhile goes nowhere (under ASan: no use after free).
  pending = {};
  write_all(peers_[b].fd, "{\"cmd\":\"reload\"}\n");
  for (int i = 0; i < 200 && !pending; ++i) server_->poll(1);
  ASSERT_TRUE(pending);
  ::close(peers_[b].fd);
  peers_[b].fd = -1;
  for (int i = 0; i < 20 && server_->clients() > 1; ++i) server_->poll(1);
  EXPECT_EQ(server_->clients(), 1u);
  pending(ReloadResult{});
}

TEST_F(SocketServerTest, ReloadWithoutCallbackIsAnError) {
  start();
  const auto c = connect_peer();
  EXPECT_EQ(command(c, R"({"cmd":"reload"})").at("class"), "ERROR");
}

TEST_F(SocketServerTest, InvalidJsonAndUnknownCommandKeepTheConnection) {
  start();
  const auto c = connect_peer();
  const json e1 = command(c, "this is not json");
  EXPECT_EQ(e1.at("class"), "ERROR");
  EXPECT_TRUE(e1.at("message").is_string());
  const json e2 = command(c, R"({"cmd":"launch"})");
  EXPECT_EQ(e2.at("class"), "ERROR");
  EXPECT_NE(e2.at("message").get<std::string>().find("launch"), std::string::npos);
  server_->on_sample(snap(3));
  EXPECT_EQ(command(c, R"({"cmd":"get"})").at("class"), "ATTITUDE");
  EXPECT_EQ(server_->counters().errors, 2u);
  EXPECT_EQ(server_->clients(), 1u);
}

TEST_F(SocketServerTest, LineOf4KiBIsServedLongerOneClosesAfterError) {
  start();
  const auto c = connect_peer();
  server_->on_sample(snap(1));
  std::string line = R"({"cmd":"get"})";
  line.append(4096 - line.size(), ' ');  // exactly 4 KiB without the '\n'
  EXPECT_EQ(command(c, line).at("class"), "ATTITUDE");

  write_all(peers_[c].fd, std::string(5000, 'x'));  // no newline at all
  const json e = next(c);
  EXPECT_EQ(e.at("class"), "ERROR");
  EXPECT_TRUE(closed_by_server(c));
  EXPECT_EQ(server_->clients(), 0u);
  EXPECT_EQ(server_->counters().overlong_lines, 1u);
}

constexpr unsigned kNobody = 65534;

TEST_F(SocketServerTest, ClientsBeyondMaxClientsGetErrorAndAreClosed) {
  params_.max_clients = 2;
  start();
  if (!can_connect_as_others()) GTEST_SKIP() << "needs root to connect as other users";
  const auto a = connect_peer(true, kNobody);
  const auto b = connect_peer(true, kNobody + 1);
  const auto c = connect_peer(/*expect_version=*/false, kNobody + 2);
  const json e = next(c);
  EXPECT_EQ(e.at("class"), "ERROR");
  EXPECT_EQ(e.at("message"), "too many clients (max_clients 2)");
  EXPECT_TRUE(closed_by_server(c));
  EXPECT_EQ(server_->clients(), 2u);
  EXPECT_EQ(server_->counters().rejected, 1u);
  server_->on_sample(snap(1));
  EXPECT_EQ(command(a, R"({"cmd":"get"})").at("class"), "ATTITUDE");
  EXPECT_EQ(command(b, R"({"cmd":"get"})").at("class"), "ATTITUDE");
  // A slot frees up when a client leaves.
  ::close(peers_[a].fd);
  peers_[a].fd = -1;
  for (int k = 0; k < 5; ++k) server_->poll(1);
  EXPECT_EQ(server_->clients(), 1u);
  connect_peer(true, kNobody);
  EXPECT_EQ(server_->clients(), 2u);
}

TEST_F(SocketServerTest, OneUserCannotTakeEverySlotAndRootAlwaysGetsOne) {
  // max_clients 4, 2 per user: nobody's third connection is refused while slots are
  // free; two other users fill the rest; root (the test's uid, like the daemon's own)
  // still gets an admin slot and its stats.
  params_.max_clients = 4;
  params_.max_clients_per_user = 2;
  start();
  if (!can_connect_as_others()) GTEST_SKIP() << "needs root to connect as other users";
  server_->add_stats_section("socket", [this] { return server_->stats_json(); });
  connect_peer(true, kNobody);
  connect_peer(true, kNobody);
  const auto third = connect_peer(false, kNobody);
  const json e = next(third);
  EXPECT_EQ(e.at("class"), "ERROR");
  EXPECT_EQ(e.at("message"), "too many clients of uid 65534 (max_clients_per_user 2)");
  EXPECT_TRUE(closed_by_server(third));
  connect_peer(true, kNobody - 1);
  connect_peer(true, kNobody - 2);
  const auto full = connect_peer(false, kNobody - 3);
  EXPECT_EQ(next(full).at("message"), "too many clients (max_clients 4)");
  const auto root = connect_peer();
  const json s = command(root, R"({"cmd":"stats"})");
  ASSERT_EQ(s.at("class"), "STATS");
  EXPECT_EQ(s.at("socket").at("clients"), 5);
  EXPECT_EQ(s.at("socket").at("rejected_per_user"), 1);
  EXPECT_EQ(s.at("socket").at("rejected"), 1);
  EXPECT_EQ(s.at("socket").at("per_client").at(0).at("uid"), kNobody);
}

TEST_F(SocketServerTest, IdleClientsAreClosedStreamingAndActiveOnesAreNot) {
  params_.idle_timeout_s = 0.3;
  start();
  const auto idle = connect_peer();
  const auto streaming = connect_peer();
  const auto active = connect_peer();
  command(streaming, R"({"cmd":"watch","rate_hz":1})");
  const auto t0 = Clock::now();
  std::uint64_t seq = 0;
  while (Clock::now() - t0 < std::chrono::milliseconds(600)) {
    server_->on_sample(snap(++seq));
    server_->poll(1);
    if (seq % 40 == 0) write_all(peers_[active].fd, "\n{\"cmd\":\"get\"}\n");
    for (std::size_t i : {streaming, active}) peers_[i].drain();
  }
  const json e = next(idle);
  EXPECT_EQ(e.at("class"), "ERROR");
  EXPECT_EQ(e.at("message"), "idle for 0.3 s (idle_timeout_s): closed");
  EXPECT_TRUE(closed_by_server(idle));
  EXPECT_FALSE(peers_[streaming].eof);
  EXPECT_FALSE(peers_[active].eof);
  EXPECT_EQ(server_->clients(), 2u);
  EXPECT_EQ(server_->counters().idle_closed, 1u);
}

TEST_F(SocketServerTest, ReloadsAreRateLimitedPerUidAcrossConnections) {
  int calls = 0;
  SocketServerCallbacks cb;
  cb.reload = [&](ReloadDone done) {
    ++calls;
    done(ReloadResult{});
  };
  start(cb);
  const auto a = connect_peer();
  const auto b = connect_peer();
  std::string burst;
  for (int i = 0; i < 10; ++i) burst += "{\"cmd\":\"reload\"}\n";
  write_all(peers_[a].fd, burst);
  int ok = 0, refused = 0;
  for (int i = 0; i < 10; ++i) {
    const json r = next(a);
    ok += r.value("class", "") == "RELOAD";
    refused += r.value("class", "") == "ERROR";
  }
  EXPECT_EQ(ok, 3);  // the burst, within well under a second
  EXPECT_EQ(refused, 7);
  EXPECT_EQ(server_->counters().reloads_refused, 7u);
  // b is the same uid (this process): the same bucket, empty; a new connection too.
  EXPECT_EQ(command(b, R"({"cmd":"reload"})").at("class"), "ERROR");
  const auto c = connect_peer();
  EXPECT_EQ(command(c, R"({"cmd":"reload"})").at("class"), "ERROR");
  EXPECT_EQ(server_->counters().reloads_refused, 9u);
  EXPECT_EQ(calls, 3);
  if (can_connect_as_others()) {  // another uid has its own burst
    const auto other = connect_peer(true, 4242);
    EXPECT_EQ(command(other, R"({"cmd":"reload"})").at("class"), "RELOAD");
    EXPECT_EQ(calls, 4);
  }
}

TEST_F(SocketServerTest, AReplyLargerThanTheBacklogCapArrivesWhole) {
  // A STATS answer bigger than send_buffer_bytes, to a client whose backlog is full of
  // its RAW stream: the reply is never dropped (the client would wait for it for ever).
  params_.send_buffer_bytes = 4096;
  start();
  server_->add_stats_section("big", [] { return json(std::string(20000, 'x')); });
  const auto c = connect_peer();
  command(c, R"({"cmd":"raw"})");
  std::uint64_t seq = 0;
  for (int k = 0; k < 5000; ++k) {  // the peer does not read: kernel buffer, then backlog fill
    server_->on_sample(snap(++seq));
    server_->poll(0);
  }
  write_all(peers_[c].fd, "{\"cmd\":\"stats\"}\n");
  json s;
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < deadline && s.is_null()) {
    server_->on_sample(snap(++seq));
    server_->poll(1);
    for (auto& l : peers_[c].drain())
      if (l.find("\"STATS\"") != std::string::npos) s = json::parse(l, nullptr, false);
  }
  ASSERT_TRUE(s.is_object()) << "no STATS reply";
  EXPECT_EQ(s.at("big").get<std::string>().size(), 20000u);
  EXPECT_GT(server_->counters().dropped_messages, 0u);  // the stream lost messages instead
}

TEST_F(SocketServerTest, AClientThatNeverReadsItsRepliesIsHeldBackNotBuffered) {
  // 2000 stats requests, never read: the server stops reading that client's input once
  // its backlog is full, so the backlog stays within the cap plus one reply.
  params_.send_buffer_bytes = 4096;
  start();
  server_->add_stats_section("big", [] { return json(std::string(3000, 'x')); });
  server_->add_stats_section("socket", [this] { return server_->stats_json(); });
  const auto c = connect_peer();
  const auto other = connect_peer();
  const int fl = ::fcntl(peers_[c].fd, F_GETFL);
  ::fcntl(peers_[c].fd, F_SETFL, fl | O_NONBLOCK);
  for (int i = 0; i < 2000; ++i) {
    const char line[] = "{\"cmd\":\"stats\"}\n";
    if (::send(peers_[c].fd, line, sizeof line - 1, MSG_NOSIGNAL) < 0) break;  // kernel full
    server_->poll(0);
  }
  for (int k = 0; k < 20; ++k) server_->poll(1);
  const json s = command(other, R"({"cmd":"stats"})");
  const json& per = s.at("socket").at("per_client");
  EXPECT_LE(per.at(0).at("backlog_bytes").get<std::size_t>(), 4096u + 4096u);  // one reply over
  EXPECT_EQ(server_->counters().dropped_messages, 0u);
}

TEST_F(SocketServerTest, ConfigAnswersTheCallbacksLineReloadNamesWhatWasNotApplied) {
  SocketServerCallbacks cb;
  cb.reload = [](ReloadDone done) {
    done(ReloadResult{true, {}, {"loop.rate_hz", "socket.path"}});
  };
  cb.config = [] { return config_line("/etc/attituded.toml", {{"loop.rate_hz", 200.0}}); };
  start(cb);
  const auto c = connect_peer();
  const json r = command(c, R"({"cmd":"reload"})");
  EXPECT_EQ(r.at("class"), "RELOAD");
  EXPECT_EQ(r.at("not_applied"), json({"loop.rate_hz", "socket.path"}));
  const json k = command(c, R"({"cmd":"config"})");
  EXPECT_EQ(k.at("class"), "CONFIG");
  EXPECT_EQ(k.at("file"), "/etc/attituded.toml");
  EXPECT_EQ(k.at("config").at("loop").at("rate_hz"), 200.0);
}

TEST_F(SocketServerTest, ConfigWithoutCallbackIsAnError) {
  start();
  const auto c = connect_peer();
  EXPECT_EQ(command(c, R"({"cmd":"config"})").at("class"), "ERROR");
}

TEST_F(SocketServerTest, AHangUpSeenWithANewConnectionFreesItsSlotFirst) {
  // max_clients 1: b connects, then a hangs up, both before the server looks. Epoll
  // reports the listening socket first; the slot a left is still free for b.
  params_.max_clients = 1;
  start();
  const auto a = connect_peer();
  peers_.push_back(Peer(connect_to(params_.path)));
  const std::size_t b = peers_.size() - 1;
  ::close(peers_[a].fd);
  peers_[a].fd = -1;
  EXPECT_EQ(next(b).value("class", ""), "VERSION");
  EXPECT_EQ(server_->clients(), 1u);
  EXPECT_EQ(server_->counters().rejected, 0u);
}

TEST_F(SocketServerTest, ClientThatNeverReadsLosesMessagesOthersDoNot) {
  params_.send_buffer_bytes = 16 * 1024;
  start();
  server_->add_stats_section("socket", [this] { return server_->stats_json(); });
  const auto slow = connect_peer();
  const auto fast = connect_peer();
  command(slow, R"({"cmd":"raw"})");  // every sample
  command(fast, R"({"cmd":"raw"})");
  // From here the slow peer never reads. Kernel buffer + 16 KiB backlog fill up.
  std::vector<json> fast_lines;
  constexpr int kTicks = 20000;
  const auto t0 = Clock::now();
  std::uint64_t seq = 0;
  for (int k = 0; k < kTicks; ++k) {
    server_->on_sample(snap(++seq));
    server_->poll(0);
    for (auto& l : peers_[fast].drain()) fast_lines.push_back(json::parse(l, nullptr, false));
  }
  for (int k = 0; k < 20; ++k) {
    server_->poll(1);
    for (auto& l : peers_[fast].drain()) fast_lines.push_back(json::parse(l, nullptr, false));
  }
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(20)) << "server must never block";
  EXPECT_EQ(count_class(fast_lines, "RAW"), kTicks);
  EXPECT_GT(server_->counters().dropped_messages, 0u);

  const json s = command(fast, R"({"cmd":"stats"})");
  const json& per = s.at("socket").at("per_client");
  ASSERT_EQ(per.size(), 2u);
  EXPECT_GT(per.at(0).at("dropped").get<std::uint64_t>(), 0u);  // slow connected first
  EXPECT_EQ(per.at(1).at("dropped"), 0);
  EXPECT_LE(per.at(0).at("backlog_bytes").get<std::size_t>(), params_.send_buffer_bytes);
  EXPECT_EQ(s.at("socket").at("dropped_messages"), per.at(0).at("dropped"));
}

TEST_F(SocketServerTest, HalfJsonThenCloseJustCloses) {
  start();
  const auto c = connect_peer();
  write_all(peers_[c].fd, R"({"cmd":"ge)");
  ::close(peers_[c].fd);
  peers_[c].fd = -1;
  for (int k = 0; k < 10 && server_->clients() > 0; ++k) server_->poll(5);
  EXPECT_EQ(server_->clients(), 0u);
  EXPECT_EQ(server_->counters().errors, 0u);
  EXPECT_EQ(server_->counters().disconnects, 1u);
  const auto d = connect_peer();  // the server carries on
  server_->on_sample(snap(1));
  EXPECT_EQ(command(d, R"({"cmd":"get"})").at("class"), "ATTITUDE");
}

TEST(SocketLines, ProtocolLinesAreSingleLineJson) {
  AttitudeSnapshot s;
  s.flags = 0xFFFFFFFFu;
  for (const std::string& l : {version_line(), attitude_line(s), raw_line(s), error_line("a\nb")}) {
    EXPECT_EQ(l.find('\n'), std::string::npos) << l;
    EXPECT_FALSE(json::parse(l, nullptr, false).is_discarded()) << l;
  }
  const json a = json::parse(attitude_line(s));
  EXPECT_EQ(a.at("flags").size(), std::size(kFlagNames));  // unknown bits are not named
}

// The flag table of proto/socket-protocol.md ("| bit | `name` |") names the same bits
// as att::kFlagNames, the names the server sends.
TEST(SocketLines, ProtocolDocFlagTableMatchesTheFlags) {
  std::ifstream in(ATT_PROTO_DOC);
  ASSERT_TRUE(in) << ATT_PROTO_DOC;
  std::vector<std::pair<int, std::string>> rows;
  const std::regex row(R"(^\| (\d+) \| `([a-z_]+)` \|)");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, row)) rows.emplace_back(std::stoi(m[1]), m[2]);
  }
  ASSERT_EQ(rows.size(), std::size(kFlagNames));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(1u << rows[i].first, kFlagNames[i].bit);
    EXPECT_EQ(rows[i].second, kFlagNames[i].name);
    AttitudeSnapshot s;
    s.flags = kFlagNames[i].bit;
    EXPECT_EQ(json::parse(attitude_line(s)).at("flags"), json::array({rows[i].second}));
  }
}

// ATTITUDE carries q as sent by the loop, std, and time as ISO 8601 UTC with
// microseconds (expected string from Python's datetime for 1797428916 s); RAW has time.
TEST(SocketLines, AttitudeCarriesQuaternionSigmaAndWallClock) {
  AttitudeSnapshot s;
  s.q_nb = {0.5, -0.5, 0.5, 0.5};
  s.std_deg = {0.25, 0.5, 3.0};
  s.wall_ns = 1797428916'000'123'999;  // the sub-microsecond part is cut, not rounded
  const json a = json::parse(attitude_line(s));
  EXPECT_EQ(a.at("q"), json::array({0.5, -0.5, 0.5, 0.5}));
  EXPECT_EQ(a.at("std"), json::array({0.25, 0.5, 3.0}));
  EXPECT_EQ(a.at("time"), "2026-12-16T13:48:36.000123Z");
  EXPECT_EQ(json::parse(raw_line(s)).at("time"), "2026-12-16T13:48:36.000123Z");
  s.wall_ns = 0;  // not taken
  EXPECT_TRUE(json::parse(attitude_line(s)).at("time").is_null());
}

}  // namespace
}  // namespace att::io
