// pdrig replay: streams a recorded session into a daemon exactly as a sensor would
// (docs/stream-protocol.md): binary frames over TCP or UDP, or text lines over TCP,
// paced at real time times --speed (or as fast as possible), with the runs of the
// file sent as in-band control messages at their exact sample positions, and the
// file's sequence gaps reproduced as jumps in the stream sample index.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <utility>  // before Asio (Boost 1.74)

#include <boost/asio.hpp>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "daq/recording_reader.hpp"
#include "daq/stream/control.hpp"
#include "daq/stream/frame_codec.hpp"
#include "daq/stream/text_codec.hpp"

namespace pdrig::app {

namespace asio = boost::asio;
using namespace daq::stream;

namespace {

struct Event {
  std::int64_t row;  // file row at which it happens
  bool start;        // stops sort before starts at the same row
  std::size_t run;
};

struct SensorStream {
  std::size_t index = 0;
  daq::SensorInfo info;
  std::unique_ptr<daq::SampleSource> source;
  std::int64_t rows = 0, next_row = 0;
  std::vector<Event> events;
  std::size_t next_event = 0;
  std::vector<daq::Gap> gaps;  // lost > 0 only, by row
  std::size_t next_gap = 0;
  std::int64_t index_offset = 0;  // stream index = row + lost samples before it
  std::uint32_t sequence = 0;
  std::unique_ptr<asio::ip::tcp::socket> text_socket;
};

std::pair<std::string, std::string> split_host_port(const std::string& to) {
  auto colon = to.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == to.size())
    throw config::ConfigError("--to " + to + ": expected HOST:PORT, e.g. 127.0.0.1:5555");
  return {to.substr(0, colon), to.substr(colon + 1)};
}

}  // namespace

