#include "ws_server.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>

namespace milabot {
namespace sim {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

class Connection;

// One robot's listening socket and its current host connection.
class RobotEndpoint : public std::enable_shared_from_this<RobotEndpoint> {
 public:
  RobotEndpoint(asio::io_context& io, Simulation& sim, size_t robot, uint16_t port)
      : io_(io), sim_(sim), robot_(robot), acceptor_(io) {
    const tcp::endpoint ep(asio::ip::make_address("127.0.0.1"), port);
    acceptor_.open(ep.protocol());
    acceptor_.set_option(asio::socket_base::reuse_address(true));
    acceptor_.bind(ep);
    acceptor_.listen();
  }
  void start() { accept(); }
  void stop() {
    beast::error_code ec;
    acceptor_.close(ec);
    drop();
  }
  uint16_t port() const { return acceptor_.local_endpoint().port(); }
  Simulation& sim() { return sim_; }
  SoftwareRobot& robot() { return sim_.robot(robot_); }
  void attach(const std::shared_ptr<Connection>& c);
  void detach(Connection* c);
  void drop();
  size_t queued_bytes() const;
  uint32_t connections() const { return connections_; }

 private:
  void accept();

  asio::io_context& io_;
  Simulation& sim_;
  size_t robot_;
  tcp::acceptor acceptor_;
  std::shared_ptr<Connection> active_;
  uint32_t connections_ = 0;
};

class Connection : public std::enable_shared_from_this<Connection>, public master::Transport {
 public:
  Connection(tcp::socket socket, std::shared_ptr<RobotEndpoint> endpoint)
      : stream_(std::move(socket)), endpoint_(std::move(endpoint)) {}

  void start() {
    auto self = shared_from_this();
    http::async_read(stream_, buffer_, request_,
                     [self](beast::error_code ec, size_t) { self->on_request(ec); });
  }

  // master::Transport
  bool send(const uint8_t* data, size_t n) override {
    if (!ws_ || closed_) return false;
    queue_.emplace_back(data, data + n);
    queued_ += n;
    if (!writing_) write_next();
    return true;
  }
  void close() override {
    // The session gave up on this client (repeated authentication failures).
    auto self = shared_from_this();
    asio::post(ws_->get_executor(), [self]() { self->hard_close(); });
  }

  void hard_close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    if (ws_) {
      beast::get_lowest_layer(*ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
      beast::get_lowest_layer(*ws_).socket().close(ec);
    } else {
      stream_.socket().close(ec);
    }
    endpoint_->detach(this);
  }
  size_t queued() const { return queued_; }

 private:
  void on_request(beast::error_code ec) {
    if (ec) return;
    if (websocket::is_upgrade(request_)) {
      ws_.emplace(std::move(stream_));
      ws_->binary(true);
      ws_->read_message_max(64 * 1024);
      ws_->set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
      ws_->set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
        res.set(http::field::server, "milabot-sim");
      }));
      auto self = shared_from_this();
      ws_->async_accept(request_, [self](beast::error_code e) { self->on_accept(e); });
      return;
    }
    // Plain HTTP: the world-state report.
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(request_.version());
    res->set(http::field::server, "milabot-sim");
    res->keep_alive(false);
    const std::string target(request_.target());
    if (request_.method() == http::verb::get && (target == "/world" || target == "/world/")) {
      res->result(http::status::ok);
      res->set(http::field::content_type, "application/json");
      res->body() = endpoint_->sim().state_json();
    } else {
      res->result(http::status::not_found);
      res->set(http::field::content_type, "text/plain");
      res->body() = "milabot-sim: WebSocket (binary Envelopes) or GET /world\n";
    }
    res->prepare_payload();
    auto self = shared_from_this();
    http::async_write(stream_, *res, [self, res](beast::error_code, size_t) {
      beast::error_code e;
      self->stream_.socket().shutdown(tcp::socket::shutdown_send, e);
    });
  }

  void on_accept(beast::error_code ec) {
    if (ec) return;
    endpoint_->attach(shared_from_this());
    endpoint_->robot().host_connected(*this);
    read_next();
  }

  void read_next() {
    auto self = shared_from_this();
    ws_->async_read(in_, [self](beast::error_code ec, size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (closed_) return;
    if (ec) {
      hard_close();
      return;
    }
    const auto data = in_.cdata();
    endpoint_->robot().host_message(static_cast<const uint8_t*>(data.data()), data.size());
    in_.consume(in_.size());
    if (!closed_) read_next();
  }

  void write_next() {
    if (queue_.empty() || closed_) {
      writing_ = false;
      return;
    }
    writing_ = true;
    auto self = shared_from_this();
    ws_->async_write(asio::buffer(queue_.front()), [self](beast::error_code ec, size_t) {
      self->queued_ -= self->queue_.front().size();
      self->queue_.pop_front();
      if (ec) {
        self->writing_ = false;
        self->hard_close();
        return;
      }
      self->write_next();
    });
  }

  beast::tcp_stream stream_;
  std::shared_ptr<RobotEndpoint> endpoint_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  std::optional<websocket::stream<beast::tcp_stream>> ws_;
  beast::flat_buffer in_;
  std::deque<std::vector<uint8_t>> queue_;
  size_t queued_ = 0;
  bool writing_ = false;
  bool closed_ = false;
};

void RobotEndpoint::accept() {
  auto self = shared_from_this();
  acceptor_.async_accept([self](beast::error_code ec, tcp::socket s) {
    if (ec) return;  // closed
    std::make_shared<Connection>(std::move(s), self)->start();
    self->accept();
  });
}

void RobotEndpoint::attach(const std::shared_ptr<Connection>& c) {
  if (active_ && active_ != c) {
    auto old = active_;
    old->hard_close();  // one host at a time: the newest wins
  }
  active_ = c;
  ++connections_;
}

void RobotEndpoint::detach(Connection* c) {
  if (active_.get() != c) return;
  active_.reset();
  robot().host_disconnected();
}

void RobotEndpoint::drop() {
  if (active_) active_->hard_close();
}

size_t RobotEndpoint::queued_bytes() const { return active_ ? active_->queued() : 0; }

namespace {
void drop_trampoline(void* endpoint) { static_cast<RobotEndpoint*>(endpoint)->drop(); }
}  // namespace

Server::Server(asio::io_context& io, Simulation& sim, uint16_t base_port) {
  for (size_t i = 0; i < sim.robot_count(); ++i) {
    const uint16_t port = base_port == 0 ? 0 : static_cast<uint16_t>(base_port + i);
    auto ep = std::make_shared<RobotEndpoint>(io, sim, i, port);
    ep->start();
    sim.robot(i).set_drop_handler(&drop_trampoline, ep.get());
    endpoints_.push_back(ep);
  }
}

Server::~Server() {
  for (auto& ep : endpoints_) ep->stop();
}

uint16_t Server::port(size_t robot) const { return endpoints_[robot]->port(); }

size_t Server::max_queued_bytes() const {
  size_t m = 0;
  for (const auto& ep : endpoints_) m = std::max(m, ep->queued_bytes());
  return m;
}

void Server::drop(size_t robot) { endpoints_[robot]->drop(); }

uint32_t Server::connections() const {
  uint32_t n = 0;
  for (const auto& ep : endpoints_) n += ep->connections();
  return n;
}

}  // namespace sim
}  // namespace milabot
