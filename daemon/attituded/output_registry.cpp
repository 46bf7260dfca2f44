// SPDX-License-Identifier: MIT
#include "output_registry.hpp"

#include <systemd/sd-daemon.h>

#include "can_sender.hpp"
#include "j1939_sender.hpp"
#include "log.hpp"
#include "mavlink_sender.hpp"
#include "ros2_sender.hpp"
#include "socket_server.hpp"

namespace att {
namespace {

std::unique_ptr<io::Output> make_can(const Config& cfg, const io::OutputEnv& env, std::string*) {
  return std::make_unique<io::CanSender>(cfg.can.params, env.log);  // opens at its first poll
}

// Under systemd socket activation the listening socket is systemd's (LISTEN_FDS).
std::unique_ptr<io::Output> make_socket(const Config& cfg, const io::OutputEnv& env,
                                        std::string* error) {
  io::SocketServerParams params = cfg.socket.params;
  params.loop_rate_hz = env.loop_rate_hz;
  io::SocketServerCallbacks callbacks{env.reload, env.log, env.config};
  std::unique_ptr<io::SocketServer> server;
  const bool activated = sd_listen_fds(1) >= 1;  // 1: unsets LISTEN_FDS, ask once
  if (activated) {
    server = std::make_unique<io::SocketServer>(SD_LISTEN_FDS_START, params, std::move(callbacks));
    log::write(log::info, "socket: activated by systemd (fd %d)", SD_LISTEN_FDS_START);
  } else {
    server = std::make_unique<io::SocketServer>(params, std::move(callbacks));
  }
  if (!server->ok()) {
    *error = server->error();
    return nullptr;
  }
  if (!activated) log::write(log::info, "socket: %s", params.path.c_str());  // listening
  return server;
}

std::unique_ptr<io::Output> make_mavlink(const Config& cfg, const io::OutputEnv& env,
                                         std::string*) {
  log::write(log::info, "mavlink: MAVLink 2 to %s as system %d component %d",
             cfg.mavlink.params.target.c_str(), cfg.mavlink.params.system_id,
             cfg.mavlink.params.component_id);
  return std::make_unique<io::MavlinkSender>(cfg.mavlink.params,
                                             env.log);  // opens at its first poll
}

std::unique_ptr<io::Output> make_j1939(const Config& cfg, const io::OutputEnv& env, std::string*) {
  const io::J1939SenderParams& p = cfg.j1939.params;
  log::write(log::info, "j1939: on %s, preferred address %u, NAME %016llX", p.interface.c_str(),
             p.address, static_cast<unsigned long long>(io::j1939::pack_name(p.name)));
  return std::make_unique<io::J1939Sender>(p, env.log);  // opens and claims at its first poll
}

std::unique_ptr<io::Output> make_ros2(const Config& cfg, const io::OutputEnv& env, std::string*) {
  io::Ros2SenderParams p = cfg.ros2.params;
  p.hardware_id = cfg.sensor.driver;
  log::write(log::info, "ros2: domain %d, %s", p.domain_id,
             io::ros2_dds_topic(p.ns, "imu/data").c_str());
  return std::make_unique<io::Ros2Sender>(p, env.log);  // its participant at the first poll
}

constexpr OutputEntry kOutputs[] = {
    {"can", [](const Config& c) { return c.can.enabled; }, make_can},
    {"socket", [](const Config& c) { return c.socket.enabled; }, make_socket},
    {"mavlink", [](const Config& c) { return c.mavlink.enabled; }, make_mavlink},
    {"j1939", [](const Config& c) { return c.j1939.enabled; }, make_j1939},
    {"ros2", [](const Config& c) { return c.ros2.enabled; }, make_ros2},
};

}  // namespace

std::span<const OutputEntry> output_registry() { return kOutputs; }

bool make_outputs(std::span<const OutputEntry> table, const Config& cfg, const io::OutputEnv& env,
                  io::Outputs* outputs, std::string* error) {
  for (const OutputEntry& entry : table) {
    if (!entry.enabled(cfg)) continue;
    std::string why;
    std::unique_ptr<io::Output> out = entry.make(cfg, env, &why);
    if (!out) {
      *error = std::string(entry.name) + ": " + why;
      return false;
    }
    outputs->push_back(std::move(out));
  }
  return true;
}

}  // namespace att
