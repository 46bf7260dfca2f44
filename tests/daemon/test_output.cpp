// SPDX-License-Identifier: MIT
// The output seam (daemon/io/output.hpp) with fake outputs: every published snapshot
// reaches every output in seq order, the drain timer wakes for the earliest output, and
// counters go out through one generic encoder under the keys of proto/socket-protocol.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "can_sender.hpp"
#include "json_encode.hpp"
#include "loop_stall.hpp"
#include "output.hpp"
#include "socket_server.hpp"

namespace att::io {
namespace {

// Records what the I/O loop hands it; its next due time is set by the test.
class FakeOutput final : public Output {
 public:
  explicit FakeOutput(double due_s = HUGE_VAL) : due_s_(due_s) {}
  std::string_view name() const override { return "fake"; }
  void on_sample(const AttitudeSnapshot& snap) override {
    seqs.push_back(snap.seq);
    t_s.push_back(snap.t_s);
  }
  void end_of_samples() override { batch_ends.push_back(seqs.size()); }
  double next_output_due_s() const override { return due_s_; }
  void on_poll(double) override { ++polls; }
  nlohmann::json stats_json() const override { return {{"samples", seqs.size()}}; }
  void shutdown() override {}

  std::vector<std::uint64_t> seqs;
  std::vector<double> t_s;
  std::vector<std::size_t> batch_ends;  // samples seen at each end_of_samples()
  int polls = 0;

 private:
  double due_s_;
};

AttitudeSnapshot snap_at(std::uint64_t seq, double t_s) {
  AttitudeSnapshot s;
  s.seq = seq;
  s.t_s = t_s;
  return s;
}

TEST(Outputs, EverySnapshotReachesEveryOutputInOrder) {
  auto handoff = std::make_unique<Handoff>();
  Outputs outputs;
  outputs.push_back(std::make_unique<FakeOutput>());
  outputs.push_back(std::make_unique<FakeOutput>());
  EXPECT_EQ(deliver_samples(handoff->stream, outputs, 7.5), 7.5);  // nothing published yet
  constexpr int kSamples = 300;  // over a quarter of the ring, drained in two batches
  for (int i = 1; i <= kSamples; ++i) {
    handoff->publish(snap_at(static_cast<std::uint64_t>(i), 100.0 + 0.005 * i));
    if (i == 120) {
      EXPECT_DOUBLE_EQ(deliver_samples(handoff->stream, outputs, 0.0), 100.6);
    }
  }
  EXPECT_DOUBLE_EQ(deliver_samples(handoff->stream, outputs, 100.6), 100.0 + 0.005 * kSamples);
  for (const auto& out : outputs) {
    const auto& fake = static_cast<const FakeOutput&>(*out);
    ASSERT_EQ(fake.seqs.size(), static_cast<std::size_t>(kSamples));
    for (int i = 0; i < kSamples; ++i)
      EXPECT_EQ(fake.seqs[static_cast<std::size_t>(i)], static_cast<std::uint64_t>(i + 1));
    // One end_of_samples() after each batch that had samples, none for the empty drain.
    EXPECT_EQ(fake.batch_ends, (std::vector<std::size_t>{120, kSamples}));
  }
  EXPECT_EQ(handoff->stream.size(), 0u);
}

TEST(Outputs, DrainTimerWaitsForTheEarliestOutput) {
  Outputs outputs;
  EXPECT_EQ(earliest_output_due_s(outputs), HUGE_VAL);  // no output: nobody wants a sample
  outputs.push_back(std::make_unique<FakeOutput>(10.05));
  outputs.push_back(std::make_unique<FakeOutput>(10.02));
  outputs.push_back(std::make_unique<FakeOutput>(HUGE_VAL));  // not streaming
  EXPECT_DOUBLE_EQ(earliest_output_due_s(outputs), 10.02);
  // 200 Hz grid from the sample at t = 10.0: the one due at 10.02 is the 4th after it.
  EXPECT_EQ(samples_until_due(earliest_output_due_s(outputs), 10.0, 0.005, 20.0), 4.0);
  // The gate passes a sample from half a period before its due time: due at 10.0215, the
  // sample at 10.020 goes out; due at 10.024, the one at 10.025 (10.020 is too early).
  EXPECT_EQ(samples_until_due(10.0215, 10.0, 0.005, 20.0), 4.0);
  EXPECT_EQ(samples_until_due(10.024, 10.0, 0.005, 20.0), 5.0);
  // Due now or in the past: the very next sample. Far off or never: at most max_samples.
  outputs.push_back(std::make_unique<FakeOutput>(-HUGE_VAL));
  EXPECT_EQ(samples_until_due(earliest_output_due_s(outputs), 10.0, 0.005, 20.0), 1.0);
  EXPECT_EQ(samples_until_due(9.0, 10.0, 0.005, 20.0), 1.0);
  EXPECT_EQ(samples_until_due(11.0, 10.0, 0.005, 20.0), 20.0);
  EXPECT_EQ(samples_until_due(HUGE_VAL, 10.0, 0.005, 20.0), 20.0);
}

struct ThreeCounters {
  std::uint64_t apples = 0;
  std::uint64_t pears = 0;
  std::uint64_t plums = 0;
};

TEST(CounterTable, EncodesExactlyTheFieldsOfTheTable) {
  static constexpr CounterField<ThreeCounters> kFields[] = {
      {"apples", &ThreeCounters::apples},
      {"plums_seen", &ThreeCounters::plums},
  };
  const ThreeCounters c{3, 5, 18446744073709551615u};
  const nlohmann::json j = counters_json<ThreeCounters>(c, kFields);
  EXPECT_EQ(j, nlohmann::json::parse(R"({"apples":3,"plums_seen":18446744073709551615})"));
  EXPECT_TRUE(counters_json<ThreeCounters>(c, {}).is_object());
}

// A fake CAN socket: every open fails with ENODEV.
class NoCan : public CanSocketOps {
 public:
  int open(const std::string&) override { return -ENODEV; }
  int send(int, const can_frame&) override { return 0; }
  void close(int) override {}
};

std::set<std::string> keys_of(const nlohmann::json& j) {
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  return keys;
}

// proto/socket-protocol.md, STATS: the keys of "can" and their meaning.
TEST(CounterTable, CanSectionHasTheDocumentedKeysAndCounts) {
  NoCan sock;
  CanSender sender(CanSenderParams{}, {}, &sock);
  for (int i = 0; i < 250; ++i) {  // 1.25 s at 200 Hz: opens at 0 s and 1 s fail
    sender.on_poll(0.005 * i);
    sender.on_sample(snap_at(static_cast<std::uint64_t>(i + 1), 0.005 * i));
  }
  const nlohmann::json j = sender.stats_json();
  EXPECT_EQ(keys_of(j),
            (std::set<std::string>{"interface", "state", "frames_sent", "dropped_enobufs",
                                   "dropped_down", "dropped_error", "reopen_attempts",
                                   "open_failures", "went_down", "last_error"}));
  EXPECT_EQ(j.at("interface"), "can0");
  EXPECT_EQ(j.at("state"), "down");
  EXPECT_EQ(j.at("reopen_attempts"), 2);
  EXPECT_EQ(j.at("open_failures"), 2);
  EXPECT_EQ(j.at("dropped_down"), 3 * 125);  // three messages at 100 Hz
  EXPECT_EQ(j.at("frames_sent"), 0);
  EXPECT_EQ(j.at("last_error"), errno_text(ENODEV));
}

TEST(CounterTable, SocketSectionHasTheDocumentedKeys) {
  char dir[] = "/tmp/att_output_test_XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  SocketServerParams p;
  p.path = std::string(dir) + "/s.sock";
  {
    SocketServer server(p);
    ASSERT_TRUE(server.ok()) << server.error();
    const nlohmann::json j = server.stats_json();
    EXPECT_EQ(keys_of(j),
              (std::set<std::string>{"clients", "connects", "rejected", "disconnects", "commands",
                                     "errors", "dropped_messages", "overlong_lines", "per_client",
                                     "rejected_per_user", "idle_closed", "reloads_refused"}));
    EXPECT_EQ(j.at("clients"), 0);
    EXPECT_TRUE(j.at("per_client").is_array());
  }
  ::rmdir(dir);
}

}  // namespace
}  // namespace att::io

