#include "daq/stream/mqtt_listener.hpp"

#include <mosquitto.h>

#include <chrono>
#include <future>
#include <mutex>
#include <optional>
#include <thread>

#include "config/params.hpp"
#include "daq/stream/text_codec.hpp"

namespace pdrig::daq::stream {

namespace {

std::once_flag lib_once;

std::int64_t now_utc_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Per topic and broker session: the sink's connection id and the text decoder state.
struct TopicState {
  std::uint64_t connection = 0;
  std::optional<TextHeader> header;
  std::int64_t t0_ns = 0;
};

constexpr std::size_t text_batch_frames = 8192;

}  // namespace

/// Calls the real sink on an io_context's thread and waits for the answer, giving up
/// (rejected) when the listener stops meanwhile; the posted call owns its data.
class PostingSink final : public StreamSink {
 public:
  PostingSink(StreamSink& real, boost::asio::io_context& io, const std::atomic<bool>& stopping)
      : real_(real), io_(io), stopping_(stopping) {}
  Admit offer(Frame& frame, std::uint64_t connection, const std::string& peer, bool datagram) override {
    auto f = std::make_shared<Frame>(frame);
    auto result = std::make_shared<std::promise<Admit>>();
    auto done = result->get_future();
    // The handler may run after this listener is gone: it holds only the real sink
    // (which outlives the io_context's run) and its own shared data.
    boost::asio::post(io_, [&real = real_, f, result, connection, peer, datagram] {
      result->set_value(real.offer(*f, connection, peer, datagram));
    });
    while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready)
      if (stopping_) return Admit::rejected;
    return done.get();
  }
  void on_malformed(const std::string& peer, const std::string& error) override {
    boost::asio::post(io_, [&real = real_, peer, error] { real.on_malformed(peer, error); });
  }
  void on_connection(std::uint64_t connection, const std::string& peer, bool opened) override {
    boost::asio::post(io_, [&real = real_, connection, peer, opened] { real.on_connection(connection, peer, opened); });
  }

 private:
  StreamSink& real_;
  boost::asio::io_context& io_;
  const std::atomic<bool>& stopping_;
};

struct MqttListener::Impl {
  std::atomic<bool> stopping{false}, is_subscribed{false};
  std::optional<PostingSink> posting;
  StreamSink& sink;
  MqttOptions opt;
  mosquitto* mosq = nullptr;
  std::atomic<std::uint64_t> sessions{0}, messages{0};
  std::vector<TopicState> topics;  // touched on the network thread only
  std::string peer_base;
  static std::atomic<std::uint64_t> next_connection;

  Impl(StreamSink& s, MqttOptions o, boost::asio::io_context* io)
      : posting(io ? std::optional<PostingSink>(std::in_place, s, *io, stopping) : std::nullopt),
        sink(posting ? static_cast<StreamSink&>(*posting) : s),
        opt(std::move(o)),
        topics(opt.topics.size()) {
    peer_base = "mqtt " + opt.host + ":" + std::to_string(opt.port);
  }

  void note(const std::string& what) const {
    if (opt.log) opt.log(peer_base + ": " + what);
  }

  std::string peer(std::size_t t) const { return peer_base + " " + opt.topics[t].topic; }

  /// Offers until accepted or rejected (waits while the sink is full).
  void offer(Frame& f, std::size_t t) {
    while (!stopping) {
      if (sink.offer(f, topics[t].connection, peer(t), false) != Admit::full) return;
      std::this_thread::sleep_for(std::chrono::duration<double>(opt.retry_interval_s));
    }
  }

  void on_connect(int rc) {
    if (rc != 0) {
      note(std::string("broker refused the connection: ") + mosquitto_connack_string(rc) + "; retrying");
      return;
    }
    ++sessions;
    note("connected (session " + std::to_string(sessions.load()) + "), subscribing to " +
         std::to_string(topics.size()) + " topic(s)");
    for (std::size_t t = 0; t < topics.size(); ++t) {
      topics[t] = TopicState{};
      topics[t].connection = next_connection++;
      sink.on_connection(topics[t].connection, peer(t), true);
      mosquitto_subscribe(mosq, nullptr, opt.topics[t].topic.c_str(), opt.qos);
    }
  }
  void on_disconnect(int rc) {
    is_subscribed = false;
    for (std::size_t t = 0; t < topics.size(); ++t)
      if (topics[t].connection) sink.on_connection(topics[t].connection, peer(t), false);
    if (rc != 0 && !stopping)
      note("broker connection lost (" + std::string(mosquitto_strerror(rc)) + "); reconnecting with backoff");
  }
  void on_subscribe() { is_subscribed = true; }

