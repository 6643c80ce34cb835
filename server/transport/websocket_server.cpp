#include "server/transport/websocket_server.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <chrono>
#include <deque>
#include <iostream>
#include <regex>

#include "protocol/cpp/responses.h"
#include "server/transport/error_answer.h"
#include "server/transport/url_values.h"

namespace de {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

// Largest client message accepted (camera and settings messages are a few hundred bytes).
constexpr std::size_t kMaxClientMessage = 64 * 1024;

class Connection;

}  // namespace

struct WebSocketServer::Impl {
  Options options;
  SessionManager& sessions;
  const AccessPolicy& access;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::thread thread;
  std::atomic<bool> stopping{false};
  mutable std::mutex lock;
  std::vector<std::weak_ptr<Connection>> connections;

  Impl(Options o, SessionManager& s, const AccessPolicy& a) : options(std::move(o)), sessions(s), access(a) {}
  void accept();
};

namespace {

class Connection : public FrameSink, public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, WebSocketServer::Impl& server) : ws_(std::move(socket)), server_(server) {}

  void run() {
    // The upgrade request is read by hand so that it can be refused with a proper HTTP answer.
    http::async_read(ws_.next_layer(), buffer_, request_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (!ec) self->on_request();
    });
  }

  // FrameSink: called from the render thread; all socket work happens on the connection's executor.
  void send_frame(const SessionFrame& frame, std::function<void()> done) override {
    auto bytes = std::make_shared<const std::string>(pack_frame(frame.header, *frame.jpeg));
    net::post(ws_.get_executor(), [self = shared_from_this(), bytes, done = std::move(done)]() mutable {
      self->enqueue({true, bytes, std::move(done), false});
    });
  }
  void send_text(const std::string& json) override {
    auto bytes = std::make_shared<const std::string>(json);
    net::post(ws_.get_executor(), [self = shared_from_this(), bytes] { self->enqueue({false, bytes, {}, false}); });
  }
  void close(const std::string& reason) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), reason] {
      self->close_reason_ = reason;
      self->enqueue({false, nullptr, {}, true});
    });
  }

 private:
  struct Outgoing {
    bool binary;
    std::shared_ptr<const std::string> bytes;
    std::function<void()> done;
    bool close;
  };

  void refuse(http::status status, const std::string& field, const std::string& message) {
    auto res = std::make_shared<http::response<http::string_body>>(status, request_.version());
    res->set(http::field::content_type, "application/json");
    res->body() = error_body(field, message);
    res->prepare_payload();
    res->keep_alive(false);
    http::async_write(ws_.next_layer(), *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      beast::error_code ignored;
      self->ws_.next_layer().socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  void on_request() {
    const std::string target(request_.target());
    static const std::regex kPath(R"(^/api/v1/sessions/([0-9a-f]{32})/ws(\?.*)?$)");
    std::smatch m;
    if (!websocket::is_upgrade(request_)) return refuse(http::status::bad_request, "", "expected a WebSocket upgrade");
    const Credentials credentials{std::string(request_[http::field::authorization]), query_parameter(target, "token"), ""};
    const std::string origin(request_[http::field::origin]);
    switch (server_.access.check(credentials, origin)) {
      case AccessPolicy::Verdict::allowed: break;
      case AccessPolicy::Verdict::wrong_token:
        return refuse(http::status::unauthorized, "token", "missing or wrong access token");
      case AccessPolicy::Verdict::foreign_origin:
        return refuse(http::status::forbidden, "Origin", "pages from '" + origin + "' may not open sessions here");
    }
    if (!std::regex_match(target, m, kPath))
      return refuse(http::status::not_found, "", "the WebSocket path is /api/v1/sessions/{id}/ws");
    session_ = server_.sessions.find(m[1].str());
    if (!session_) return refuse(http::status::not_found, "session", "no session with id " + m[1].str());

    // Frames must leave at once: with Nagle's algorithm the tail of each frame would wait for the
    // client's (delayed) ACK, which arrives with its next camera message.
    beast::error_code ignored;
    ws_.next_layer().socket().set_option(tcp::no_delay(true), ignored);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kMaxClientMessage);
    ws_.async_accept(request_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->open_ = true;
      // hello first: it is queued before the session can produce a frame.
      self->send_text(hello_message(self->session_->id()));
      self->session_->attach(self);
      self->read();
    });
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->on_closed();
      const std::string text = beast::buffers_to_string(self->in_.data());
      self->in_.consume(self->in_.size());
      if (!self->ws_.got_text()) {
        self->send_text(error_message("", "send JSON text messages"));
      } else {
        try {
          const ClientMessage msg = parse_client_message(text, self->session_->settings());
          self->session_->handle(msg);
          if (msg.kind == ClientMessage::Kind::close) return self->close("closed by the client");
        } catch (const std::exception& e) {  // nothing may escape into the I/O thread
          const ErrorAnswer a = error_answer(e);
          self->send_text(error_message(a.field, a.message));
        }
      }
      self->read();
    });
  }

  void on_closed() {
    open_ = false;
    if (session_) session_->detach(this);
    // Frames still queued will never be written; let their sessions go on. The one being
    // written (the front, while writing_) is released by its own completion handler.
    const auto first = writing_ && !queue_.empty() ? std::next(queue_.begin()) : queue_.begin();
    for (auto it = first; it != queue_.end(); ++it)
      if (it->done) it->done();
    queue_.erase(first, queue_.end());
  }

  void enqueue(Outgoing o) {
    if (!open_) {
      if (o.done) o.done();
      return;
    }
    queue_.push_back(std::move(o));
    if (!writing_) write_next();
  }

  void write_next() {
    if (!open_) {
      for (Outgoing& o : queue_)
        if (o.done) o.done();
      queue_.clear();
    }
    if (queue_.empty()) {
      writing_ = false;
      return;
    }
    writing_ = true;
    Outgoing& o = queue_.front();
    if (o.close) {
      ws_.async_close(websocket::close_reason(websocket::close_code::going_away, close_reason_),
                      [self = shared_from_this()](beast::error_code) {
                        self->writing_ = false;
                        self->on_closed();
                        self->queue_.clear();
                      });
      return;
    }
    ws_.binary(o.binary);
    ws_.async_write(net::buffer(*o.bytes), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      Outgoing sent = std::move(self->queue_.front());
      self->queue_.pop_front();
      if (sent.done) sent.done();
      if (ec) {
        self->writing_ = false;
        return self->on_closed();
      }
      self->write_next();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  WebSocketServer::Impl& server_;
  beast::flat_buffer buffer_, in_;
  http::request<http::string_body> request_;
  std::shared_ptr<Session> session_;
  std::deque<Outgoing> queue_;
  bool writing_ = false, open_ = false;
  std::string close_reason_;
};

}  // namespace