TEST(LoopStallCover, StandsInForTheTicksOfAStalledLoopAfterItsHeartbeatStops) {
  // Loop at 100 Hz (10 ms); its last snapshot seq 7 at t = 1.0 s, fresh (age 0). The
  // heartbeat stops at 1.0 s: nothing until 1.25 s (kStallAfter_s), then one stand-in
  // per 10 ms, age = t - 1.0, seq 8, 9, ... and stale; the loop's next one is 7 + 1 +
  // seq_offset().
  const double period_s = 0.01;
  att::io::LoopStallCover cover(period_s);
  att::io::AttitudeSnapshot latest{};
  latest.seq = 7;
  latest.t_s = 1.0;
  latest.flags = att::kFlagNoTempcal;
  att::io::AttitudeSnapshot out{};
  EXPECT_FALSE(cover.due(40, 1.0, latest, &out));
  EXPECT_FALSE(cover.due(40, 1.0 + 0.24, latest, &out));
  ASSERT_TRUE(cover.due(40, 1.0 + 0.25, latest, &out));
  EXPECT_EQ(out.seq, 8u);
  EXPECT_DOUBLE_EQ(out.t_s, 1.25);
  EXPECT_DOUBLE_EQ(out.age_s, 0.25);
  EXPECT_EQ(out.flags, std::uint32_t{att::kFlagNoTempcal} | att::kFlagStale);
  EXPECT_FALSE(cover.due(40, 1.255, latest, &out));  // once per period
  ASSERT_TRUE(cover.due(40, 1.2601, latest, &out));
  EXPECT_EQ(out.seq, 9u);
  EXPECT_NEAR(out.age_s, 0.26, 1e-12);
  // The I/O thread slept 3 periods: one stand-in, its seq counting the skipped ones.
  ASSERT_TRUE(cover.due(40, 1.295, latest, &out));
  EXPECT_EQ(out.seq, 12u);
  EXPECT_NEAR(out.t_s, 1.29, 1e-12);
  EXPECT_EQ(cover.seq_offset(), 5u);
  // The loop beats again: no more stand-ins.
  EXPECT_FALSE(cover.due(41, 1.30, latest, &out));
  EXPECT_FALSE(cover.due(41, 1.40, latest, &out));
}
