// SPDX-License-Identifier: MIT
// The config parser: defaults, partial files, and errors that name file, line and key.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "config.hpp"
#include "config_test_util.hpp"
#include "drivers/hmc5883l/entry.hpp"
#include "drivers/mpu6050/entry.hpp"
#include "drivers/qmc5883l/entry.hpp"
#include "drivers/sim/entry.hpp"
#include "drivers/sim/mag_entry.hpp"

using namespace att;

// For the default checks of the fault keys (found by ADL from std::vector's ==).
namespace att::sim {
bool operator==(const TimeWindow& a, const TimeWindow& b) {
  return a.from_s == b.from_s && a.to_s == b.to_s;
}
bool operator==(const BlockFault& a, const BlockFault& b) {
  return a.at_s == b.at_s && a.duration_s == b.duration_s;
}
}  // namespace att::sim

namespace {
using att::test::errors_of;
using att::test::ok;
bool contains(const std::vector<std::string>& v, const std::string& s) {
  for (auto& x : v)
    if (x.find(s) != std::string::npos) return true;
  return false;
}
// Each driver's settings, as its registry entry parsed them.
const Mpu6050Config& mpu(const Config& c) { return c.sensor.drivers.get<Mpu6050Config>("mpu6050"); }
const sim::SimConfig& sim_of(const Config& c) {
  return c.sensor.drivers.get<sim::SimConfig>("sim");
}
const Hmc5883lConfig& hmc_of(const Config& c) {
  return c.mag.drivers.get<Hmc5883lConfig>("hmc5883l");
}
const Qmc5883lConfig& qmc_of(const Config& c) {
  return c.mag.drivers.get<Qmc5883lConfig>("qmc5883l");
}
const sim::MagFieldParams& magsim_of(const Config& c) {
  return c.mag.drivers.get<sim::MagSimConfig>("sim").field;
}
std::string read_file(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(Config, EmptyFileGivesDocumentedDefaults) {
  const Config c = ok("");
  EXPECT_EQ(c.sensor.driver, "mpu6050");
  EXPECT_EQ(mpu(c).bus.device, "/dev/i2c-1");
  EXPECT_EQ(mpu(c).bus.address, 0x68);
  EXPECT_EQ(mpu(c).gyro_range, GyroRange::dps2000);
  EXPECT_EQ(mpu(c).accel_range, AccelRange::g8);
  EXPECT_EQ(c.loop.rate_hz, 200.0);
  EXPECT_EQ(c.filter.mode, FilterMode::complementary);
  EXPECT_EQ(c.filter.integration, Integration::interval);
  EXPECT_FALSE(c.filter.k.has_value());
  EXPECT_EQ(c.can.params.interface, "can0");
  EXPECT_EQ(c.can.params.base_id, 0x100u);
  EXPECT_EQ(c.socket.params.path, "/run/attituded/attituded.sock");
  EXPECT_EQ(c.socket.params.mode, 0660);
  EXPECT_EQ(c.socket.params.max_clients, 32);
  // roll180: chip z up is body up (-z).
  EXPECT_TRUE(c.sensor.mounting.apply(Vec3::UnitZ()).isApprox(-Vec3::UnitZ()));
}

TEST(Config, PartialFileKeepsTheRestAtDefaults) {
  const Config c = ok("[filter]\nmode = \"paper\"\nintegration = \"rectangle\"\nk = 0.02\n");
  EXPECT_EQ(c.filter.mode, FilterMode::paper);
  EXPECT_EQ(c.filter.integration, Integration::rectangle);
  ASSERT_TRUE(c.filter.k.has_value());
  EXPECT_DOUBLE_EQ(*c.filter.k, 0.02);
  EXPECT_EQ(c.sensor.driver, "mpu6050");
  EXPECT_EQ(c.loop.rate_hz, 200.0);
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const auto e = errors_of("[filter]\nmode = \"paper\"\ntau = 2.0\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0], "test.toml:3: filter.tau: unknown key");
}

TEST(Config, UnknownSectionIsAnError) {
  EXPECT_TRUE(
      contains(errors_of("[filtre]\nmode = \"paper\"\n"), "test.toml:1: filtre: unknown key"));
}

TEST(Config, WrongTypeNamesTheKey) {
  EXPECT_TRUE(contains(errors_of("[loop]\nrate_hz = \"fast\"\n"),
                       "test.toml:2: loop.rate_hz: expected a number"));
  EXPECT_TRUE(
      contains(errors_of("[sensor]\naddress = \"0x68\"\n"), "sensor.address: expected an integer"));
  EXPECT_TRUE(contains(errors_of("[can]\nenabled = 1\n"), "can.enabled: expected true or false"));
}

TEST(Config, OutOfRangeNamesTheKeyAndTheRange) {
  EXPECT_TRUE(contains(errors_of("[loop]\nrate_hz = 5000\n"),
                       "test.toml:2: loop.rate_hz: 5000 is out of range [1, 1000]"));
  EXPECT_TRUE(contains(errors_of("[sensor]\naddress = 0x70\n"), "sensor.address"));
  EXPECT_TRUE(contains(errors_of("[sensor]\ngyro_range_dps = 300\n"),
                       "sensor.gyro_range_dps: must be 250, 500, 1000 or 2000"));
  EXPECT_TRUE(contains(errors_of("[sensor]\ndlpf_hz = 50\n"), "sensor.dlpf_hz"));
  EXPECT_TRUE(contains(errors_of("[can]\nbase_id = 0x7FF\n"), "can.base_id"));
  EXPECT_TRUE(contains(errors_of("[filter]\nk = 1.5\n"), "filter.k"));
}

TEST(Config, EnumValuesAreChecked) {
  EXPECT_TRUE(contains(errors_of("[filter]\nmode = \"kalman\"\n"),
                       "filter.mode: \"kalman\" is not one of \"paper\", \"complementary\""));
  EXPECT_TRUE(contains(errors_of("[sensor]\ndriver = \"bmi088\"\n"), "sensor.driver"));
}

TEST(Config, KAndTauTogetherIsAnError) {
  EXPECT_TRUE(
      contains(errors_of("[filter]\nk = 0.02\ntau_s = 1.0\n"), "give either k or tau_s, not both"));
}

TEST(Config, AllErrorsAreReportedAtOnce) {
  const auto e = errors_of("[loop]\nrate_hz = 0\npriority = 200\n[socket]\nmax_clients = 0\n");
  EXPECT_EQ(e.size(), 3u);
}

TEST(Config, SyntaxErrorNamesTheLine) {
  const auto e = errors_of("[loop]\nrate_hz = = 3\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].rfind("test.toml:2: ", 0), 0u) << e[0];
}

TEST(Config, RotationByNameOrMatrix) {
  const Config a = ok("[sensor]\nrotation = \"yaw90\"\n");
  EXPECT_TRUE(a.sensor.mounting.apply(Vec3::UnitX()).isApprox(Vec3::UnitY()));
  const Config b = ok("[sensor]\nrotation = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]\n");
  EXPECT_TRUE(b.sensor.mounting.apply(Vec3::UnitX()).isApprox(Vec3::UnitY()));
  EXPECT_TRUE(contains(errors_of("[sensor]\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n"),
                       "sensor.rotation: rotation matrix has determinant -1"));
  EXPECT_TRUE(
      contains(errors_of("[sensor]\nrotation = \"sideways\"\n"), "unknown rotation \"sideways\""));
  EXPECT_TRUE(contains(errors_of("[sensor]\nrotation = [1, 2]\n"),
                       "sensor.rotation: expected a rotation name or a 3x3"));
}

TEST(Config, AxisSigns) {
  const Config c = ok("[sensor]\naccel_sign = [1, 1, -1]\n");
  EXPECT_TRUE(c.sensor.accel_sign.isApprox(Vec3(1, 1, -1)));
  EXPECT_TRUE(contains(errors_of("[sensor]\ngyro_sign = [1, 0, 1]\n"), "sensor.gyro_sign"));
  EXPECT_TRUE(contains(errors_of("[sensor]\ngyro_sign = [1, 1]\n"), "sensor.gyro_sign"));
}

TEST(Config, SimReplayNeedsAFile) {
  EXPECT_TRUE(
      contains(errors_of("[sensor.sim]\nscenario = \"replay\"\n"), "sensor.sim.replay_file"));
}

TEST(Config, PathsAreValidated) {
  EXPECT_TRUE(contains(errors_of("[sensor]\ndevice = \"i2c-1\"\n"),
                       "sensor.device: must be an absolute path"));
  EXPECT_TRUE(contains(errors_of("[tempcal]\nfile = \"../../etc/shadow\"\n"), "tempcal.file"));
  EXPECT_TRUE(
      contains(errors_of("[socket]\npath = \"" + std::string(200, 'a') + "\"\n"), "socket.path"));
  EXPECT_TRUE(contains(errors_of("[can]\ninterface = \"a/b\"\n"), "can.interface"));
}

TEST(Config, MissingFileIsAClearError) {
  std::vector<ConfigError> errs;
  EXPECT_FALSE(load_config("/nonexistent/attituded.toml", &errs));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].message, "/nonexistent/attituded.toml: cannot open: No such file or directory");
}

TEST(Config, ADirectoryIsNotAConfigFile) {
  // Read as a stream it would be empty, i.e. all defaults without a word.
  std::vector<ConfigError> errs;
  EXPECT_FALSE(load_config("/tmp", &errs));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].message, "/tmp: not a regular file");
}

