// Load benchmark for the acquisition daemon: N sensor clients stream three-axis float32
// frames over loopback TCP into `pdrig serve`, paced at the sensor rate (default 64 x
// 25.6 kHz) or as fast as possible (--max). Reports loss (frames sent vs recorded and
// lost counters: must be 0), aggregate ingest-and-record rate in samples/s (frames x
// axes), daemon CPU per sensor and daemon peak memory; then moves the same number of
// bytes through a raw loopback TCP sink (the peer: read() into a buffer, nothing else)
// and prints the daemon's rate as a fraction of raw loopback.
// --with-twin CASE.json runs the daemon with that case as its live twin's simulation
// (docs/live-twin.md): one point (--point-rpm, --point-fill; default 300 rpm, 88 %) is
// queued before streaming starts and simulates in a child process beside acquisition,
// and sensor s0 has a run open at that point; reports, besides the loss and CPU figures
// (the daemon process alone; the simulator child is another process), whether the
// point ran during streaming and the latency from the point becoming done in /api/sim
// to its overlay appearing in /api/live?sensor=s0 (both polled every 20 ms).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <utility>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daq/stream/frame_codec.hpp"

extern char** environ;
namespace asio = boost::asio;
namespace fs = std::filesystem;
using clk = std::chrono::steady_clock;

