// milabot-sim: software robots on a localhost WebSocket (docs/sim.md).
//
//   milabot-sim --key-file KEY [--robots N | --world WORLD.json] [--port 8801] [--speed F]
//               [--nack P] [--corrupt P] [--stuck-per-min R] [--stuck-ms MS]
//               [--reset-per-min R] [--drop-per-min R] [--seed S] [--telemetry-ms MS]
//               [--dump STATE.json] [--exit-after S]
//
// Prints one JSON line when listening ({"event": "ready", "robots": [{"id", "url"}...]}), runs
// until SIGINT/SIGTERM (or --exit-after simulated seconds), then writes the world state to
// --dump and a one-line summary to stderr.
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "simulation.h"
#include "ws_server.h"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "milabot-sim: " << message << "\n";
  exit(2);
}

void usage() {
  std::cout <<
      "usage: milabot-sim --key-file FILE | --key-hex HEX [options]\n"
      "  --robots N          software robots on an empty floor (default 1; or from --world)\n"
      "  --world FILE        world file (milabot-sim-world JSON: robots, feeds, block stock)\n"
      "  --port P            robot i listens on 127.0.0.1:P+i (default 8801; 0 = any free port)\n"
      "  --speed F           simulated seconds per wall second while robots move (0 = as fast\n"
      "                      as possible, the default); idle robots run in real time\n"
      "  --nack P            probability that a bus transaction is not acknowledged\n"
      "  --corrupt P         probability that a bus transaction has a flipped byte\n"
      "  --stuck-per-min R   stuck-bus events per simulated minute (each --stuck-ms long, 40)\n"
      "  --reset-per-min R   module resets per simulated minute\n"
      "  --drop-per-min R    dropped host connections per simulated minute\n"
      "  --seed S            fault injection seed (default 1)\n"
      "  --telemetry-ms MS   telemetry period of the robots' sessions (default 40)\n"
      "  --dump FILE         write the world state JSON there at exit\n"
      "  --exit-after S      stop after S simulated seconds\n";
}

std::string hex_to_bytes(const std::string& text, bool* ok) {
  std::string digits;
  for (char c : text) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    digits.push_back(c);
  }
  std::string out;
  *ok = !digits.empty() && digits.size() % 2 == 0;
  for (size_t i = 0; *ok && i < digits.size(); i += 2) {
    char* end = nullptr;
    const std::string pair = digits.substr(i, 2);
    const long v = strtol(pair.c_str(), &end, 16);
    if (end != pair.c_str() + 2) {
      *ok = false;
      break;
    }
    out.push_back(static_cast<char>(v));
  }
  return out;
}

