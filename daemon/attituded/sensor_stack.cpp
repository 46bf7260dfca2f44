#include "sensor_stack.hpp"

#include <cstdio>
#include <cstring>

#include "csv.hpp"
#include "drivers/linux_i2c_bus.hpp"
#include "replay.hpp"

namespace att {
namespace {

bool make_scenario(const Config& cfg, sim::Scenario* sc, std::string* error) {
  const SimConfig& c = cfg.sensor.sim;
  if (c.scenario == "tilt") {
    sc->motion = sim::tilt_sine(c.tilt_amplitude_deg, c.tilt_period_s);
  } else {
    sc->motion = sim::static_attitude(c.roll_deg, c.pitch_deg);
  }
  sc->mounting = cfg.sensor.mounting;
  sc->temp = sim::TempProfile{c.temp_start_c, c.temp_rate_c_per_s, c.temp_end_c};
  if (!c.seed_bias) sc->gyro_bias = {};
  sc->gyro_noise_dps_rthz = c.gyro_noise_dps_rthz;
  sc->accel_noise_g_rthz = c.accel_noise_g_rthz;
  sc->seed = c.seed;
  if (c.scenario == "replay") {
    const std::string path = resolve_config_path(cfg.source, c.replay_file);
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) {
      *error = "sensor.sim.replay_file: " + path + ": " + std::strerror(errno);
      return false;
    }
    RawCsvReader reader(f, path);
    std::vector<ImuSample> samples;
    ImuSample s;
    while (reader.next(&s)) samples.push_back(s);
    std::fclose(f);
    if (!reader.error().empty()) {
      *error = "sensor.sim.replay_file: " + reader.error();
      return false;
    }
    sc->chip_source = sim::replay_source(std::move(samples));
  }
  return true;
}

void make_faults(const SimFaults& f, sim::Faults* out) {
  out->error_probability = f.error_probability;
  out->error_every_k = f.error_every_k;
  if (f.errors_window.size() == 2) out->errors_window = {f.errors_window[0], f.errors_window[1]};
  if (f.absent.size() == 2) out->absent_windows.push_back({f.absent[0], f.absent[1]});
  if (f.stuck.size() == 2) out->stuck_windows.push_back({f.stuck[0], f.stuck[1]});
  out->reset_at_s = f.reset_at;
  if (f.block.size() == 2) out->blocks.push_back({f.block[0], f.block[1]});
}

}  // namespace

std::unique_ptr<SensorStack> make_sensor_stack(const Config& cfg, std::string* error) {
  auto st = std::make_unique<SensorStack>();
  const SensorConfig& sc = cfg.sensor;
  if (sc.driver == "sim") {
    sim::Scenario scenario;
    if (!make_scenario(cfg, &scenario, error)) return nullptr;
    sim::SimParams sp;
    sp.whoami = static_cast<std::uint8_t>(sc.sim.faults.whoami);
    sp.address = static_cast<std::uint16_t>(sc.address);
    st->sim_clock = std::make_unique<SinceStartClock>(st->clock);
    auto sim = std::make_unique<sim::Mpu6050Sim>(*st->sim_clock, std::move(scenario), sp);
    make_faults(sc.sim.faults, &sim->faults());
    st->sim = sim.get();
    st->bus = std::move(sim);
  } else {
    LinuxI2cParams lp;
    lp.device = sc.device;
    lp.address = static_cast<std::uint16_t>(sc.address);
    auto bus = LinuxI2cBus::open(lp, error);
    if (!bus) return nullptr;
    st->bus = std::move(bus);
  }
  Mpu6050Config mc;
  mc.device_name = st->bus->describe();
  mc.gyro_range = sc.gyro_range;
  mc.accel_range = sc.accel_range;
  mc.dlpf_hz = sc.dlpf_hz;
  mc.sample_rate_div = sc.sample_rate_div;
  mc.whoami.assign(sc.whoami.begin(), sc.whoami.end());
  mc.fault_after = sc.fault_after;
  mc.stuck_after = sc.stuck_after;
  st->driver = std::make_unique<Mpu6050>(*st->bus, st->clock, mc);
  return st;
}

}  // namespace att