// The shipped example is the documentation: it must parse, and every value it shows
// must be the parser's default (so the file never lies about defaults).
// One comparison per config key (config_keys()): the shipped example against the
// built-in defaults. The key names are the table's, so a key added to the parser without
// a line here fails EveryKeyHasADefaultCheck.
struct KeyCheck {
  const char* key;
  bool (*same)(const Config& a, const Config& b);
};
#define ATT_SAME(key, member)                                                  \
  KeyCheck {                                                                   \
    key, [](const Config& a, const Config& b) { return a.member == b.member; } \
  }
// A key of a driver's own settings: mpu(c) or sim_of(c).
#define ATT_SAME_IN(key, of, member)                                                   \
  KeyCheck {                                                                           \
    key, [](const Config& a, const Config& b) { return of(a).member == of(b).member; } \
  }
const KeyCheck kDefaultChecks[] = {
    ATT_SAME("sensor.driver", sensor.driver),
    ATT_SAME_IN("sensor.device", mpu, bus.device),
    ATT_SAME_IN("sensor.address", mpu, bus.address),
    ATT_SAME_IN("sensor.gyro_range_dps", mpu, gyro_range),
    ATT_SAME_IN("sensor.accel_range_g", mpu, accel_range),
    ATT_SAME_IN("sensor.dlpf_hz", mpu, dlpf_hz),
    ATT_SAME_IN("sensor.sample_rate_div", mpu, sample_rate_div),
    ATT_SAME_IN("sensor.fifo", mpu, fifo),
    KeyCheck{"sensor.rotation",
             [](const Config& a, const Config& b) {
               return a.sensor.rotation == b.sensor.rotation &&
                      a.sensor.mounting.matrix() == b.sensor.mounting.matrix();
             }},
    ATT_SAME("sensor.accel_sign", sensor.accel_sign),
    ATT_SAME("sensor.gyro_sign", sensor.gyro_sign),
    ATT_SAME_IN("sensor.whoami", mpu, whoami),
    ATT_SAME_IN("sensor.fault_after", mpu, fault_after),
    ATT_SAME_IN("sensor.stuck_after", mpu, stuck_after),
    ATT_SAME_IN("sensor.self_test", mpu, self_test),
    ATT_SAME("sensor.drdy_gpio", sensor.drdy_gpio),
    ATT_SAME_IN("sensor.sim.scenario", sim_of, scenario),
    ATT_SAME_IN("sensor.sim.replay_file", sim_of, replay_file),
    ATT_SAME_IN("sensor.sim.roll_deg", sim_of, roll_deg),
    ATT_SAME_IN("sensor.sim.pitch_deg", sim_of, pitch_deg),
    ATT_SAME_IN("sensor.sim.tilt_amplitude_deg", sim_of, tilt_amplitude_deg),
    ATT_SAME_IN("sensor.sim.tilt_period_s", sim_of, tilt_period_s),
    ATT_SAME_IN("sensor.sim.temp_start_c", sim_of, temp.start_c),
    ATT_SAME_IN("sensor.sim.temp_rate_c_per_s", sim_of, temp.rate_c_per_s),
    ATT_SAME_IN("sensor.sim.temp_end_c", sim_of, temp.end_c),
    ATT_SAME_IN("sensor.sim.face_dwell_s", sim_of, face_dwell_s),
    ATT_SAME_IN("sensor.sim.face_move_s", sim_of, face_move_s),
    ATT_SAME_IN("sensor.sim.face_corners", sim_of, face_corners),
    ATT_SAME_IN("sensor.sim.tumble_rates_dps", sim_of, tumble_rates_dps),
    ATT_SAME_IN("sensor.sim.seed_bias", sim_of, seed_bias),
    ATT_SAME_IN("sensor.sim.accel_offset_g", sim_of, accel_offset_g),
    ATT_SAME_IN("sensor.sim.accel_offset_slope_mg_per_c", sim_of, accel_offset_slope_mg_per_c),
    ATT_SAME_IN("sensor.sim.accel_offset_ref_c", sim_of, accel_offset_ref_c),
    ATT_SAME_IN("sensor.sim.accel_scale", sim_of, accel_scale),
    ATT_SAME_IN("sensor.sim.accel_cross", sim_of, accel_cross),
    ATT_SAME_IN("sensor.sim.gyro_noise_dps_rthz", sim_of, gyro_noise_dps_rthz),
    ATT_SAME_IN("sensor.sim.accel_noise_g_rthz", sim_of, accel_noise_g_rthz),
    ATT_SAME_IN("sensor.sim.seed", sim_of, seed),
    ATT_SAME_IN("sensor.sim.oscillator_error", sim_of, oscillator_error),
    ATT_SAME_IN("sensor.sim.self_test_codes", sim_of, self_test_codes),
    ATT_SAME_IN("sensor.sim.self_test_deviation", sim_of, self_test_deviation),
    ATT_SAME_IN("sensor.sim.faults.error_probability", sim_of, faults.error_probability),
    ATT_SAME_IN("sensor.sim.faults.error_every_k", sim_of, faults.error_every_k),
    ATT_SAME_IN("sensor.sim.faults.errors_window", sim_of, faults.errors_window),
    ATT_SAME_IN("sensor.sim.faults.absent", sim_of, faults.absent_windows),
    ATT_SAME_IN("sensor.sim.faults.stuck", sim_of, faults.stuck_windows),
    ATT_SAME_IN("sensor.sim.faults.reset_at", sim_of, faults.reset_at_s),
    ATT_SAME_IN("sensor.sim.faults.block", sim_of, faults.blocks),
    ATT_SAME_IN("sensor.sim.faults.whoami", sim_of, whoami),
    ATT_SAME("mag.driver", mag.driver),
    ATT_SAME("mag.device", mag.device),
    ATT_SAME("mag.address", mag.address),
    ATT_SAME("mag.path", mag.path),
    KeyCheck{"mag.rotation",
             [](const Config& a, const Config& b) {
               return a.mag.rotation == b.mag.rotation &&
                      a.mag.rotation_matrix.matrix() == b.mag.rotation_matrix.matrix();
             }},
    ATT_SAME("mag.rate_hz", mag.rate_hz),
    ATT_SAME_IN("mag.hmc5883l.range_ga", hmc_of, range_ga),
    ATT_SAME_IN("mag.hmc5883l.averaging", hmc_of, averaging),
    ATT_SAME_IN("mag.qmc5883l.range_g", qmc_of, range_g),
    ATT_SAME_IN("mag.qmc5883l.oversampling", qmc_of, oversampling),
    KeyCheck{"mag.sim.chip",
             [](const Config& a, const Config& b) {
               return a.mag.drivers.get<sim::MagSimConfig>("sim").chip ==
                      b.mag.drivers.get<sim::MagSimConfig>("sim").chip;
             }},
    ATT_SAME_IN("mag.sim.intensity_uT", magsim_of, intensity_uT),
    ATT_SAME_IN("mag.sim.dip_deg", magsim_of, dip_deg),
    ATT_SAME_IN("mag.sim.declination_deg", magsim_of, declination_deg),
    ATT_SAME_IN("mag.sim.hard_iron_uT", magsim_of, hard_iron_uT),
    ATT_SAME_IN("mag.sim.soft_iron", magsim_of, soft_iron),
    ATT_SAME_IN("mag.sim.noise_uT", magsim_of, noise_uT),
    ATT_SAME_IN("mag.sim.disturbance_start_s", magsim_of, disturbance.start_s),
    ATT_SAME_IN("mag.sim.disturbance_duration_s", magsim_of, disturbance.duration_s),
    ATT_SAME_IN("mag.sim.disturbance_uT", magsim_of, disturbance.extra_ned_uT),
    ATT_SAME_IN("mag.sim.seed", magsim_of, seed),
    ATT_SAME("loop.rate_hz", loop.rate_hz),
    ATT_SAME("loop.priority", loop.priority),
    ATT_SAME("loop.cpu", loop.cpu),
    ATT_SAME("filter.mode", filter.mode),
    ATT_SAME("filter.integration", filter.integration),
    ATT_SAME("filter.k", filter.k),
    ATT_SAME("filter.tau_s", filter.tau_s),
    ATT_SAME("filter.accel_reject_g", filter.accel_reject_g),
    ATT_SAME("filter.dt_max_s", filter.dt_max_s),
    ATT_SAME("filter.rest_bias", filter.rest_bias),
    ATT_SAME("filter.rest_gyro_dps", filter.rest_gyro_dps),
    ATT_SAME("filter.rest_accel_g", filter.rest_accel_g),
    ATT_SAME("filter.rest_time_s", filter.rest_time_s),
    ATT_SAME("filter.bias_tau_s", filter.bias_tau_s),
    ATT_SAME("filter.bias_max_dps", filter.bias_max_dps),
    ATT_SAME("filter.rest_filter_tau_s", filter.rest_filter_tau_s),
    ATT_SAME("filter.motion_bias_tau_s", filter.motion_bias_tau_s),
    ATT_SAME("filter.bias_prior_dps", filter.bias_prior.spread_dps),
    ATT_SAME("filter.bias_temp_dps_per_c", filter.bias_prior.temp_dps_per_c),
    ATT_SAME("filter.bias_walk_dps_per_sqrt_s", filter.bias_prior.walk_dps_per_sqrt_s),
    ATT_SAME("filter.bias_model_dps", filter.bias_prior.model_dps),
    ATT_SAME("filter.bias_noise_dps", filter.bias_prior.noise_dps),
    ATT_SAME("filter.rest_gate_sigma", filter.bias_prior.gate_sigma),
    ATT_SAME("filter.mag_tau_s", filter.heading.tau_s),
    ATT_SAME("filter.declination_deg", filter.heading.declination_deg),
    ATT_SAME("filter.mag_rejection", filter.heading.disturbance_rejection),
    ATT_SAME("filter.mag_norm_th", filter.heading.norm_th),
    ATT_SAME("filter.mag_dip_th_deg", filter.heading.dip_th_deg),
    ATT_SAME("filter.mag_max_rejection_s", filter.heading.max_rejection_s),
    ATT_SAME("filter.mag_new_time_s", filter.heading.new_time_s),
    ATT_SAME("filter.mag_first_at_rest", filter.heading.first_at_rest),
    ATT_SAME("filter.mag_timeout_s", filter.heading.timeout_s),
    ATT_SAME("tempcal.file", tempcal.file),
    ATT_SAME("can.enabled", can.enabled),
    ATT_SAME("can.interface", can.params.interface),
    ATT_SAME("can.base_id", can.params.base_id),
    ATT_SAME("can.attitude_rate_hz", can.params.attitude_rate_hz),
    ATT_SAME("can.rates_rate_hz", can.params.rates_rate_hz),
    ATT_SAME("can.accel_temp_rate_hz", can.params.accel_temp_rate_hz),
    ATT_SAME("can.quaternion_rate_hz", can.params.quaternion_rate_hz),
    ATT_SAME("socket.enabled", socket.enabled),
    ATT_SAME("socket.path", socket.params.path),
    ATT_SAME("socket.mode", socket.params.mode),
    ATT_SAME("socket.max_clients", socket.params.max_clients),
    ATT_SAME("socket.max_clients_per_user", socket.params.max_clients_per_user),
    ATT_SAME("socket.idle_timeout_s", socket.params.idle_timeout_s),
    ATT_SAME("socket.send_buffer_bytes", socket.params.send_buffer_bytes),
    ATT_SAME("mavlink.enabled", mavlink.enabled),
    ATT_SAME("mavlink.target", mavlink.params.target),
    ATT_SAME("mavlink.system_id", mavlink.params.system_id),
    ATT_SAME("mavlink.component_id", mavlink.params.component_id),
    ATT_SAME("mavlink.heartbeat_rate_hz", mavlink.params.heartbeat_rate_hz),
    ATT_SAME("mavlink.sys_status_rate_hz", mavlink.params.sys_status_rate_hz),
    ATT_SAME("mavlink.attitude_rate_hz", mavlink.params.attitude_rate_hz),
    ATT_SAME("mavlink.attitude_quaternion_rate_hz", mavlink.params.attitude_quaternion_rate_hz),
    ATT_SAME("mavlink.highres_imu_rate_hz", mavlink.params.highres_imu_rate_hz),
    ATT_SAME("j1939.enabled", j1939.enabled),
    ATT_SAME("j1939.interface", j1939.params.interface),
    ATT_SAME("j1939.address", j1939.params.address),
    ATT_SAME("j1939.ssi2_rate_hz", j1939.params.ssi2_rate_hz),
    ATT_SAME("j1939.angular_rate_rate_hz", j1939.params.angular_rate_rate_hz),
    ATT_SAME("j1939.acceleration_rate_hz", j1939.params.acceleration_rate_hz),
    ATT_SAME("j1939.name.identity_number", j1939.params.name.identity_number),
    ATT_SAME("j1939.name.manufacturer_code", j1939.params.name.manufacturer_code),
    ATT_SAME("j1939.name.ecu_instance", j1939.params.name.ecu_instance),
    ATT_SAME("j1939.name.function_instance", j1939.params.name.function_instance),
    ATT_SAME("j1939.name.function", j1939.params.name.function),
    ATT_SAME("j1939.name.vehicle_system", j1939.params.name.vehicle_system),
    ATT_SAME("j1939.name.vehicle_system_instance", j1939.params.name.vehicle_system_instance),
    ATT_SAME("j1939.name.industry_group", j1939.params.name.industry_group),
    ATT_SAME("j1939.name.arbitrary_address_capable", j1939.params.name.arbitrary_address_capable),
};
#undef ATT_SAME
#undef ATT_SAME_IN

