// Bad input and faults against a real daemon on loopback: each gets a log line and a
// counter, never a crash, never an effect on another sensor's data; memory stays
// bounded. The data check is exact: the good frames sent around the faults must be
// recorded bit for bit and nothing else.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <regex>
#include <thread>

#include "daq/stream/frame_codec.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/verification/daemon/daemon_harness.hpp"

using pdrig::test::Daemon;
using pdrig::test::TempDir;
using namespace pdrig::daq::stream;
namespace asio = boost::asio;
namespace fs = std::filesystem;

namespace {

struct Client {
  asio::io_context io;
  asio::ip::tcp::socket s{io};
  explicit Client(int port) {
    s.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  }
  void send(const std::string& b) { asio::write(s, asio::buffer(b)); }
  void send(const std::vector<std::uint8_t>& b) { asio::write(s, asio::buffer(b)); }
  /// True when the daemon closed the connection within timeout_s.
  bool closed_by_peer(double timeout_s) {
    s.non_blocking(true);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    char c;
    while (std::chrono::steady_clock::now() < end) {
      boost::system::error_code ec;
      s.read_some(asio::buffer(&c, 1), ec);
      if (ec == asio::error::eof || ec == asio::error::connection_reset) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
};

std::vector<std::uint8_t> frame(const std::string& id, std::uint64_t first, std::size_t n, float base) {
  Frame f;
  f.sensor_id = id;
  f.first_sample_index = first;
  f.sample_rate_hz = 6400;
  for (std::size_t k = 0; k < 3 * n; ++k) f.samples.push_back(base + static_cast<float>(k));
  std::vector<std::uint8_t> b;
  encode_frame(f, b);
  return b;
}

fs::path config(const TempDir& dir, const fs::path& folder) {
  const fs::path cfg = dir / "rig.json";
  std::ofstream(cfg) << pdrig::test::daemon_config(folder);
  return cfg;
}

long rss_kb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

}  // namespace

TEST(DaemonFaults, malformed_frames_are_skipped_and_good_frames_around_them_recorded) {
  TempDir dir;
  Daemon d(dir.path(), config(dir, dir / "rec"));
  ASSERT_TRUE(d.running()) << d.log();
  Client c(d.port("binary_tcp_port"));
  c.send(frame("bearing-cap", 0, 100, 0.0f));
  auto bad_crc = frame("bearing-cap", 100, 100, 1.0f);
  bad_crc[60] ^= 0xFF;
  c.send(bad_crc);
  c.send(std::string("garbage without any magic \x01\x02\x03", 30));
  auto absurd = frame("bearing-cap", 100, 10, 2.0f);
  absurd[10] = 0xFF;  // frame count 65535+: rejected from the header alone
  absurd[11] = 0xFF;
  c.send(absurd);
  auto bad_version = frame("bearing-cap", 100, 10, 3.0f);
  bad_version[4] = 9;
  c.send(bad_version);
  c.send(frame("no-such-sensor", 0, 10, 4.0f));
  c.send(frame("bearing-cap", 100, 50, 5.0f));   // good again, contiguous
  auto truncated = frame("bearing-cap", 150, 10, 6.0f);
  truncated.resize(truncated.size() - 7);         // cut at the end of the stream
  c.send(truncated);
  c.s.shutdown(asio::ip::tcp::socket::shutdown_send);
  ASSERT_TRUE(d.wait_recorded(150, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto st = d.status();
  EXPECT_GE(st["malformed_messages"].get<int>(), 4) << st.dump();
  EXPECT_EQ(st["unknown_sensor_messages"], 1);
  EXPECT_EQ(st["sensors"][0]["frames_recorded"], 150);
  EXPECT_EQ(st["sensors"][0]["lost_samples"], 0);
  EXPECT_TRUE(d.alive());
  const std::string log = d.log();
  EXPECT_NE(log.find("CRC-32 mismatch"), std::string::npos);
  EXPECT_NE(log.find("unknown sensor 'no-such-sensor'"), std::string::npos);
  EXPECT_NE(log.find("incomplete message at end of stream"), std::string::npos);
  EXPECT_EQ(d.stop(), 0);
  const std::string py = std::string(PDRIG_PYTHON) + " -c \"import h5py,numpy as np\n"
      "a=h5py.File('" + d.session_file() + "')['sensors/bearing-cap/acceleration'][:]\n"
      "e=np.concatenate([np.arange(300,dtype=np.float32), np.float32(5)+np.arange(150,dtype=np.float32)]).reshape(150,3)\n"
      "assert a.shape==(150,3) and (a==e).all(), a.shape\n"
      "print('ok')\" 2>&1";
  EXPECT_EQ(pdrig::test::run_command(py), "ok\n");
}

TEST(DaemonFaults, garbage_on_the_text_port_is_counted_and_valid_lines_still_recorded) {
  TempDir dir;
  Daemon d(dir.path(), config(dir, dir / "rec"));
  ASSERT_TRUE(d.running());
  Client c(d.port("text_tcp_port"));
  std::mt19937 rng(7);
  std::string junk;
  for (int i = 0; i < 5000; ++i) junk += static_cast<char>(rng() % 256);
  c.send(junk + "\n0,1,2,3\n");  // data before any header
  c.send("pdrig-text 1 sensor=bearing-cap rate_hz=6400\n0,1,2,3\nnot,a,number,here\n" + std::string(3000, 'x') +
         "\n0.00015625,4,5,6\n!{\"run\":\"jump\"}\n");
  c.s.shutdown(asio::ip::tcp::socket::shutdown_send);
  ASSERT_TRUE(d.wait_recorded(2, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto st = d.status();
  EXPECT_GE(st["malformed_messages"].get<int>(), 3);
  EXPECT_EQ(st["control_errors"], 1);
  EXPECT_EQ(st["sensors"][0]["frames_recorded"], 2);
  EXPECT_TRUE(d.alive());
  EXPECT_NE(d.log().find("expected a header line"), std::string::npos);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonFaults, silent_and_trickling_clients_are_closed_without_stalling_others) {
  TempDir dir;
  Daemon d(dir.path(), config(dir, dir / "rec"));  // idle_timeout_s = 2
  ASSERT_TRUE(d.running());
  Client silent(d.port("binary_tcp_port"));
  Client trickle(d.port("binary_tcp_port"));
  Client good(d.port("binary_tcp_port"));
  const auto f = frame("bearing-cap", 0, 10, 0.0f);
  std::uint64_t next = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t trickled = 0;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(3500)) {
    good.send(frame("bearing-cap", next, 64, 0.0f));
    next += 64;
    boost::system::error_code ec;
    if (trickled < f.size()) asio::write(trickle.s, asio::buffer(&f[trickled++], 1), ec);  // one byte per 50 ms
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(silent.closed_by_peer(1.0));
  EXPECT_TRUE(trickle.closed_by_peer(1.0));
  ASSERT_TRUE(d.wait_recorded(next, 10));
  EXPECT_EQ(d.status()["sensors"][0]["lost_samples"], 0);
  EXPECT_NE(d.log().find("without a complete message"), std::string::npos);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonFaults, thousands_of_connect_disconnect_cycles_keep_memory_bounded) {
  TempDir dir;
  Daemon d(dir.path(), config(dir, dir / "rec"));
  ASSERT_TRUE(d.running());
  std::ifstream pf(dir / "d-ports.json");
  nlohmann::json ports;
  pf >> ports;
  const int daemon_pid = ports["pid"].get<int>();
  auto cycle = [&](int n) {
    for (int i = 0; i < n; ++i) {
      Client c(d.port(i % 2 ? "binary_tcp_port" : "text_tcp_port"));
      if (i % 3 == 0) c.send(std::string("PDRG"));  // half a header, then gone
    }
  };
  cycle(500);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const long before = rss_kb(daemon_pid);
  cycle(3000);
  // The daemon may still be closing the last connections on a loaded machine: wait
  // until it has seen them all (at most 10 s), then measure.
  nlohmann::json st;
  for (int i = 0; i < 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    st = d.status();
    if (st["connections_total"] == 3500 && st["connected"] == 0) break;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const long after = rss_kb(daemon_pid);
  EXPECT_EQ(st["connections_total"], 3500);
  EXPECT_EQ(st["connected"], 0);
  // Each connection holds ~330 kB while open (one maximal message + one read); after
  // they close the daemon must give it back: allow 8 MB of allocator slack.
  EXPECT_LT(after - before, 8 * 1024) << before << " kB -> " << after << " kB";
  EXPECT_TRUE(d.alive());
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonFaults, bad_api_requests_get_400_naming_the_key_and_are_counted) {
  TempDir dir;
  Daemon d(dir.path(), config(dir, dir / "rec"));
  ASSERT_TRUE(d.running());
  auto r = d.http("POST", "/api/runs/start", "{not json");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("invalid JSON"), std::string::npos);
  r = d.http("POST", "/api/runs/start", R"({"label":"a","colour":"red"})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("colour"), std::string::npos) << r.body;
  r = d.http("POST", "/api/runs/start", R"({"filling_rate":1.5})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("filling_rate"), std::string::npos) << r.body;
  r = d.http("POST", "/api/runs/start", R"({"sensor_id":"nope"})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("nope"), std::string::npos);
  r = d.http("GET", "/api/live?sensor=nope");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(d.http("GET", "/no/such/page").status, 404);
  EXPECT_EQ(d.http("POST", "/metrics", "{}").status, 405);
  EXPECT_EQ(d.status()["api_errors"], 7);
  // Prometheus text format: every non-comment line is `name{labels} number`.
  const auto m = d.http("GET", "/metrics");
  EXPECT_EQ(m.status, 200);
  const std::regex sample(R"re(^[a-zA-Z_:][a-zA-Z0-9_:]*(\{[a-zA-Z_][a-zA-Z0-9_]*="[^"]*"(,[a-zA-Z_][a-zA-Z0-9_]*="[^"]*")*\})? -?[0-9.e+-]+$)re");
  std::istringstream lines(m.body);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_TRUE(std::regex_match(line, sample)) << line;
    ++n;
  }
  EXPECT_GT(n, 20);
  EXPECT_NE(m.body.find("pdrig_api_errors_total 7"), std::string::npos);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonFaults, unwritable_recording_folder_is_reported_and_acquisition_continues) {
  TempDir dir;
  std::ofstream(dir / "a-file") << "x";
  Daemon d(dir.path(), config(dir, dir / "a-file" / "rec"));  // a folder below a regular file
  ASSERT_TRUE(d.running()) << d.log();
  Client c(d.port("binary_tcp_port"));
  c.send(frame("bearing-cap", 0, 1000, 0.0f));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const auto st = d.status();
  EXPECT_EQ(st["recorder_errors"], 1);
  EXPECT_EQ(st["recorder"].get<std::string>().rfind("failed", 0), 0u) << st.dump();
  EXPECT_EQ(st["sensors"][0]["frames_received"], 1000);
  const auto live = d.http("GET", "/api/live?sensor=bearing-cap").json();
  EXPECT_EQ(live["frames_total"], 1000);
  EXPECT_NE(d.log().find("acquisition continues without recording"), std::string::npos);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonFaults, token_is_required_when_configured) {
  TempDir dir;
  std::string cfg = pdrig::test::daemon_config(dir / "rec");
  cfg.replace(cfg.find("\"max_connections\""), 0, "\"token\": \"0123456789abcdef0123\", ");
  std::ofstream(dir / "rig.json") << cfg;
  Daemon d(dir.path(), dir / "rig.json");
  ASSERT_TRUE(d.running()) << d.log();
  EXPECT_EQ(d.http("GET", "/api/status").status, 401);
  EXPECT_EQ(d.http("GET", "/api/status", "", "wrong").status, 401);
  EXPECT_EQ(d.http("GET", "/api/status", "", "0123456789abcdef0123").status, 200);
  EXPECT_EQ(d.http("GET", "/metrics").status, 401);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonFaults, config_errors_name_the_key) {
  TempDir dir;
  std::string cfg = pdrig::test::daemon_config(dir / "rec");
  cfg.replace(cfg.find("\"127.0.0.1\""), 11, "\"0.0.0.0\"");  // not loopback and no token
  std::ofstream(dir / "rig.json") << cfg;
  int code = 0;
  const std::string out = pdrig::test::run_command(std::string(PDRIG_BINARY) + " serve --config " +
                                                       (dir / "rig.json").string() + " 2>&1", &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(out.find("listen.token"), std::string::npos) << out;
}