void WebSocketServer::Impl::accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (!ec) {
      auto c = std::make_shared<Connection>(std::move(socket), *this);
      {
        std::lock_guard<std::mutex> g(lock);
        std::erase_if(connections, [](const auto& w) { return w.expired(); });
        connections.push_back(c);
      }
      c->run();
    }
    accept();
  });
}

WebSocketServer::WebSocketServer(Options options, SessionManager& sessions, const AccessPolicy& access)
    : impl_(std::make_unique<Impl>(std::move(options), sessions, access)) {}

WebSocketServer::~WebSocketServer() { stop("server shutting down"); }

void WebSocketServer::start() {
  beast::error_code ec;
  const auto address = net::ip::make_address(impl_->options.host, ec);
  if (ec) throw std::runtime_error("--listen: '" + impl_->options.host + "' is not an IP address");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(impl_->options.port));
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("--ws-port: cannot listen on " + impl_->options.host + ":" + std::to_string(impl_->options.port) +
                             ": " + ec.message());
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

int WebSocketServer::port() const { return impl_->acceptor.is_open() ? impl_->acceptor.local_endpoint().port() : 0; }

std::size_t WebSocketServer::connections() const {
  std::lock_guard<std::mutex> g(impl_->lock);
  std::size_t n = 0;
  for (const auto& w : impl_->connections) n += !w.expired();
  return n;
}

void WebSocketServer::stop(const std::string& reason) {
  if (!impl_ || impl_->stopping.exchange(true)) return;
  std::vector<std::shared_ptr<Connection>> open;
  {
    std::lock_guard<std::mutex> g(impl_->lock);
    for (const auto& w : impl_->connections)
      if (auto c = w.lock()) open.push_back(c);
  }
  for (auto& c : open) c->close(reason);
  net::post(impl_->ioc, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
  });
  if (impl_->thread.joinable()) {
    // Give the close handshakes a moment, then stop whatever is left.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
    while (std::chrono::steady_clock::now() < deadline && connections() > 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    impl_->ioc.stop();
    impl_->thread.join();
  }
}

}  // namespace de