double number(const std::string& flag, const char* text, double lo, double hi) {
  char* end = nullptr;
  const double v = strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= lo && v <= hi)) {
    std::ostringstream s;
    s << flag << " must be a number in [" << lo << ", " << hi << "], not '" << text << "'";
    fail(s.str());
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace milabot::sim;
  std::string world_path, dump_path, key;
  bool have_key = false;
  long robots = -1;
  long port = 8801;
  double speed = 0.0, exit_after = 0.0;
  SimOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      usage();
      return 0;
    }
    if (i + 1 >= argc) fail(a + (a.rfind("--", 0) == 0 ? " needs a value" : ": unknown argument"));
    const char* v = argv[++i];
    if (a == "--robots") {
      robots = static_cast<long>(number(a, v, 1, 16));
    } else if (a == "--port") {
      port = static_cast<long>(number(a, v, 0, 65000));
    } else if (a == "--key-file") {
      std::ifstream in(v, std::ios::binary);
      if (!in) fail(std::string("cannot read key file ") + v);
      std::stringstream s;
      s << in.rdbuf();
      bool ok = false;
      key = hex_to_bytes(s.str(), &ok);
      if (!ok) key = s.str();
      if (key.size() < 16 || key.size() > 32) {
        fail(std::string("key file ") + v + " holds " + std::to_string(key.size()) +
             " bytes; a robot key is 16 to 32 bytes");
      }
      have_key = true;
    } else if (a == "--key-hex") {
      bool ok = false;
      key = hex_to_bytes(v, &ok);
      if (!ok || key.size() < 16 || key.size() > 32) {
        fail("--key-hex must be 32 to 64 hex digits (16 to 32 bytes)");
      }
      have_key = true;
    } else if (a == "--world") {
      world_path = v;
    } else if (a == "--speed") {
      speed = number(a, v, 0, 1e6);
    } else if (a == "--nack") {
      options.faults.nack = number(a, v, 0, 0.5);
    } else if (a == "--corrupt") {
      options.faults.corrupt = number(a, v, 0, 0.5);
    } else if (a == "--stuck-per-min") {
      options.faults.stuck_per_min = number(a, v, 0, 600);
    } else if (a == "--stuck-ms") {
      options.faults.stuck_ms = static_cast<uint32_t>(number(a, v, 1, 60000));
    } else if (a == "--reset-per-min") {
      options.faults.reset_per_min = number(a, v, 0, 600);
    } else if (a == "--drop-per-min") {
      options.faults.drop_per_min = number(a, v, 0, 600);
    } else if (a == "--seed") {
      options.faults.seed = static_cast<uint32_t>(number(a, v, 0, 4294967295.0));
    } else if (a == "--telemetry-ms") {
      options.telemetry_ms = static_cast<uint32_t>(number(a, v, 10, 60000));
    } else if (a == "--dump") {
      dump_path = v;
    } else if (a == "--exit-after") {
      exit_after = number(a, v, 0, 1e7);
    } else {
      fail("unknown option " + a + " (see --help)");
    }
  }
  if (!have_key) fail("give the robots' pre-shared key: --key-file FILE or --key-hex HEX");
  options.key = key;

  WorldSpec spec;
  if (!world_path.empty()) {
    std::string error;
    if (!load_world_file(world_path, &spec, &error)) fail(error);
    if (robots > 0 && static_cast<size_t>(robots) != spec.robots.size()) {
      fail("--robots " + std::to_string(robots) + " but the world file places " +
           std::to_string(spec.robots.size()) + " robots");
    }
  } else {
    spec = default_world(robots > 0 ? static_cast<size_t>(robots) : 1);
  }
  if (port != 0 && port + static_cast<long>(spec.robots.size()) > 65535) fail("--port too high");

  Simulation sim(spec, options);
  for (size_t i = 0; i < sim.robot_count(); ++i) {
    if (sim.robot(i).modules_found() != 10) {
      fail("robot " + sim.robot(i).id() + " found " +
           std::to_string(sim.robot(i).modules_found()) + " of its 10 modules at boot");
    }
  }
  boost::asio::io_context io;
  std::unique_ptr<Server> server;
  try {
    server.reset(new Server(io, sim, static_cast<uint16_t>(port)));
  } catch (const std::exception& e) {
    fail(std::string("cannot listen on 127.0.0.1 port ") + std::to_string(port) + ": " + e.what());
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  {
    std::ostringstream ready;
    ready << "{\"event\": \"ready\", \"robots\": [";
    for (size_t i = 0; i < sim.robot_count(); ++i) {
      ready << (i ? ", " : "") << "{\"id\": \"" << sim.robot(i).id() << "\", \"url\": \"ws://127.0.0.1:"
            << server->port(i) << "/\"}";
    }
    ready << "]}";
    std::cout << ready.str() << std::endl;
  }

  using clock = std::chrono::steady_clock;
  const auto wall_start = clock::now();
  auto wall_ref = wall_start;
  double sim_ref = sim.time_s();
  int mode = -1;  // 0 idle (real time or --speed), 1 busy
  const size_t kMaxQueued = 1u << 20;
  while (!g_stop) {
    io.poll();
    if (exit_after > 0.0 && sim.time_s() >= exit_after) break;
    if (server->max_queued_bytes() > kMaxQueued) {  // the host reads slower than we talk
      io.run_one_for(std::chrono::milliseconds(1));
      mode = -1;
      continue;
    }
    const int now_mode = sim.busy() ? 1 : 0;
    if (now_mode != mode) {
      mode = now_mode;
      wall_ref = clock::now();
      sim_ref = sim.time_s();
    }
    const double rate = mode == 1 ? speed : (speed > 0.0 ? speed : 1.0);
    if (rate <= 0.0) {
      for (int k = 0; k < 10; ++k) sim.step();
      continue;
    }
    const double wall_s = std::chrono::duration<double>(clock::now() - wall_ref).count();
    const double target = sim_ref + wall_s * rate;
    int n = 0;
    while (sim.time_s() + 0.0005 < target && n < 10) {
      sim.step();
      ++n;
    }
    if (n == 0) io.run_one_for(std::chrono::milliseconds(1));
  }
  const double wall = std::chrono::duration<double>(clock::now() - wall_start).count();
  server.reset();
  io.poll();
  if (!dump_path.empty()) {
    std::ofstream out(dump_path);
    out << sim.state_json() << "\n";
    if (!out) fail("cannot write " + dump_path);
  }
  fprintf(stderr, "milabot-sim: %.1f s simulated in %.1f s wall (%.0f steps/s), %zu blocks placed\n",
          sim.time_s(), wall, wall > 0 ? static_cast<double>(sim.steps()) / wall : 0.0,
          sim.world().placed().size());
  return 0;
}
