// Live data by server-sent events (GET /api/events), read with a raw socket client
// that parses the text/event-stream format itself (WHATWG HTML, "Server-sent events":
// "event:" and "data:" lines, a blank line ends an event). Checks: the events carry
// exactly the JSON of /api/live (compared while no data flows, so both see the same
// samples), new samples appear in later events without any request, the rate is the
// documented ~4 Hz, a status event follows every fourth live event, and bad or
// abandoned streams never harm the daemon.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <fstream>
#include <optional>

#include "daq/stream/frame_codec.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/verification/daemon/daemon_harness.hpp"

using pdrig::test::Daemon;
using pdrig::test::TempDir;
using nlohmann::json;
namespace asio = boost::asio;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Event {
  std::string type = "message";
  std::string data;
  Clock::time_point at;
};

class EventClient {
 public:
  EventClient(int port, const std::string& target) {
    s_.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
    timeval tv{0, 200000};  // reads wake up every 0.2 s so timeouts are honoured
    setsockopt(s_.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    asio::write(s_, asio::buffer("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\n\r\n"));
  }
  /// The response header (up to the blank line), or "" on timeout / close.
  std::string header(double timeout_s = 5) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      const auto at = buf_.find("\r\n\r\n");
      if (at != std::string::npos) {
        std::string h = buf_.substr(0, at + 4);
        buf_.erase(0, at + 4);
        return h;
      }
      if (!fill()) return "";
    }
    return "";
  }
  /// The next complete event, or nothing on timeout / close.
  std::optional<Event> next(double timeout_s = 5) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      const auto at = buf_.find("\n\n");
      if (at != std::string::npos) {
        const std::string block = buf_.substr(0, at + 1);
        buf_.erase(0, at + 2);
        Event e;
        e.at = Clock::now();
        bool any = false;
        std::size_t pos = 0;
        while (pos < block.size()) {
          const auto nl = block.find('\n', pos);
          const std::string line = block.substr(pos, nl - pos);
          pos = nl + 1;
          if (line.rfind("event: ", 0) == 0) e.type = line.substr(7);
          if (line.rfind("data: ", 0) == 0) {
            e.data += (any ? "\n" : "") + line.substr(6);
            any = true;
          }
        }
        if (any) return e;  // blocks without data (retry:, comments) are not events
        continue;
      }
      if (!fill()) return std::nullopt;
    }
    return std::nullopt;
  }
  /// The next event of `type`, skipping others.
  std::optional<Event> next_of(const std::string& type, double timeout_s = 5) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end)
      if (auto e = next(std::chrono::duration<double>(end - Clock::now()).count()); e && e->type == type) return e;
    return std::nullopt;
  }
  asio::ip::tcp::socket& socket() { return s_; }

 private:
  bool fill() {
    char tmp[65536];
    boost::system::error_code ec;
    const std::size_t n = s_.read_some(asio::buffer(tmp), ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) return true;
    if (ec) return false;
    buf_.append(tmp, n);
    return true;
  }
  asio::io_context io_;
  asio::ip::tcp::socket s_{io_};
  std::string buf_;
};

void send_frames(int port, std::uint64_t first, std::size_t n) {
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  pdrig::daq::stream::Frame f;
  f.sensor_id = "bearing-cap";
  f.first_sample_index = first;
  f.sample_rate_hz = 6400;
  for (std::size_t k = 0; k < 3 * n; ++k) f.samples.push_back(std::sin(0.01f * static_cast<float>(first * 3 + k)));
  std::vector<std::uint8_t> b;
  pdrig::daq::stream::encode_frame(f, b);
  asio::write(s, asio::buffer(b));
  s.shutdown(asio::ip::tcp::socket::shutdown_send);
}

fs::path config(const TempDir& dir, const std::string& token = "") {
  std::string cfg = pdrig::test::daemon_config(dir / "rec");
  if (!token.empty()) cfg.replace(cfg.find("\"max_connections\""), 0, "\"token\": \"" + token + "\", ");
  std::ofstream(dir / "rig.json") << cfg;
  return dir / "rig.json";
}

}  // namespace

