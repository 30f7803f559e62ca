#pragma once
// A real Mosquitto broker for tests (own config file, free loopback port, no
// persistence), a QoS 1 publisher over libmosquitto, and the frames the MQTT tests send.

#include <mosquitto.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>
#include <vector>

#include "daq/stream/frame_codec.hpp"

extern char** environ;

namespace pdrig::test::mqtt {

using namespace std::chrono_literals;
using daq::stream::Frame;

inline int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(s);
  return ntohs(a.sin_port);
}

inline bool port_open(int port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(s);
  return ok;
}

/// A Mosquitto broker on 127.0.0.1:port with its own config file (no persistence).
class Broker {
 public:
  Broker(const std::filesystem::path& dir, int port) : port_(port) {
    conf_ = dir / "mosquitto.conf";
    std::ofstream(conf_) << "listener " << port << " 127.0.0.1\nallow_anonymous true\npersistence false\n"
                         << "log_dest stderr\nlog_type error\n";  // as root it runs as user mosquitto
    start();
  }
  ~Broker() { stop(); }
  void start() {
    const char* argv[] = {"/usr/sbin/mosquitto", "-c", conf_.c_str(), nullptr};
    posix_spawn(&pid_, argv[0], nullptr, nullptr, const_cast<char**>(argv), environ);
    for (int i = 0; i < 300 && !port_open(port_); ++i) std::this_thread::sleep_for(10ms);
  }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int st;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  bool up() const { return port_open(port_); }

 private:
  int port_;
  pid_t pid_ = -1;
  std::filesystem::path conf_;
};

/// Publisher over libmosquitto with QoS 1, waiting for each PUBACK.
class Publisher {
 public:
  explicit Publisher(int port) : port_(port) {
    mosquitto_lib_init();
    m_ = mosquitto_new("test-publisher", true, this);
    mosquitto_publish_callback_set(m_, [](mosquitto*, void* p, int) { ++static_cast<Publisher*>(p)->acked_; });
    connect();
    mosquitto_loop_start(m_);
  }
  ~Publisher() {
    mosquitto_disconnect(m_);
    mosquitto_loop_stop(m_, true);
    mosquitto_destroy(m_);
  }
  bool connect() { return mosquitto_connect(m_, "127.0.0.1", port_, 10) == MOSQ_ERR_SUCCESS; }
  bool reconnect() { return mosquitto_reconnect(m_) == MOSQ_ERR_SUCCESS; }
  bool publish(const std::string& topic, const void* data, std::size_t n) {
    const int before = acked_;
    if (mosquitto_publish(m_, nullptr, topic.c_str(), static_cast<int>(n), data, 1, false) != MOSQ_ERR_SUCCESS)
      return false;
    for (int i = 0; i < 500 && acked_ == before; ++i) std::this_thread::sleep_for(2ms);
    return acked_ > before;
  }

 private:
  int port_;
  mosquitto* m_;
  std::atomic<int> acked_{0};
};

/// Deterministic samples, not representable in fewer digits (bit-exactness matters).
inline float sample(std::uint64_t k, int a) { return static_cast<float>(std::sin(0.001 * double(k) * (a + 1)) * 9.80665 + a / 3.0); }

inline std::vector<std::uint8_t> frame_bytes(std::uint64_t first, std::size_t n) {
  Frame f;
  f.sensor_id = "bearing-cap";
  f.first_sample_index = first;
  f.sequence = static_cast<std::uint32_t>(first / n);
  f.first_sample_utc_ns = 1767225600000000000 + static_cast<std::int64_t>(first * 1e9 / 6400);
  f.sample_rate_hz = 6400;
  f.axes = 3;
  for (std::size_t k = 0; k < n; ++k)
    for (int a = 0; a < 3; ++a) f.samples.push_back(sample(first + k, a));
  std::vector<std::uint8_t> out;
  daq::stream::encode_frame(f, out);
  return out;
}

inline bool wait_for(const std::function<bool()>& cond, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return cond();
}

}  // namespace pdrig::test::mqtt
