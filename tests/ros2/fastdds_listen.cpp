// SPDX-License-Identifier: MIT
// An independent ROS 2 subscriber: eProsima Fast DDS (not the daemon's Cyclone DDS) with
// types fastddsgen -typeros2 generated from the test's own IDL (ros2_imu_test.idl).
//
//   fastdds_listen DOMAIN SECONDS [NAMESPACE]
//
// Subscribes to rt/<ns>/imu/data (best effort, keep last 5, volatile: ROS 2's sensor-data
// profile) and rt/<ns>/diagnostics (reliable, keep last 5), prints "listening", then one
// JSON line per message received, with recv_ns its CLOCK_REALTIME arrival, for SECONDS.
// UDP on 127.0.0.1 only (no shared memory: the daemon's Cyclone has none).
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <time.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "ros2_imu_testPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;

namespace {

std::mutex out_mutex;

long long wall_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::string json_string(const std::string& s) {
  std::string r = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') r += '\\';
    r += c;
  }
  return r + "\"";
}

std::string array9(const std::array<double, 9>& a) {
  std::string r = "[";
  char b[40];
  for (std::size_t i = 0; i < 9; ++i) {
    std::snprintf(b, sizeof b, "%s%.17g", i ? "," : "", a[i]);
    r += b;
  }
  return r + "]";
}

class ImuListener : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    sensor_msgs::msg::Imu m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const long long recv = wall_ns();
      const auto& q = m.orientation();
      const auto& w = m.angular_velocity();
      const auto& a = m.linear_acceleration();
      std::lock_guard<std::mutex> lock(out_mutex);
      std::printf(
          "{\"topic\":\"imu\",\"recv_ns\":%lld,\"sec\":%d,\"nanosec\":%u,\"frame_id\":%s,"
          "\"q\":[%.17g,%.17g,%.17g,%.17g],\"w\":[%.17g,%.17g,%.17g],\"a\":[%.17g,%.17g,%.17g],"
          "\"q_cov\":%s,\"w_cov\":%s,\"a_cov\":%s}\n",
          recv, m.header().stamp().sec(), m.header().stamp().nanosec(),
          json_string(m.header().frame_id()).c_str(), q.x(), q.y(), q.z(), q.w(), w.x(), w.y(),
          w.z(), a.x(), a.y(), a.z(), array9(m.orientation_covariance()).c_str(),
          array9(m.angular_velocity_covariance()).c_str(),
          array9(m.linear_acceleration_covariance()).c_str());
      std::fflush(stdout);
    }
  }
};

class DiagListener : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    diagnostic_msgs::msg::DiagnosticArray m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const long long recv = wall_ns();
      std::string status = "[";
      for (const auto& s : m.status()) {
        if (status.size() > 1) status += ",";
        status += "{\"level\":" + std::to_string(static_cast<int>(s.level())) +
                  ",\"name\":" + json_string(s.name()) +
                  ",\"message\":" + json_string(s.message()) +
                  ",\"hardware_id\":" + json_string(s.hardware_id()) + ",\"values\":{";
        bool first = true;
        for (const auto& kv : s.values()) {
          status += (first ? "" : ",") + json_string(kv.key()) + ":" + json_string(kv.value());
          first = false;
        }
        status += "}}";
      }
      status += "]";
      std::lock_guard<std::mutex> lock(out_mutex);
      std::printf(
          "{\"topic\":\"diagnostics\",\"recv_ns\":%lld,\"sec\":%d,\"nanosec\":%u,\"status\":%s}\n",
          recv, m.header().stamp().sec(), m.header().stamp().nanosec(), status.c_str());
      std::fflush(stdout);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fastdds_listen DOMAIN SECONDS [NAMESPACE]\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]);
  std::string prefix = "rt/";
  if (argc > 3 && argv[3][0] != '\0') prefix += std::string(argv[3]) + "/";

  fdds::DomainParticipantQos pqos;
  pqos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pqos.transport().user_transports.push_back(udp);
  fdds::DomainParticipant* p =
      fdds::DomainParticipantFactory::get_instance()->create_participant(domain, pqos);
  if (!p) {
    std::fprintf(stderr, "fastdds_listen: no participant\n");
    return 1;
  }
  fdds::TypeSupport imu_type(new sensor_msgs::msg::ImuPubSubType());
  fdds::TypeSupport diag_type(new diagnostic_msgs::msg::DiagnosticArrayPubSubType());
  imu_type.register_type(p);
  diag_type.register_type(p);
  std::fprintf(stderr, "fastdds_listen: types %s, %s\n", imu_type.get_type_name().c_str(),
               diag_type.get_type_name().c_str());
  fdds::Topic* imu_topic =
      p->create_topic(prefix + "imu/data", imu_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* diag_topic =
      p->create_topic(prefix + "diagnostics", diag_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);

  fdds::DataReaderQos sensor_qos = fdds::DATAREADER_QOS_DEFAULT;
  sensor_qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  sensor_qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  sensor_qos.history().depth = 5;
  sensor_qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  fdds::DataReaderQos diag_qos = sensor_qos;
  diag_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;

  ImuListener imu_listener;
  DiagListener diag_listener;
  fdds::DataReader* imu_reader = sub->create_datareader(imu_topic, sensor_qos, &imu_listener);
  fdds::DataReader* diag_reader = sub->create_datareader(diag_topic, diag_qos, &diag_listener);
  if (!imu_topic || !diag_topic || !imu_reader || !diag_reader) {
    std::fprintf(stderr, "fastdds_listen: no topic or reader\n");
    return 1;
  }
  {
    std::lock_guard<std::mutex> lock(out_mutex);
    std::printf("listening\n");
    std::fflush(stdout);
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  sub->delete_datareader(imu_reader);
  sub->delete_datareader(diag_reader);
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