TEST(DaemonEvents, push_the_json_of_api_live_at_4_hz_and_follow_new_samples) {
  TempDir dir;
  Daemon d(dir.path(), config(dir));
  ASSERT_TRUE(d.running()) << d.log();
  send_frames(d.port("binary_tcp_port"), 0, 4000);
  ASSERT_TRUE(d.wait_recorded(4000, 10));

  EventClient c(d.port("http_port"), "/api/events?sensor=bearing-cap");
  const std::string h = c.header();
  EXPECT_EQ(h.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << h;
  EXPECT_NE(h.find("Content-Type: text/event-stream\r\n"), std::string::npos) << h;
  EXPECT_NE(h.find("Cache-Control: no-store\r\n"), std::string::npos) << h;

  // While nothing is streaming, every live event equals /api/live exactly.
  const json api = d.http("GET", "/api/live?sensor=bearing-cap").json();
  ASSERT_EQ(api["frames_total"], 4000);
  std::vector<Event> live;
  int status_events = 0;
  while (!(live.size() == 9 && status_events == 3) && live.size() < 10) {
    auto e = c.next(3);
    ASSERT_TRUE(e) << "event stream stalled after " << live.size() << " live events";
    if (e->type == "status") {
      ++status_events;
      const json st = json::parse(e->data);
      EXPECT_EQ(st["sensors"][0]["frames_received"], 4000);
      EXPECT_EQ(st["runs"], json::array());
      continue;
    }
    ASSERT_EQ(e->type, "live");
    EXPECT_EQ(json::parse(e->data), api) << "live event " << live.size();
    live.push_back(*e);
  }
  // One status event after the 1st, 5th and 9th live events.
  ASSERT_EQ(live.size(), 9u);
  EXPECT_EQ(status_events, 3);
  // 8 intervals at the documented 250 ms: the server schedules at a fixed rate and never
  // faster, so the mean interval is >= 0.25 s less read jitter (0.23 s); the upper bound
  // 0.5 s (2 Hz) leaves room for a loaded 2-core test machine.
  const double mean_s = std::chrono::duration<double>(live.back().at - live.front().at).count() / 8;
  EXPECT_GE(mean_s, 0.23);
  EXPECT_LE(mean_s, 0.5);

  // New samples show up in later events without any request from this client.
  send_frames(d.port("binary_tcp_port"), 4000, 640);
  bool seen = false;
  for (int i = 0; i < 20 && !seen; ++i) {
    auto e = c.next_of("live", 3);
    ASSERT_TRUE(e);
    const auto n = json::parse(e->data)["frames_total"].get<long>();
    EXPECT_TRUE(n == 4000 || n == 4640) << n;
    seen = n == 4640;
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonEvents, bad_and_abandoned_streams_do_not_harm_the_daemon) {
  TempDir dir;
  Daemon d(dir.path(), config(dir, "0123456789abcdef0123"));
  ASSERT_TRUE(d.running()) << d.log();
  const int port = d.port("http_port");
  {
    EventClient no_token(port, "/api/events?sensor=bearing-cap");
    EXPECT_EQ(no_token.header().rfind("HTTP/1.1 401", 0), 0u);
    EventClient unknown(port, "/api/events?sensor=nope&token=0123456789abcdef0123");
    const std::string h = unknown.header();
    EXPECT_EQ(h.rfind("HTTP/1.1 400", 0), 0u) << h;
  }
  // EventSource cannot send headers: the token as a query parameter is accepted.
  std::vector<std::unique_ptr<EventClient>> clients;
  for (int i = 0; i < 64; ++i) {
    clients.push_back(std::make_unique<EventClient>(port, "/api/events?sensor=bearing-cap&token=0123456789abcdef0123"));
    ASSERT_EQ(clients.back()->header().rfind("HTTP/1.1 200", 0), 0u) << i;
  }
  EventClient over(port, "/api/events?sensor=bearing-cap&token=0123456789abcdef0123");
  EXPECT_EQ(over.header().rfind("HTTP/1.1 503", 0), 0u);  // bounded: 64 streams at most
  // Abandon them all abruptly (no FIN handshake on half of them).
  for (std::size_t i = 0; i < clients.size(); ++i) {
    if (i % 2) clients[i]->socket().set_option(asio::socket_base::linger(true, 0));
    clients[i].reset();
  }
  // The daemon notices within a few event intervals (a write fails), frees every slot
  // and keeps serving: 64 new streams open again.
  bool reopened = false;
  for (int attempt = 0; attempt < 20 && !reopened; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    std::vector<std::unique_ptr<EventClient>> again;
    reopened = true;
    for (int i = 0; i < 64 && reopened; ++i) {
      again.push_back(std::make_unique<EventClient>(port, "/api/events?sensor=bearing-cap&token=0123456789abcdef0123"));
      reopened = again.back()->header().rfind("HTTP/1.1 200", 0) == 0;
    }
    reopened = reopened && again.back()->next_of("live", 2).has_value();
  }
  EXPECT_TRUE(reopened);
  EXPECT_TRUE(d.alive());
  EXPECT_EQ(d.http("GET", "/api/status", "", "0123456789abcdef0123").status, 200);
  EXPECT_EQ(d.stop(), 0);
}
