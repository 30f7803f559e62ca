#include "app/server/http_server.hpp"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>

#include "config/params.hpp"
#include "daq/stream/control.hpp"

namespace pdrig::app::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::ip::tcp;
using nlohmann::json;

struct HttpServer::Impl : std::enable_shared_from_this<HttpServer::Impl> {
  asio::io_context& io;
  Acquisition& acq;
  Logger& log;
  tcp::acceptor acceptor;
  std::string token;
  bool stopped = false;

  Impl(asio::io_context& i, Acquisition& a, Logger& l, std::string t)
      : io(i), acq(a), log(l), acceptor(i), token(std::move(t)) {}
  void accept();
  http::response<http::string_body> handle(const http::request<http::string_body>& req);
};

namespace {

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(std::shared_ptr<HttpServer::Impl> owner, tcp::socket socket)
      : owner_(std::move(owner)), stream_(std::move(socket)) {}

  void start() { read(); }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(8 * 1024);
    parser_->body_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(15));
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == asio::error::eof ||
        ec == asio::error::connection_reset || ec == asio::error::operation_aborted) {
      close();
      return;
    }
    if (ec) {
      owner_->acq.count_api_error();
      const bool too_big = ec == http::error::body_limit || ec == http::error::header_limit;
      owner_->log.limited(Level::warn, "http-read", "http", "bad request: " + ec.message());
      auto res = std::make_shared<http::response<http::string_body>>(
          too_big ? http::status::payload_too_large : http::status::bad_request, 11);
      res->set(http::field::content_type, "application/json");
      res->body() = json{{"error", ec.message()}}.dump();
      res->keep_alive(false);
      res->prepare_payload();
      write(res);
      return;
    }
    auto req = parser_->release();
    auto res = std::make_shared<http::response<http::string_body>>(owner_->handle(req));
    res->keep_alive(req.keep_alive());
    write(res);
  }

  void write(std::shared_ptr<http::response<http::string_body>> res) {
    stream_.expires_after(std::chrono::seconds(15));
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec || !res->keep_alive()) {
        self->close();
        return;
      }
      self->read();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.socket().close(ec);
  }

  std::shared_ptr<HttpServer::Impl> owner_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

std::string query_param(const std::string& target, const std::string& key) {
  auto q = target.find('?');
  if (q == std::string::npos) return {};
  std::string rest = target.substr(q + 1);
  std::size_t pos = 0;
  while (pos <= rest.size()) {
    auto amp = rest.find('&', pos);
    std::string kv = rest.substr(pos, amp == std::string::npos ? std::string::npos : amp - pos);
    auto eq = kv.find('=');
    if (eq != std::string::npos && kv.substr(0, eq) == key) return kv.substr(eq + 1);
    if (amp == std::string::npos) break;
    pos = amp + 1;
  }
  return {};
}

}  // namespace

void HttpServer::Impl::accept() {
  acceptor.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
    if (self->stopped) return;
    if (!ec) std::make_shared<Session>(self, std::move(socket))->start();
    self->accept();
  });
}

http::response<http::string_body> HttpServer::Impl::handle(const http::request<http::string_body>& req) {
  const std::string target(req.target());
  const std::string path = target.substr(0, target.find('?'));
  http::response<http::string_body> res(http::status::ok, req.version());
  res.set(http::field::server, "pdrig");
  res.set(http::field::cache_control, "no-store");
  auto reply_json = [&](http::status st, const json& body) {
    res.result(st);
    res.set(http::field::content_type, "application/json");
    res.body() = body.dump();
    if (st != http::status::ok) acq.count_api_error();
  };
  try {
    const bool protected_path = path.rfind("/api/", 0) == 0 || path == "/metrics";
    if (protected_path && !token.empty()) {
      auto it = req.find(http::field::authorization);
      if (it == req.end() || std::string(it->value()) != "Bearer " + token) {
        reply_json(http::status::unauthorized, {{"error", "missing or wrong token (Authorization: Bearer <token>)"}});
        log.limited(Level::warn, "http-auth", "http", "request without a valid token for " + path);
        res.prepare_payload();
        return res;
      }
    }
    const bool get = req.method() == http::verb::get, post = req.method() == http::verb::post;
    if (path == "/api/status" && get) {
      reply_json(http::status::ok, acq.status());
    } else if (path == "/api/live" && get) {
      const std::string sensor = query_param(target, "sensor");
      reply_json(http::status::ok, acq.live(sensor, 512, 256));
    } else if ((path == "/api/runs/start" || path == "/api/runs/stop") && post) {
      const auto action = path.ends_with("start") ? daq::stream::RunCommand::Action::start
                                                  : daq::stream::RunCommand::Action::stop;
      auto c = daq::stream::parse_run_command(req.body().empty() ? "{}" : req.body(), "POST " + path, action);
      reply_json(http::status::ok, acq.command(c));
    } else if (path == "/metrics" && get) {
      res.set(http::field::content_type, "text/plain; version=0.0.4");
      res.body() = acq.metrics();
    } else if (get) {
      const WebAsset* a = find_web_asset(path == "/" ? "/index.html" : path);
      if (!a) {
        reply_json(http::status::not_found, {{"error", "no such resource: " + path}});
      } else {
        res.set(http::field::content_type, a->content_type);
        res.body().assign(a->body, a->size);
      }
    } else {
      reply_json(http::status::method_not_allowed, {{"error", std::string(req.method_string()) + " " + path + ": not allowed"}});
    }
  } catch (const std::exception& e) {
    reply_json(http::status::bad_request, {{"error", e.what()}});
    log.limited(Level::warn, "http-bad", "http", std::string(req.method_string()) + " " + path + ": " + e.what());
  }
  res.prepare_payload();
  return res;
}

HttpServer::HttpServer(asio::io_context& io, Acquisition& acq, Logger& log, const std::string& address, int port,
                       std::string token)
    : impl_(std::make_shared<Impl>(io, acq, log, std::move(token))) {
  tcp::endpoint ep(asio::ip::make_address(address), static_cast<unsigned short>(port));
  impl_->acceptor.open(ep.protocol());
  impl_->acceptor.set_option(tcp::acceptor::reuse_address(true));
  impl_->acceptor.bind(ep);
  impl_->acceptor.listen();
  impl_->accept();
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::port() const { return impl_->acceptor.local_endpoint().port(); }

void HttpServer::stop() {
  impl_->stopped = true;
  beast::error_code ec;
  impl_->acceptor.close(ec);
}

}  // namespace pdrig::app::server