  void on_message(const mosquitto_message* m) {
    ++messages;
    for (std::size_t t = 0; t < opt.topics.size(); ++t) {
      bool match = false;
      mosquitto_topic_matches_sub(opt.topics[t].topic.c_str(), m->topic, &match);
      if (!match) continue;
      const auto* bytes = static_cast<const std::uint8_t*>(m->payload);
      const std::size_t n = static_cast<std::size_t>(m->payloadlen);
      if (opt.topics[t].encoding == "text") text_message(t, reinterpret_cast<const char*>(bytes), n);
      else binary_message(t, bytes, n);
      return;
    }
  }

  void binary_message(std::size_t t, const std::uint8_t* bytes, std::size_t n) {
    std::size_t pos = 0;
    if (n == 0) sink.on_malformed(peer(t), "empty message");
    while (pos < n && !stopping) {
      Frame f;
      const auto r = decode_frame(std::span<const std::uint8_t>(bytes + pos, n - pos), f);
      if (r.status != DecodeStatus::complete) {
        sink.on_malformed(peer(t), r.status == DecodeStatus::need_more
                                       ? "message ends inside a frame (" + std::to_string(n - pos) + " bytes left)"
                                       : r.error);
        return;
      }
      pos += r.consumed;
      offer(f, t);
    }
  }

  void flush(std::optional<Frame>& batch, std::size_t t) {
    if (batch) offer(*batch, t);
    batch.reset();
  }

  void text_message(std::size_t t, const char* text, std::size_t n) {
    TopicState& st = topics[t];
    std::string buf(text, n);
    if (!buf.empty() && buf.back() != '\n') buf += '\n';  // a message ends its last line
    std::size_t pos = 0;
    std::optional<Frame> batch;
    while (pos < buf.size() && !stopping) {
      TextItem it;
      const auto r = decode_text_line(std::span<const char>(buf.data() + pos, buf.size() - pos),
                                      st.header ? &*st.header : nullptr, it);
      if (r.status == DecodeStatus::need_more) break;
      pos += r.consumed;
      if (r.status == DecodeStatus::malformed) {
        sink.on_malformed(peer(t), "line: " + r.error);
        continue;
      }
      if (it.kind == TextItemKind::header) {
        flush(batch, t);
        st.header = it.header;
        st.t0_ns = it.header.t0_utc_ns ? *it.header.t0_utc_ns : now_utc_ns();
      } else if (it.kind == TextItemKind::control) {
        flush(batch, t);
        Frame f;
        f.kind = FrameKind::control;
        f.sensor_id = st.header->sensor_id;
        f.control_json = it.control_json;
        offer(f, t);
      } else if (it.kind == TextItemKind::sample) {
        const std::size_t axes = st.header->axes.size();
        if (batch && (batch->first_sample_index + batch->frames() != it.sample_index ||
                      batch->frames() >= text_batch_frames))
          flush(batch, t);
        if (!batch) {
          batch.emplace();
          batch->kind = FrameKind::samples;
          batch->sensor_id = st.header->sensor_id;
          batch->first_sample_index = it.sample_index;
          batch->sample_rate_hz = st.header->sample_rate_hz;
          batch->axes = static_cast<std::uint8_t>(axes);
          batch->first_sample_utc_ns =
              st.t0_ns + static_cast<std::int64_t>(static_cast<double>(it.sample_index) / st.header->sample_rate_hz * 1e9);
        }
        batch->samples.insert(batch->samples.end(), it.values, it.values + axes);
      }
    }
    flush(batch, t);
  }
};

std::atomic<std::uint64_t> MqttListener::Impl::next_connection{1ull << 62};  // apart from socket ids

