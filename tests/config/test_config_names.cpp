// SPDX-License-Identifier: MIT
// Names and targets the config takes as the kernel and the socket API do: interface
// names by the kernel's dev_valid_name() (net/core/dev.c: 1..15 bytes, not "." or "..",
// no '/', ':', white space), MAVLink targets as numeric "a.b.c.d:port" or
// "[v6-address%scope]:port" with a port of decimal digits.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "can_sender.hpp"
#include "config_test_util.hpp"
#include "j1939_sender.hpp"
#include "mavlink_sender.hpp"

using att::test::errors_of;
using att::test::ok;

namespace {

bool any_contains(const std::vector<std::string>& errs, const std::string& what) {
  return std::any_of(errs.begin(), errs.end(),
                     [&](const std::string& e) { return e.find(what) != std::string::npos; });
}

}  // namespace

TEST(ConfigNames, InterfaceNamesFollowTheKernelsRules) {
  for (const std::string bad :
       {"can 0", "can\\t0", "can\\u00000", "a/b", "can:0", ".", "..", "", "sixteen_chars_xx"}) {
    for (const char* section : {"can", "j1939"}) {
      const auto errs = errors_of("[" + std::string(section) + "]\ninterface = \"" + bad + "\"\n");
      EXPECT_TRUE(any_contains(errs, std::string("test.toml:2: ") + section + ".interface: "))
          << section << " '" << bad << "': " << (errs.empty() ? "" : errs[0]);
    }
  }
  // 15 bytes, the longest name, and the usual forms stand.
  EXPECT_EQ(ok("[j1939]\ninterface = \"fifteen_chars_x\"\n")
                .outputs.params.get<att::io::J1939SenderParams>("j1939")
                .interface,
            "fifteen_chars_x");
  EXPECT_EQ(ok("[can]\ninterface = \"vcan0\"\n")
                .outputs.params.get<att::io::CanSenderParams>("can")
                .interface,
            "vcan0");
  EXPECT_EQ(ok("[can]\ninterface = \"can-bus.1\"\n")
                .outputs.params.get<att::io::CanSenderParams>("can")
                .interface,
            "can-bus.1");
}

TEST(ConfigNames, MavlinkTargetsAreNumericWithADecimalPort) {
  for (const std::string bad :
       {"127.0.0.1: 14550", "127.0.0.1:+14550", ":+14550", "127.0.0.1:14550 ", "[127.0.0.1]:14550",
        "127.0.0.1:0x3896", "127.0.0.1:014550x", "[fe80::1]:14550", "[fe80::1%]:14550",
        "[fe80::1%eth 0]:14550", "[::1]: 14550", "1.2.3:14550"}) {
    const auto errs = errors_of("[mavlink]\ntarget = \"" + bad + "\"\n");
    EXPECT_TRUE(any_contains(errs, "test.toml:2: mavlink.target: ")) << "'" << bad << "'";
  }
  // Link-local with its interface (by name, whether or not it exists now, or by index).
  for (const std::string good : {"127.0.0.1:14550", "[::1]:14550", "[fe80::1%eth0]:14550",
                                 "[fe80::1%2]:14550", "10.0.0.255:65535"})
    EXPECT_EQ(ok("[mavlink]\ntarget = \"" + good + "\"\n")
                  .outputs.params.get<att::io::MavlinkSenderParams>("mavlink")
                  .target,
              good);
}
