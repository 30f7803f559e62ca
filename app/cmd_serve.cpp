// pdrig serve: the live acquisition daemon. Loads the rig config, opens the sensor
// listeners (TCP binary, TCP text, UDP, optionally an MQTT subscriber) and the HTTP server, records into one live
// session file, and on SIGINT/SIGTERM stops accepting, lets open streams drain,
// flushes and closes the file cleanly.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/server/acquisition.hpp"
#include "app/server/daemon_config.hpp"
#include "app/server/http_server.hpp"
#include "app/server/log.hpp"
#include "app/server/sim_twin.hpp"

namespace pdrig::app {

namespace {

void write_port_file(const std::filesystem::path& file, const nlohmann::json& j) {
  const auto tmp = std::filesystem::path(file.string() + ".partial");
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw config::ConfigError("--port-file " + file.string() + ": cannot write");
  }
  std::filesystem::rename(tmp, file);  // readers never see half a file
}

}  // namespace

int run_serve(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig serve --config RIG.json [options]\n\n"
      "Live acquisition daemon: sensors stream binary frames (TCP or UDP) or text lines\n"
      "(TCP) as described in docs/stream-protocol.md, or through an MQTT broker\n"
      "(listen.mqtt: the daemon subscribes to topics carrying either); runs are started\n"
      "and stopped via the HTTP API, the dashboard (http://127.0.0.1:<http_port>/) or\n"
      "control messages in the stream. Everything is recorded into one live HDF5 session\n"
      "file in the recording folder (flushed at least once a second; complete = 1 after a\n"
      "clean stop), with a journal from which `pdrig recover` rebuilds a session cut by a crash.\n"
      "With a \"simulation\" object in the config, the live twin simulates the session's test\n"
      "points in child processes and overlays them on the live view (docs/live-twin.md).\n"
      "Stop with SIGINT or SIGTERM (running simulations are stopped, finished points kept).";
  po::options_description opts;
  opts.add_options()
    ("config,c", po::value<std::string>(), "daemon configuration (see config/rig.json)")
    ("recording-folder", po::value<std::string>(), "override session.recording_folder")
    ("ephemeral-ports", po::bool_switch(), "bind every port to 0 (the OS picks; see --port-file)")
    ("port-file", po::value<std::string>(), "write the bound ports and the session file here (JSON)")
    ("log-level", po::value<std::string>()->default_value("info"), "debug, info, warn or error");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  if (!vm->count("config")) throw config::ConfigError("--config RIG.json is required");
  server::Logger log(server::parse_level((*vm)["log-level"].as<std::string>()));
  server::DaemonConfig cfg = server::load_daemon_config((*vm)["config"].as<std::string>());
  if (vm->count("recording-folder")) {
    const std::filesystem::path old = cfg.recording_folder;
    cfg.recording_folder = (*vm)["recording-folder"].as<std::string>();
    // The twin's default point store lives in the recording folder: follow the override.
    if (cfg.simulation && cfg.simulation->cache_folder == old / "sim-points")
      cfg.simulation->cache_folder = cfg.recording_folder / "sim-points";
  }
  if ((*vm)["ephemeral-ports"].as<bool>()) {
    auto zero = [](int& p) { if (p >= 0) p = 0; };
    zero(cfg.binary_tcp_port);
    zero(cfg.text_tcp_port);
    zero(cfg.udp_port);
    cfg.http_port = 0;
  }

  // Signals are taken by the io_context (signal_set), not by a raw handler.
  boost::asio::io_context stream_io, http_io;
  server::Acquisition acq(cfg, log);
  // The twin is made before anything starts: a bad case or cache folder is refused here.
  std::unique_ptr<server::SimTwin> twin;
  if (cfg.simulation) twin = std::make_unique<server::SimTwin>(cfg, acq, log, std::filesystem::read_symlink("/proc/self/exe"));
  acq.start();
  if (twin) twin->start();
  daq::stream::ListenerOptions lo;
  lo.bind_address = cfg.address;
  lo.binary_tcp_port = cfg.binary_tcp_port;
  lo.text_tcp_port = cfg.text_tcp_port;
  lo.udp_port = cfg.udp_port;
  lo.max_connections = cfg.max_connections;
  lo.idle_timeout_s = cfg.idle_timeout_s;
  daq::stream::StreamListener listener(stream_io, acq, lo);
  // MQTT (listen.mqtt): the subscriber's sink calls run on stream_io like the sockets'.
  std::optional<daq::stream::MqttListener> mqtt;
  if (cfg.mqtt) {
    cfg.mqtt->log = [&log](const std::string& m) { log.log(server::Level::info, "mqtt", m); };
    mqtt.emplace(acq, *cfg.mqtt, &stream_io);
  }
  server::HttpServer http(http_io, acq, log, cfg.address, cfg.http_port, cfg.token, twin.get());

  // Wait briefly for the recorder to name the session file, so the port file has it.
  for (int i = 0; i < 200 && acq.session_file().empty() && acq.status()["recorder"] == "not started"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  nlohmann::json ports = {{"pid", static_cast<long long>(::getpid())},
                          {"address", cfg.address},
                          {"binary_tcp_port", listener.binary_tcp_port()},
                          {"text_tcp_port", listener.text_tcp_port()},
                          {"udp_port", listener.udp_port()},
                          {"http_port", http.port()},
                          {"session_file", acq.session_file()}};
  log.log(server::Level::info, "serve", "listening: " + ports.dump());
  if (vm->count("port-file")) write_port_file((*vm)["port-file"].as<std::string>(), ports);

  // Reorder windows are bounded in time too: held UDP blocks are recorded behind their
  // gap once they waited udp_reorder_hold_s, also when the stream went quiet.
  boost::asio::steady_timer reorder_poll(stream_io);
  std::function<void()> poll = [&] {
    acq.poll_streams();
    reorder_poll.expires_after(std::chrono::milliseconds(50));
    reorder_poll.async_wait([&](boost::system::error_code ec) {
      if (!ec) poll();
    });
  };
  poll();

  boost::asio::signal_set signals(stream_io, SIGINT, SIGTERM);
  boost::asio::steady_timer drain(stream_io);
  auto deadline = std::make_shared<std::chrono::steady_clock::time_point>();
  std::function<void()> wait_drained = [&] {
    if (listener.open_connections() == 0 || std::chrono::steady_clock::now() > *deadline) {
      listener.close_all();
      reorder_poll.cancel();
      stream_io.stop();
      return;
    }
    drain.expires_after(std::chrono::milliseconds(20));
    drain.async_wait([&](boost::system::error_code) { wait_drained(); });
  };
  signals.async_wait([&](boost::system::error_code ec, int sig) {
    if (ec) return;
    log.log(server::Level::info, "serve", std::string("signal ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                                              ": draining open streams, then closing the session file");
    listener.stop_accepting();
    if (mqtt) mqtt->stop();
    *deadline = std::chrono::steady_clock::now() +
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(cfg.shutdown_grace_s));
    wait_drained();
  });

  std::thread http_thread([&] {
    try {
      http_io.run();
    } catch (const std::exception& e) {
      log.log(server::Level::error, "http", std::string("HTTP thread stopped: ") + e.what());
    }
  });
  while (true) {
    try {
      stream_io.run();
      break;
    } catch (const std::exception& e) {  // handlers should not throw; never let one kill the daemon
      log.log(server::Level::error, "stream", std::string("handler error: ") + e.what());
    }
  }
  if (twin) twin->stop();  // children stopped; finished points stay in the store
  acq.stop();
  http.stop();
  http_io.stop();
  http_thread.join();
  const auto st = acq.status();
  log.log(server::Level::info, "serve", "stopped; recorder " + st["recorder"].get<std::string>() + ", file " +
                                            st["session_file"].get<std::string>());
  return 0;
}

namespace {
const Registration register_serve{{"serve", "live acquisition daemon: sensor streams -> session file, HTTP API", &run_serve}};
}  // namespace

}  // namespace pdrig::app