namespace {

void validate(const MqttOptions& o) {
  using config::ConfigError;
  if (o.host.empty()) throw ConfigError("listen.mqtt.host: must not be empty");
  if (o.port < 1 || o.port > 65535)
    throw ConfigError("listen.mqtt.port = " + std::to_string(o.port) + ": expected 1..65535");
  if (o.qos < 0 || o.qos > 2) throw ConfigError("listen.mqtt.qos = " + std::to_string(o.qos) + ": expected 0, 1 or 2");
  if (o.topics.empty()) throw ConfigError("listen.mqtt.topics: must list at least one topic");
  for (std::size_t i = 0; i < o.topics.size(); ++i) {
    const auto& t = o.topics[i];
    const std::string key = "listen.mqtt.topics[" + std::to_string(i) + "]";
    if (mosquitto_sub_topic_check(t.topic.c_str()) != MOSQ_ERR_SUCCESS)
      throw ConfigError(key + ".topic = \"" + t.topic + "\": not a valid MQTT subscription");
    if (t.encoding != "binary" && t.encoding != "text")
      throw ConfigError(key + ".encoding = \"" + t.encoding + "\": expected binary or text");
  }
  if (!(o.reconnect_min_s > 0) || !(o.reconnect_max_s >= o.reconnect_min_s))
    throw ConfigError("listen.mqtt.reconnect_min_s/reconnect_max_s: need 0 < min <= max");
  if (o.password.size() && o.username.empty())
    throw ConfigError("listen.mqtt.password: given without listen.mqtt.username");
}

}  // namespace

MqttListener::MqttListener(StreamSink& sink, MqttOptions options, boost::asio::io_context* sink_io) {
  validate(options);
  std::call_once(lib_once, [] { mosquitto_lib_init(); });
  impl_ = std::make_unique<Impl>(sink, std::move(options), sink_io);
  Impl& im = *impl_;
  im.mosq = mosquitto_new(im.opt.client_id.empty() ? nullptr : im.opt.client_id.c_str(), true, &im);
  if (!im.mosq) throw config::ConfigError("listen.mqtt: libmosquitto could not create a client");
  mosquitto_connect_callback_set(im.mosq, [](mosquitto*, void* p, int rc) { static_cast<Impl*>(p)->on_connect(rc); });
  mosquitto_disconnect_callback_set(im.mosq,
                                    [](mosquitto*, void* p, int rc) { static_cast<Impl*>(p)->on_disconnect(rc); });
  mosquitto_subscribe_callback_set(
      im.mosq, [](mosquitto*, void* p, int, int, const int*) { static_cast<Impl*>(p)->on_subscribe(); });
  mosquitto_message_callback_set(
      im.mosq, [](mosquitto*, void* p, const mosquitto_message* m) { static_cast<Impl*>(p)->on_message(m); });
  auto check = [&](int rc, const char* what) {
    if (rc != MOSQ_ERR_SUCCESS) {
      mosquitto_destroy(im.mosq);
      im.mosq = nullptr;
      throw config::ConfigError(std::string("listen.mqtt: ") + what + ": " + mosquitto_strerror(rc));
    }
  };
  if (!im.opt.username.empty())
    check(mosquitto_username_pw_set(im.mosq, im.opt.username.c_str(),
                                    im.opt.password.empty() ? nullptr : im.opt.password.c_str()),
          "username/password");
  if (!im.opt.tls_ca_file.empty())
    check(mosquitto_tls_set(im.mosq, im.opt.tls_ca_file.c_str(), nullptr,
                            im.opt.tls_cert_file.empty() ? nullptr : im.opt.tls_cert_file.c_str(),
                            im.opt.tls_key_file.empty() ? nullptr : im.opt.tls_key_file.c_str(), nullptr),
          "tls_ca_file/tls_cert_file/tls_key_file");
  check(mosquitto_reconnect_delay_set(im.mosq, static_cast<unsigned>(std::max(1.0, im.opt.reconnect_min_s)),
                                      static_cast<unsigned>(std::max(1.0, im.opt.reconnect_max_s)), true),
        "reconnect delay");
  // connect_async fails at once only for bad arguments; a broker that is down is retried
  // by the loop thread.
  const int rc = mosquitto_connect_async(im.mosq, im.opt.host.c_str(), im.opt.port, im.opt.keepalive_s);
  if (rc != MOSQ_ERR_SUCCESS && rc != MOSQ_ERR_ERRNO) check(rc, "connect");
  check(mosquitto_loop_start(im.mosq), "network thread");
}

MqttListener::~MqttListener() { stop(); }

bool MqttListener::subscribed() const { return impl_->is_subscribed; }
std::uint64_t MqttListener::sessions() const { return impl_->sessions; }
std::uint64_t MqttListener::messages() const { return impl_->messages; }

void MqttListener::stop() {
  if (!impl_ || !impl_->mosq || impl_->stopping.exchange(true)) return;
  mosquitto_disconnect(impl_->mosq);
  mosquitto_loop_stop(impl_->mosq, false);  // the thread leaves its wait: stopping is set
  mosquitto_destroy(impl_->mosq);
  impl_->mosq = nullptr;
}

}  // namespace pdrig::daq::stream
