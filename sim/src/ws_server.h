// The software robots' network face (docs/sim.md): robot i listens on 127.0.0.1:(port + i) and
// speaks the real host protocol there: binary WebSocket messages, one milabot.v1.Envelope each,
// handed to the robot's own master::Session (Boost.Beast, single-threaded: the simulation loop
// runs the I/O handlers between its steps). A plain HTTP `GET /world` on any robot port answers
// the world-state JSON. One host per robot at a time: a new connection replaces the old one, as
// the board's Wi-Fi server does.
#ifndef MILABOT_SIM_WS_SERVER_H
#define MILABOT_SIM_WS_SERVER_H

#include <stdint.h>

#include <boost/asio/io_context.hpp>
#include <memory>
#include <vector>

#include "simulation.h"

namespace milabot {
namespace sim {

class RobotEndpoint;

class Server {
 public:
  // base_port 0: each robot gets an ephemeral port (see port()).
  Server(boost::asio::io_context& io, Simulation& sim, uint16_t base_port);
  ~Server();
  uint16_t port(size_t robot) const;
  // Bytes queued for sending on the busiest connection (the loop waits while it is large).
  size_t max_queued_bytes() const;
  // Drops robot i's host connection without a close frame (a Wi-Fi loss).
  void drop(size_t robot);
  uint32_t connections() const;

 private:
  std::vector<std::shared_ptr<RobotEndpoint>> endpoints_;
};

}  // namespace sim
}  // namespace milabot

#endif  // MILABOT_SIM_WS_SERVER_H