TEST(Config, ShippedExampleParsesAndShowsTheDefaults) {
  const std::string path = std::string(ATT_SOURCE_DIR) + "/etc/attituded.toml";
  std::vector<ConfigError> errs;
  auto c = load_config(path, &errs);
  ASSERT_TRUE(c) << (errs.empty() ? "" : errs[0].message);
  const Config d;
  for (const KeyCheck& k : kDefaultChecks) {
    EXPECT_TRUE(k.same(*c, d)) << k.key << ": etc/attituded.toml differs from the built-in default";
  }
}

TEST(Config, EveryKeyHasADefaultCheck) {
  std::set<std::string> checked;
  for (const KeyCheck& k : kDefaultChecks) checked.insert(k.key);
  for (const auto& key : config_keys())
    EXPECT_TRUE(checked.count(key)) << key << " has no default check";
  EXPECT_EQ(checked.size(), config_keys().size()) << "a check names a key the parser does not know";
}

TEST(Config, J1939AddressAndNameFieldsAreCheckedAgainstTheirWidths) {
  std::vector<ConfigError> errs;
  EXPECT_FALSE(
      parse_config("[j1939]\naddress = 254\n[j1939.name]\nidentity_number = 2097152\n"
                   "industry_group = 8\n",
                   "t.toml", &errs));
  ASSERT_EQ(errs.size(), 3u);
  EXPECT_NE(errs[0].message.find("t.toml:2: j1939.address"), std::string::npos) << errs[0].message;
  EXPECT_NE(errs[1].message.find("j1939.name.identity_number"), std::string::npos)
      << errs[1].message;
  EXPECT_NE(errs[2].message.find("j1939.name.industry_group"), std::string::npos)
      << errs[2].message;
  errs.clear();
  const auto c = parse_config(
      "[j1939]\nenabled = true\naddress = 0x80\n[j1939.name]\n"
      "identity_number = 2097151\narbitrary_address_capable = false\n",
      "t.toml", &errs);
  ASSERT_TRUE(c) << errs[0].message;
  EXPECT_TRUE(c->j1939.enabled);
  EXPECT_EQ(c->j1939.params.address, 0x80);
  EXPECT_EQ(att::io::j1939::pack_name(c->j1939.params.name), 0x0000FF00001FFFFFull);
}

