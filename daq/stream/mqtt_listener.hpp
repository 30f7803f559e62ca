#pragma once
// MQTT ingest (libmosquitto): subscribes to one topic per sensor (or a wildcard) on a
// broker and hands what arrives to the same StreamSink as the socket listeners, so
// integrity accounting (gaps, duplicates, reordering, rate) is the sink's as for TCP.
// Payloads (docs/stream-protocol.md):
//   binary  one or more complete binary frames per message; a malformed frame is
//           reported (on_malformed) and the rest of that message dropped
//   text    one or more complete text lines per message (the last LF optional); the
//           header line may come in an earlier message: the decoder state lives per
//           topic and broker session, like a TCP connection's
// A broker session is a "connection" for the sink: each (re)connect opens a new one
// per topic, so a sensor that restarted its numbering reads as source_gap, and
// samples missed while the broker was away read as a sequence_gap of their count.
// Reconnect: libmosquitto's, with exponential backoff from reconnect_min_s to
// reconnect_max_s. Backpressure: when the sink is full the network thread waits and
// offers again (the broker holds QoS 1/2 messages meanwhile), like a TCP connection.
// Threading: one libmosquitto network thread per listener. Without an io_context the
// sink is called from that thread; with one, every sink call is posted to it and
// awaited, so a sink written for the socket listeners (single io thread) needs no
// locking. Either way stop() returns only when no sink call is running or pending.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "daq/stream/stream_listener.hpp"

namespace pdrig::daq::stream {

struct MqttTopic {
  std::string topic;               ///< subscription, may hold + and # wildcards
  std::string encoding = "binary"; ///< "binary" or "text"
};

struct MqttOptions {
  std::string host = "127.0.0.1";
  int port = 1883;
  std::string client_id = "pdrig-serve";
  int qos = 1;                      ///< 0, 1 or 2
  std::vector<MqttTopic> topics;
  std::string username, password;   ///< optional
  std::string tls_ca_file;          ///< TLS when set (a CA file); cert/key for client auth
  std::string tls_cert_file, tls_key_file;
  int keepalive_s = 10;
  double reconnect_min_s = 1, reconnect_max_s = 30;  ///< whole seconds (libmosquitto), >= 1
  double retry_interval_s = 0.002;  ///< backpressure wait
  /// Broker events (connected, refused, lost), called from the network thread; may be empty.
  std::function<void(const std::string&)> log;
};

class MqttListener {
 public:
  /// Validates options (throws config::ConfigError naming the key) and starts
  /// connecting in the background; a broker that is not there yet is retried.
  MqttListener(StreamSink& sink, MqttOptions options, boost::asio::io_context* sink_io = nullptr);
  ~MqttListener();
  MqttListener(const MqttListener&) = delete;
  MqttListener& operator=(const MqttListener&) = delete;

  /// True while connected and subscribed.
  bool subscribed() const;
  /// Broker sessions established so far (1 after the first connect).
  std::uint64_t sessions() const;
  std::uint64_t messages() const;
  /// Disconnects and joins the network thread; idempotent.
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace pdrig::daq::stream
