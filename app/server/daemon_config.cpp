#include "app/server/daemon_config.hpp"

#include <boost/asio/ip/address.hpp>

#include "config/params.hpp"

namespace pdrig::app::server {

bool is_loopback(const std::string& address) {
  boost::system::error_code ec;
  auto a = boost::asio::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

DaemonConfig load_daemon_config(const std::filesystem::path& file) {
  const auto p = config::Params::load_file(file);
  DaemonConfig c;
  {
    const auto s = p.child("session");
    c.session_prefix = s.text("id_prefix");
    c.description = s.text_or("description", "");
    c.recording_folder = s.text("recording_folder");
    c.flush_interval_s = s.number_in("flush_interval_s", 0.01, 1.0);
    s.finish();
  }
  {
    const auto r = p.child("rig");
    c.rig.name = r.text("name");
    c.rig.driver_teeth = static_cast<int>(r.integer_in("driver_teeth", 0, 10000));
    c.rig.driven_teeth = static_cast<int>(r.integer_in("driven_teeth", 0, 10000));
    r.finish();
  }
  {
    const auto l = p.child("listen");
    c.address = l.text("address");
    boost::system::error_code ec;
    boost::asio::ip::make_address(c.address, ec);
    if (ec) l.fail("address", "an IPv4 or IPv6 address, e.g. 127.0.0.1");
    c.binary_tcp_port = static_cast<int>(l.integer_in("binary_tcp_port", -1, 65535));
    c.text_tcp_port = static_cast<int>(l.integer_in("text_tcp_port", -1, 65535));
    c.udp_port = static_cast<int>(l.integer_in("udp_port", -1, 65535));
    c.http_port = static_cast<int>(l.integer_in("http_port", 0, 65535));
    c.token = l.text_or("token", "");
    if (!is_loopback(c.address) && c.token.size() < 16)
      l.fail("token", "a token of at least 16 characters: required when listen.address is not loopback");
    c.max_connections = static_cast<std::size_t>(l.integer_in("max_connections", 1, 100000));
    c.idle_timeout_s = l.number_in("idle_timeout_s", 0.1, 86400);
    l.finish();
  }
  if (auto lim = p.optional_child("limits")) {
    if (lim->has("queue_bytes_per_sensor"))
      c.queue_bytes_per_sensor = static_cast<std::size_t>(lim->integer_in("queue_bytes_per_sensor", 1 << 16, 1ll << 32));
    if (lim->has("udp_reorder_window_blocks"))
      c.udp_reorder_window = static_cast<std::size_t>(lim->integer_in("udp_reorder_window_blocks", 0, 1024));
    if (lim->has("shutdown_grace_s")) c.shutdown_grace_s = lim->number_in("shutdown_grace_s", 0, 600);
    lim->finish();
  }
  if (auto live = p.optional_child("live")) {
    c.live_history_s = live->number_in("history_s", 0.1, 60);
    c.live_rms_window_s = live->number_in("rms_window_s", 0.01, 60);
    c.live_nperseg = static_cast<std::size_t>(live->integer_in("nperseg", 16, 65536));
    live->finish();
  }
  for (const auto& s : p.children("sensors")) {
    daq::SensorInfo si;
    si.id = s.text("id");
    si.location = s.text_or("location", "");
    si.sample_rate_hz = s.number_in("sample_rate_hz", 0, 1e7, true);
    si.axes = s.texts("axes");
    if (si.axes.empty() || si.axes.size() > 3) s.fail("axes", "1 to 3 axis names, e.g. [\"x\", \"y\", \"z\"]");
    for (const auto& a : si.axes)
      if (a != "x" && a != "y" && a != "z") s.fail("axes", "names from x, y, z");
    si.unit = "m/s^2";
    si.sensitivity = s.text_or("sensitivity", "");
    si.axis_mapping = s.text_or("axis_mapping", "");
    for (const auto& o : c.sensors)
      if (o.id == si.id) s.fail("id", "unique sensor ids");
    s.finish();
    c.sensors.push_back(si);
  }
  if (c.sensors.empty()) p.fail("sensors", "at least one sensor");
  p.finish();
  return c;
}

}  // namespace pdrig::app::server