TEST(Config, DefaultChecksCanFail) {
  // Each comparison sees its own key: a config that differs in one key fails that check.
  Config changed;
  changed.can.params.rates_rate_hz = 50.0;
  changed.sensor.gyro_sign = Vec3(1.0, -1.0, 1.0);
  changed.socket.enabled = false;
  const Config d;
  std::set<std::string> failing;
  for (const KeyCheck& k : kDefaultChecks) {
    if (!k.same(changed, d)) failing.insert(k.key);
  }
  EXPECT_EQ(failing,
            (std::set<std::string>{"can.rates_rate_hz", "sensor.gyro_sign", "socket.enabled"}));
}

TEST(Config, ShippedExampleDocumentsEveryKey) {
  const std::string text = read_file(std::string(ATT_SOURCE_DIR) + "/etc/attituded.toml");
  for (const auto& key : config_keys()) {
    const std::string leaf = key.substr(key.rfind('.') + 1);
    const bool shown = text.find("\n" + leaf + " = ") != std::string::npos ||
                       text.find("\n# " + leaf + " = ") != std::string::npos;
    EXPECT_TRUE(shown) << key << " is not documented in etc/attituded.toml";
  }
}

TEST(Config, SelfTestModeAndTheSimChipsTrimAreParsed) {
  EXPECT_TRUE(contains(errors_of("[sensor]\nself_test = \"strict\"\n"),
                       "test.toml:2: sensor.self_test: \"strict\" is not one of \"off\", "
                       "\"warn\", \"require\""));
  const auto mode = [](const char* toml) {
    return ok(toml).sensor.drivers.get<Mpu6050Config>("mpu6050").self_test;
  };
  EXPECT_EQ(mode(""), SelfTestMode::warn);
  EXPECT_EQ(mode("[sensor]\nself_test = \"off\"\n"), SelfTestMode::off);
  EXPECT_EQ(mode("[sensor]\nself_test = \"require\"\n"), SelfTestMode::require);
  const Config c =
      ok("[sensor]\ndriver = \"sim\"\n[sensor.sim]\nself_test_codes = [1, 2, 3, 4, 5, 0]\n"
         "self_test_deviation = [0.0, 0.2, 0.0, 0.0, 0.0, -0.3]\n");
  const auto& sim = c.sensor.drivers.get<sim::SimConfig>("sim");
  EXPECT_EQ(sim.self_test_codes, (std::array<int, 6>{1, 2, 3, 4, 5, 0}));
  EXPECT_EQ(sim.self_test_deviation, (std::array<double, 6>{0.0, 0.2, 0.0, 0.0, 0.0, -0.3}));
  EXPECT_TRUE(contains(errors_of("[sensor.sim]\nself_test_codes = [1, 2, 32, 4, 5, 6]\n"),
                       "sensor.sim.self_test_codes"));
  EXPECT_TRUE(contains(errors_of("[sensor.sim]\nself_test_codes = [1, 2]\n"),
                       "sensor.sim.self_test_codes: expected 6 codes"));
  EXPECT_TRUE(contains(errors_of("[sensor.sim]\nself_test_deviation = [0.1]\n"),
                       "sensor.sim.self_test_deviation"));
}