int run_replay(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig replay SESSION.h5 --to HOST:PORT [--speed 10|max] [--mode binary|text|udp]\n\n"
      "Streams a recorded session into a pdrig daemon as a sensor would: every sensor of\n"
      "the file, paced at real time x --speed, with each run's start and stop sent as a\n"
      "control message at its exact sample. PORT is the daemon's binary TCP port\n"
      "(--mode binary), text port (--mode text) or UDP port (--mode udp).";
  po::options_description opts;
  opts.add_options()
    ("file", po::value<std::string>(), "session file (.h5)")
    ("to", po::value<std::string>(), "daemon address HOST:PORT")
    ("speed", po::value<std::string>()->default_value("1"), "pace: real time x this factor, or 'max'")
    ("mode", po::value<std::string>()->default_value("binary"), "binary, text or udp")
    ("block-frames", po::value<int>()->default_value(256), "frames per message (binary, udp; 1-8192)")
    ("no-runs", po::bool_switch(), "do not send run start/stop messages")
    ("quiet,q", po::bool_switch(), "no progress output");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto vm = parse(argc, argv, usage, opts, pos);
  if (!vm) return 0;
  if (!vm->count("file")) throw config::ConfigError("SESSION.h5 is required");
  if (!vm->count("to")) throw config::ConfigError("--to HOST:PORT is required");
  const std::string mode = (*vm)["mode"].as<std::string>();
  if (mode != "binary" && mode != "text" && mode != "udp")
    throw config::ConfigError("--mode " + mode + ": expected binary, text or udp");
  const std::string speed_text = (*vm)["speed"].as<std::string>();
  double speed = 0;  // 0 = max
  if (speed_text != "max") {
    try {
      speed = std::stod(speed_text);
    } catch (...) {
      speed = -1;
    }
    if (!(speed > 0)) throw config::ConfigError("--speed " + speed_text + ": expected a factor > 0 or 'max'");
  }
  const int block = (*vm)["block-frames"].as<int>();
  if (block < 1 || block > 8192 || (mode == "udp" && block > 4096))
    throw config::ConfigError("--block-frames " + std::to_string(block) + ": expected 1-8192 (udp: 1-4096)");
  const bool quiet = (*vm)["quiet"].as<bool>(), send_runs = !(*vm)["no-runs"].as<bool>();

  daq::RecordingReader reader((*vm)["file"].as<std::string>());
  const auto& session = reader.session();
  std::vector<SensorStream> streams;
  for (std::size_t i = 0; i < session.sensors.size(); ++i) {
    SensorStream s;
    s.index = i;
    s.info = session.sensors[i];
    s.source = reader.open_sensor(i);
    s.rows = static_cast<std::int64_t>(*s.source->info().frame_count);
    for (std::size_t r = 0; r < session.runs.size() && send_runs; ++r) {
      const auto& run = session.runs[r];
      if (run.sensor_id != s.info.id) continue;
      s.events.push_back({run.first_sample, true, r});
      s.events.push_back({run.first_sample + run.sample_count, false, r});
    }
    std::sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) {
      return a.row != b.row ? a.row < b.row : (!a.start && b.start);
    });
    for (const auto& g : session.gaps[i])
      if (g.lost_samples > 0) s.gaps.push_back(g);
    std::sort(s.gaps.begin(), s.gaps.end(), [](auto& a, auto& b) { return a.sample_index < b.sample_index; });
    streams.push_back(std::move(s));
  }

  asio::io_context io;
  const auto [host, port] = split_host_port((*vm)["to"].as<std::string>());
  asio::ip::tcp::resolver resolver(io);
  asio::ip::tcp::socket tcp_socket(io);
  asio::ip::udp::socket udp_socket(io);
  asio::ip::udp::endpoint udp_target;
  auto connect_tcp = [&](asio::ip::tcp::socket& sock) {
    boost::system::error_code ec;
    asio::connect(sock, resolver.resolve(host, port), ec);
    if (ec) throw config::ConfigError("--to " + host + ":" + port + ": cannot connect: " + ec.message());
    sock.set_option(asio::ip::tcp::no_delay(true));
  };
  if (mode == "binary") connect_tcp(tcp_socket);
  if (mode == "udp") {
    asio::ip::udp::resolver ur(io);
    udp_target = *ur.resolve(host, port).begin();
    udp_socket.open(udp_target.protocol());
  }
  if (mode == "text")
    for (auto& s : streams) {
      s.text_socket = std::make_unique<asio::ip::tcp::socket>(io);
      connect_tcp(*s.text_socket);
      TextHeader h;
      h.sensor_id = s.info.id;
      h.sample_rate_hz = s.info.sample_rate_hz;
      h.axes = s.info.axes;
      h.t0_utc_ns = s.info.t0_utc_ns;
      asio::write(*s.text_socket, asio::buffer(encode_text_header(h)));
    }

  std::vector<std::uint8_t> bytes;
  std::string text;
  std::uint64_t sent_frames = 0, sent_messages = 0, sent_bytes = 0;
  auto send_binary = [&](const Frame& f) {
    bytes.clear();
    encode_frame(f, bytes);
    if (mode == "udp") udp_socket.send_to(asio::buffer(bytes), udp_target);
    else asio::write(tcp_socket, asio::buffer(bytes));
    sent_messages++;
    sent_bytes += bytes.size();
  };
  auto send_control = [&](SensorStream& s, const RunCommand& c) {
    if (mode == "text") {
      text = "!" + to_json(c) + "\n";
      asio::write(*s.text_socket, asio::buffer(text));
      sent_bytes += text.size();
      return;
    }
    Frame f;
    f.kind = FrameKind::control;
    f.sensor_id = s.info.id;
    f.control_json = to_json(c);
    send_binary(f);
  };
  auto fire_events = [&](SensorStream& s) {
    while (s.next_event < s.events.size() && s.events[s.next_event].row == s.next_row) {
      const Event& e = s.events[s.next_event++];
      const auto& run = session.runs[e.run];
      RunCommand c;
      c.action = e.start ? RunCommand::Action::start : RunCommand::Action::stop;
      if (e.start) {
        c.label = run.label;
        c.speed_rpm = run.speed_rpm;
        c.filling_rate = run.filling_rate;
        c.particle_material = run.particle_material;
        c.particle_diameter_m = run.particle_diameter_m;
        c.start_utc_ns = run.start_utc_ns;
      }
      send_control(s, c);
    }
  };

  const auto t_start = std::chrono::steady_clock::now();
  std::vector<float> buf;
  double last_progress = 0;
  while (true) {
    // Next message from the sensor whose next frame is earliest in stream time.
    SensorStream* s = nullptr;
    double best = 0;
    for (auto& c : streams) {
      if (c.next_row >= c.rows) continue;
      const double t = static_cast<double>(c.next_row + c.index_offset) / c.info.sample_rate_hz;
      if (!s || t < best) {
        s = &c;
        best = t;
      }
    }
    if (!s) break;
    fire_events(*s);
    while (s->next_gap < s->gaps.size() && s->gaps[s->next_gap].sample_index <= s->next_row)
      s->index_offset += s->gaps[s->next_gap++].lost_samples;
    std::int64_t n = std::min<std::int64_t>(block, s->rows - s->next_row);
    if (s->next_event < s->events.size()) n = std::min(n, s->events[s->next_event].row - s->next_row);
    if (s->next_gap < s->gaps.size()) n = std::min(n, s->gaps[s->next_gap].sample_index - s->next_row);
    if (mode == "text") n = std::min<std::int64_t>(n, 1024);
    const std::size_t axes = s->info.axes.size();
    buf.resize(static_cast<std::size_t>(n) * axes);
    const std::size_t got = s->source->read(buf);
    if (got != static_cast<std::size_t>(n)) throw daq::FormatError(s->info.id + ": short read from the session file");
    const std::uint64_t first_index = static_cast<std::uint64_t>(s->next_row + s->index_offset);
    if (speed > 0) {
      const double due_s = static_cast<double>(first_index) / s->info.sample_rate_hz / speed;
      std::this_thread::sleep_until(t_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  std::chrono::duration<double>(due_s)));
    }
    if (mode == "text") {
      text.clear();
      for (std::int64_t k = 0; k < n; ++k)
        encode_text_sample(static_cast<double>(first_index + static_cast<std::uint64_t>(k)) / s->info.sample_rate_hz,
                           std::span<const float>(buf.data() + k * static_cast<std::int64_t>(axes), axes), text);
      asio::write(*s->text_socket, asio::buffer(text));
      sent_bytes += text.size();
      sent_messages++;
    } else {
      Frame f;
      f.sensor_id = s->info.id;
      f.sequence = s->sequence++;
      f.first_sample_index = first_index;
      f.first_sample_utc_ns = s->info.t0_utc_ns + static_cast<std::int64_t>(std::llround(
                                                      static_cast<double>(first_index) * 1e9 / s->info.sample_rate_hz));
      f.sample_rate_hz = s->info.sample_rate_hz;
      f.axes = static_cast<std::uint8_t>(axes);
      f.samples = buf;
      send_binary(f);
    }
    s->next_row += n;
    sent_frames += static_cast<std::uint64_t>(n);
    if (s->next_row == s->rows) fire_events(*s);  // runs ending at the last frame
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (!quiet && el - last_progress > 1.0) {
      last_progress = el;
      std::fprintf(stderr, "replay: %llu frames sent (%.1f s)\n", static_cast<unsigned long long>(sent_frames), el);
    }
  }
  boost::system::error_code ec;
  if (mode == "binary") tcp_socket.shutdown(asio::ip::tcp::socket::shutdown_send, ec);
  for (auto& s : streams)
    if (s.text_socket) s.text_socket->shutdown(asio::ip::tcp::socket::shutdown_send, ec);
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (!quiet)
    std::fprintf(stderr, "replay: done, %llu frames in %llu messages (%llu bytes) in %.2f s\n",
                 static_cast<unsigned long long>(sent_frames), static_cast<unsigned long long>(sent_messages),
                 static_cast<unsigned long long>(sent_bytes), el);
  return 0;
}

namespace {
const Registration register_replay{{"replay", "stream a recorded session into a daemon as a sensor would", &run_replay}};
}  // namespace

}  // namespace pdrig::app