namespace {

nlohmann::json http_get(int port, const std::string& target, const std::string& post_body = "") {
  namespace http = boost::beast::http;
  asio::io_context io;
  boost::beast::tcp_stream s(io);
  s.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  http::request<http::string_body> req(post_body.empty() ? http::verb::get : http::verb::post, target, 11);
  req.set(http::field::host, "127.0.0.1");
  if (!post_body.empty()) {
    req.set(http::field::content_type, "application/json");
    req.body() = post_body;
    req.prepare_payload();
  }
  http::write(s, req);
  boost::beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(s, b, res);
  return nlohmann::json::parse(res.body());
}

double cpu_s(int pid) {  // utime + stime of a process
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  auto p = s.rfind(')');
  std::istringstream ss(s.substr(p + 2));
  std::string f;
  long long ut = 0, st = 0;
  for (int i = 3; i <= 15; ++i) {
    ss >> f;
    if (i == 14) ut = std::stoll(f);
    if (i == 15) st = std::stoll(f);
  }
  return static_cast<double>(ut + st) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

long peak_rss_kb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

/// Raw loopback peer: one sender and one reader thread move `bytes` in 64 KiB writes.
double raw_loopback_bytes_per_s(std::size_t bytes, int connections) {
  asio::io_context io;
  asio::ip::tcp::acceptor acc(io, {asio::ip::make_address("127.0.0.1"), 0});
  const auto port = acc.local_endpoint().port();
  std::vector<std::thread> readers, writers;
  const std::size_t per = bytes / static_cast<std::size_t>(connections);
  const auto t0 = clk::now();
  for (int c = 0; c < connections; ++c) {
    writers.emplace_back([&, port] {
      asio::io_context wio;
      asio::ip::tcp::socket s(wio);
      s.connect({asio::ip::make_address("127.0.0.1"), port});
      std::vector<char> buf(65536, 1);
      for (std::size_t sent = 0; sent < per; sent += buf.size()) asio::write(s, asio::buffer(buf));
    });
    auto sock = std::make_shared<asio::ip::tcp::socket>(acc.accept());
    readers.emplace_back([sock] {
      std::vector<char> buf(65536);
      boost::system::error_code ec;
      while (!ec) sock->read_some(asio::buffer(buf), ec);
    });
  }
  for (auto& t : writers) t.join();
  for (auto& t : readers) t.join();
  return static_cast<double>(per * static_cast<std::size_t>(connections)) /
         std::chrono::duration<double>(clk::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  int sensors = 64;
  double rate = 25600, seconds = 10;
  bool max = false;
  std::string twin_case;
  double point_rpm = 300, point_fill = 0.88;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--with-twin" && i + 1 < argc) twin_case = fs::absolute(argv[++i]).string();
    else if (a == "--point-rpm" && i + 1 < argc) point_rpm = std::stod(argv[++i]);
    else if (a == "--point-fill" && i + 1 < argc) point_fill = std::stod(argv[++i]);
    else if (a == "--sensors" && i + 1 < argc) sensors = std::stoi(argv[++i]);
    else if (a == "--rate" && i + 1 < argc) rate = std::stod(argv[++i]);
    else if (a == "--seconds" && i + 1 < argc) seconds = std::stod(argv[++i]);
    else if (a == "--max") max = true;
    else {
      std::printf("usage: stream_load_bench [--sensors N] [--rate HZ] [--seconds S] [--max]\n"
                  "                         [--with-twin CASE.json [--point-rpm N] [--point-fill F]]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  const fs::path dir = fs::temp_directory_path() / ("pdrig-stream-bench-" + std::to_string(getpid()));
  fs::create_directories(dir);
  nlohmann::json cfg = {
      {"session", {{"id_prefix", "bench"}, {"recording_folder", (dir / "rec").string()}, {"flush_interval_s", 0.5}}},
      {"rig", {{"name", "bench"}, {"driver_teeth", 30}, {"driven_teeth", 90}}},
      {"listen", {{"address", "127.0.0.1"}, {"binary_tcp_port", 0}, {"text_tcp_port", -1}, {"udp_port", -1},
                  {"http_port", 0}, {"max_connections", 4096}, {"idle_timeout_s", 60}}},
      {"limits", {{"queue_bytes_per_sensor", 8 << 20}, {"shutdown_grace_s", 30}}},
      {"sensors", nlohmann::json::array()}};
  for (int s = 0; s < sensors; ++s)
    cfg["sensors"].push_back({{"id", "s" + std::to_string(s)}, {"sample_rate_hz", rate}, {"axes", {"x", "y", "z"}}});
  if (!twin_case.empty())
    cfg["simulation"] = {{"case", twin_case}, {"jobs", 1}, {"threads_per_job", 1}, {"nice", 10},
                         {"cache_folder", (dir / "sim-cache").string()}};
  std::ofstream(dir / "rig.json") << cfg.dump(2);
  const std::string cmd = std::string("exec ") + PDRIG_BINARY + " serve --config " + (dir / "rig.json").string() +
                          " --port-file " + (dir / "ports.json").string() + " --log-level warn 2>" +
                          (dir / "serve.log").string();
  const char* sargv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid;
  posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(sargv), environ);
  while (!fs::exists(dir / "ports.json")) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  nlohmann::json ports;
  std::ifstream(dir / "ports.json") >> ports;
  const int data_port = ports["binary_tcp_port"], http_port = ports["http_port"];

  const std::size_t block = 512;  // frames per message (20 ms at 25.6 kHz)
  const std::uint64_t frames_per_sensor = static_cast<std::uint64_t>(rate * seconds) / block * block;
  std::atomic<std::uint64_t> sent_frames{0}, sent_bytes{0};
  // Live twin: the point queued and a run open at it on s0, then a poller that stamps
  // the point's "done" in /api/sim and its overlay in /api/live.
  std::atomic<bool> poll_stop{false};
  std::atomic<double> t_running{-1}, t_done{-1}, t_overlay{-1};
  std::thread twin_poller;
  const auto tw0 = clk::now();
  if (!twin_case.empty()) {
    const std::string pt = "{\"speed_rpm\": " + std::to_string(point_rpm) + ", \"filling_rate\": " + std::to_string(point_fill);
    http_get(http_port, "/api/sim/points", "{\"points\": [" + pt + "}]}");
    http_get(http_port, "/api/runs/start", pt + ", \"sensor_id\": \"s0\", \"label\": \"twin-point\"}");
    twin_poller = std::thread([&] {
      while (!poll_stop && t_overlay < 0) {
        const double now = std::chrono::duration<double>(clk::now() - tw0).count();
        try {
          const nlohmann::json sim = http_get(http_port, "/api/sim");  // kept: the loop reads into it
          for (const auto& p : sim["points"]) {
            if (p["state"] == "running" && t_running < 0) t_running = now;
            if (p["state"] == "done" && t_done < 0) t_done = now;
          }
          if (t_done >= 0 && !http_get(http_port, "/api/live?sensor=s0")["simulated"].is_null())
            t_overlay = std::chrono::duration<double>(clk::now() - tw0).count();
        } catch (const std::exception&) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  const double cpu0 = cpu_s(pid);
  const auto t0 = clk::now();
  std::vector<std::thread> clients;
  const int threads = std::min(sensors, 8);  // each thread drives several sensor connections
  for (int t = 0; t < threads; ++t)
    clients.emplace_back([&, t] {
      asio::io_context io;
      std::vector<std::unique_ptr<asio::ip::tcp::socket>> socks;
      std::vector<std::vector<std::uint8_t>> msgs;
      std::vector<int> ids;
      for (int s = t; s < sensors; s += threads) {
        auto so = std::make_unique<asio::ip::tcp::socket>(io);
        so->connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(data_port)});
        socks.push_back(std::move(so));
        ids.push_back(s);
      }
      pdrig::daq::stream::Frame f;
      f.sample_rate_hz = rate;
      f.samples.resize(block * 3);
      std::vector<std::uint8_t> bytes;
      for (std::uint64_t first = 0; first < frames_per_sensor; first += block) {
        if (!max)
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<clk::duration>(
                                                 std::chrono::duration<double>(static_cast<double>(first) / rate)));
        for (std::size_t k = 0; k < socks.size(); ++k) {
          f.sensor_id = std::to_string(ids[k]);
          f.sensor_id.insert(f.sensor_id.begin(), 's');  // not "s" + ...: GCC 12's false -Wrestrict
          f.first_sample_index = first;
          f.sequence = static_cast<std::uint32_t>(first / block);
          for (std::size_t v = 0; v < f.samples.size(); ++v) f.samples[v] = static_cast<float>((first * 3 + v) % 1000);
          bytes.clear();
          pdrig::daq::stream::encode_frame(f, bytes);
          asio::write(*socks[k], asio::buffer(bytes));
          sent_frames += block;
          sent_bytes += bytes.size();
        }
      }
    });
  for (auto& c : clients) c.join();
  const std::uint64_t expect = frames_per_sensor * static_cast<std::uint64_t>(sensors);
  std::uint64_t recorded = 0, lost = 0;
  while (true) {
    auto st = http_get(http_port, "/api/status");
    recorded = lost = 0;
    for (auto& s : st["sensors"]) {
      recorded += s["frames_recorded"].get<std::uint64_t>();
      lost += s["lost_samples"].get<std::uint64_t>() + s["udp_overrun_samples"].get<std::uint64_t>();
    }
    if (recorded >= expect || std::chrono::duration<double>(clk::now() - t0).count() > seconds * 20 + 60) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double elapsed = std::chrono::duration<double>(clk::now() - t0).count();
  const double cpu = cpu_s(pid) - cpu0;
  const long rss = peak_rss_kb(pid);
  const double stream_end_s = std::chrono::duration<double>(clk::now() - tw0).count();
  if (twin_poller.joinable()) {  // the point may finish after the streams: wait for it (at most 30 min)
    while (t_overlay < 0 && std::chrono::duration<double>(clk::now() - tw0).count() < 1800)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    poll_stop = true;
    twin_poller.join();
  }
  kill(pid, SIGTERM);
  waitpid(pid, nullptr, 0);
  std::uintmax_t file_bytes = 0;
  for (auto& e : fs::directory_iterator(dir / "rec")) file_bytes += fs::file_size(e.path());

  const double samples_per_s = static_cast<double>(recorded) * 3 / elapsed;
  std::printf("stream_load_bench: %d sensors x %.0f Hz x 3 axes, %s, %.1f s of data per sensor\n", sensors, rate,
              max ? "unpaced (--max)" : "paced at the sensor rate", static_cast<double>(frames_per_sensor) / rate);
  std::printf("  frames sent %llu, recorded %llu, lost %llu -> %s\n", (unsigned long long)sent_frames.load(),
              (unsigned long long)recorded, (unsigned long long)lost,
              recorded == expect && lost == 0 ? "zero loss" : "LOSS");
  std::printf("  ingest+record: %.3g samples/s (%.3g MB/s on the wire) over %.2f s wall\n", samples_per_s,
              static_cast<double>(sent_bytes.load()) / elapsed / 1e6, elapsed);
  std::printf("  daemon CPU %.2f s = %.1f %% of one core, %.3f %% per sensor; peak RSS %.1f MB; file %.1f MB\n", cpu,
              100 * cpu / elapsed, 100 * cpu / elapsed / sensors, static_cast<double>(rss) / 1024,
              static_cast<double>(file_bytes) / 1e6);
  if (!twin_case.empty()) {
    std::printf("  live twin (%s, point %.0f rpm %.4g %%, nice 10): running from %.2f s, done at %.2f s (streams %.2f-%.2f s: "
                "%s); overlay in /api/live %.0f ms after done (polled every 20 ms)\n",
                twin_case.c_str(), point_rpm, point_fill * 100, t_running.load(), t_done.load(),
                std::chrono::duration<double>(t0 - tw0).count(), stream_end_s,
                t_running >= 0 && t_running < stream_end_s ? "simulator busy during streaming" : "SIMULATOR NOT BUSY",
                (t_overlay - t_done) * 1000);
  }
  const double raw = raw_loopback_bytes_per_s(sent_bytes.load(), std::min(sensors, 8));
  const double raw_samples = raw / 4;  // float32 samples per second through bare loopback
  std::printf("  raw loopback peer: %.3g float32 samples/s (%.3g MB/s)\n", raw_samples, raw / 1e6);
  std::printf("  ratio daemon / raw loopback: %.4f  (vs 900e6 samples/s reference: %.4f)\n", samples_per_s / raw_samples,
              samples_per_s / 900e6);
  fs::remove_all(dir);
  return recorded == expect && lost == 0 ? 0 : 1;
}