TEST(Config, KeyListIsComplete) {
  const auto keys = config_keys();
  for (const char* k : {"sensor.driver", "sensor.sim.scenario", "loop.rate_hz", "filter.tau_s",
                        "filter.k", "tempcal.file", "can.base_id", "socket.max_clients"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
}

TEST(Config, UnknownSensorDriverNamesTheKeyAndTheKnownDrivers) {
  const auto e = errors_of("[sensor]\ndriver = \"bmi088\"\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0], "test.toml:2: sensor.driver: \"bmi088\" is not one of \"mpu6050\", \"sim\"");
}

// sensor.drdy_gpio: "chip:line" as the gpiod tools write it; a simulated chip has no pin.
TEST(Config, DataReadyGpioIsChipColonLine) {
  const Config c = ok("[sensor]\ndrdy_gpio = \"gpiochip0:17\"\n");
  EXPECT_EQ(c.sensor.data_ready_pin.chip, "gpiochip0");
  EXPECT_EQ(c.sensor.data_ready_pin.offset, 17u);
  EXPECT_EQ(sensor_setup(c).data_ready_pin.describe(), "gpiochip0:17");
  EXPECT_EQ(ok("[sensor]\ndrdy_gpio = \"/dev/gpiochip4:0\"\n").sensor.data_ready_pin.chip,
            "/dev/gpiochip4");
  EXPECT_TRUE(ok("").sensor.data_ready_pin.empty());
  EXPECT_TRUE(sensor_setup(ok("")).data_ready_pin.empty());
  for (const char* bad : {"gpiochip0", "gpiochip0:", ":17", "gpiochip0:x", "gpiochip0:-1",
                          "gpiochip0:17 ", "gpiochip0:1024"}) {
    const auto e = errors_of(std::string("[sensor]\ndrdy_gpio = \"") + bad + "\"\n");
    ASSERT_EQ(e.size(), 1u) << bad;
    EXPECT_EQ(e[0].rfind("test.toml:2: sensor.drdy_gpio: ", 0), 0u) << e[0];
  }
  const auto e = errors_of("[sensor]\ndriver = \"sim\"\ndrdy_gpio = \"gpiochip0:17\"\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0],
            "test.toml:3: sensor.drdy_gpio: the \"sim\" driver has no data-ready pin; leave "
            "drdy_gpio out");
}

TEST(Config, EachDriverGetsItsOwnKeys) {
  const Config c =
      ok("[sensor]\ndriver = \"sim\"\ndevice = \"/dev/i2c-3\"\naddress = 0x69\ndlpf_hz = 94\n"
         "[sensor.sim]\nscenario = \"rest\"\nroll_deg = 12.5\n"
         "[sensor.sim.faults]\nabsent = [1.0, 2.5]\nblock = [3.0, 0.25]\nreset_at = [4.0, 5.0]\n"
         "whoami = 0x70\n");
  EXPECT_EQ(c.sensor.driver, "sim");
  EXPECT_EQ(mpu(c).bus.device, "/dev/i2c-3");
  EXPECT_EQ(mpu(c).bus.address, 0x69);
  EXPECT_EQ(mpu(c).dlpf_hz, 94);
  const sim::SimConfig& s = sim_of(c);
  EXPECT_EQ(s.scenario, "rest");
  EXPECT_EQ(s.roll_deg, 12.5);
  ASSERT_EQ(s.faults.absent_windows.size(), 1u);
  EXPECT_EQ(s.faults.absent_windows[0].from_s, 1.0);
  EXPECT_EQ(s.faults.absent_windows[0].to_s, 2.5);
  ASSERT_EQ(s.faults.blocks.size(), 1u);
  EXPECT_EQ(s.faults.blocks[0].at_s, 3.0);
  EXPECT_EQ(s.faults.blocks[0].duration_s, 0.25);
  EXPECT_EQ(s.faults.reset_at_s, (std::vector<double>{4.0, 5.0}));
  EXPECT_TRUE(s.faults.stuck_windows.empty());
  EXPECT_EQ(s.whoami, 0x70);
}

// The settings: every key the parser knows, with the value the config runs with
// (a default where the file is silent), and what a reload would not apply.
TEST(ConfigSettings, EveryKeyWithItsRunningValueAndTheChangesAReloadCannotApply) {
  std::vector<ConfigError> errs;
  const auto a = parse_config("[loop]\nrate_hz = 100\n[filter]\ntau_s = 0.5\n", "a.toml", &errs);
  ASSERT_TRUE(a) << errs.front().message;
  std::vector<std::string> keys;
  for (const io::Setting& s : a->settings) keys.push_back(s.key);
  std::vector<std::string> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, config_keys());
  auto value = [&](const Config& c, const std::string& key) {
    for (const io::Setting& s : c.settings)
      if (s.key == key) return s.value;
    ADD_FAILURE() << key;
    return io::SettingValue{};
  };
  EXPECT_EQ(value(*a, "loop.rate_hz"), io::SettingValue(100.0));
  EXPECT_EQ(value(*a, "filter.tau_s"), io::SettingValue(0.5));
  EXPECT_EQ(value(*a, "socket.max_clients"), io::SettingValue(32LL));  // the default
  EXPECT_EQ(value(*a, "sensor.rotation"), io::SettingValue(std::string("roll180")));
  EXPECT_EQ(value(*a, "filter.integration"), io::SettingValue(std::string("interval")));

  const auto b = parse_config(
      "[sensor]\nrotation = \"yaw90\"\n[loop]\nrate_hz = 100\n[filter]\ntau_s = 2.0\n"
      "[socket]\npath = \"/tmp/x.sock\"\n",
      "b.toml", &errs);
  ASSERT_TRUE(b);
  EXPECT_EQ(changed_keys(a->settings, b->settings),
            (std::vector<std::string>{"sensor.rotation", "filter.tau_s", "socket.path"}));
  Config running = *a;
  apply_reload(*b, &running);
  EXPECT_EQ(running.filter.tau_s, 2.0);
  EXPECT_EQ(value(running, "filter.tau_s"), io::SettingValue(2.0));
  EXPECT_EQ(value(running, "socket.path"), value(*a, "socket.path"));  // not applied
  EXPECT_EQ(running.sensor.rotation, "roll180");
  EXPECT_TRUE(reload_applies("filter.tau_s"));
  EXPECT_TRUE(reload_applies("tempcal.file"));
  EXPECT_FALSE(reload_applies("sensor.rotation"));
  EXPECT_FALSE(reload_applies("loop.rate_hz"));
}
