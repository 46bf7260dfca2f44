// SPDX-License-Identifier: MIT
// [sensor.iio]: the IIO driver's keys and their refusals, each naming file:line and key.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config.hpp"
#include "config_test_util.hpp"
#include "drivers/iio/entry.hpp"

using namespace att;

namespace {

using att::test::errors_of;
using att::test::ok;

TEST(ConfigIio, GivenTheSection_ThenItsKeysReachTheDriversSettings) {
  const Config c =
      ok("[sensor]\ndriver = \"iio\"\n[sensor.iio]\ndevice = \"iio:device2\"\nmode = \"raw\"\n"
         "rate_hz = 200.0\nfault_after = 7\n");
  const auto& i = c.sensor.drivers.get<iio::IioConfig>("iio");
  EXPECT_EQ(i.device, "iio:device2");
  EXPECT_EQ(i.mode, iio::Mode::raw);
  EXPECT_DOUBLE_EQ(i.rate_hz, 200.0);
  EXPECT_EQ(i.fault_after, 7);
}

TEST(ConfigIio, GivenNoSection_ThenTheDefaults) {
  const Config c = ok("[sensor]\ndriver = \"iio\"\n");
  const auto& i = c.sensor.drivers.get<iio::IioConfig>("iio");
  EXPECT_EQ(i.device, "mpu6050");
  EXPECT_EQ(i.mode, iio::Mode::automatic);
  EXPECT_DOUBLE_EQ(i.rate_hz, 0.0);
}

TEST(ConfigIio, GivenBadValues_ThenEachIsNamed) {
  const auto e = errors_of(
      "[sensor.iio]\ndevice = \"devices/iio:device0\"\nmode = \"fifo\"\nrate_hz = -1.0\n");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_NE(e[0].find("test.toml:2: sensor.iio.device"), std::string::npos) << e[0];
  EXPECT_NE(e[1].find("test.toml:3: sensor.iio.mode"), std::string::npos) << e[1];
  EXPECT_NE(e[2].find("test.toml:4: sensor.iio.rate_hz"), std::string::npos) << e[2];
}

}  // namespace
