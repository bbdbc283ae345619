#include "simulation.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace milabot {
namespace sim {

using nlohmann::json;

namespace {

bool read_cell(const json& v, Cell* out, const std::string& what, std::string* error) {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
      !v[2].is_number_integer()) {
    *error = what + " must be [x, y, z] integers";
    return false;
  }
  *out = {v[0].get<int32_t>(), v[1].get<int32_t>(), v[2].get<int32_t>()};
  return true;
}

json cell_json(const Cell& c) { return json::array({c.x, c.y, c.z}); }

const char* mode_name(milabot_v1_RobotMode m) {
  switch (m) {
    case milabot_v1_RobotMode_ROBOT_BOOT: return "BOOT";
    case milabot_v1_RobotMode_ROBOT_IDLE: return "IDLE";
    case milabot_v1_RobotMode_ROBOT_RUNNING: return "RUNNING";
    case milabot_v1_RobotMode_ROBOT_PAUSED: return "PAUSED";
    case milabot_v1_RobotMode_ROBOT_HOLDING: return "HOLDING";
    case milabot_v1_RobotMode_ROBOT_FAULT: return "FAULT";
  }
  return "?";
}

}  // namespace

bool parse_world(const std::string& text, WorldSpec* out, std::string* error) {
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    *error = "not a JSON object";
    return false;
  }
  if (doc.value("format", "") != "milabot-sim-world") {
    *error = "format is not \"milabot-sim-world\"";
    return false;
  }
  if (!doc.contains("version") || !doc["version"].is_number_integer() || doc["version"] != 1) {
    *error = "version must be 1";
    return false;
  }
  WorldSpec w;
  if (doc.contains("pitch_mm")) {
    if (!doc["pitch_mm"].is_number() || doc["pitch_mm"].get<double>() <= 0.0) {
      *error = "pitch_mm must be a positive number";
      return false;
    }
    w.config.geometry.pitch_m = static_cast<float>(doc["pitch_mm"].get<double>() / 1000.0);
  }
  if (doc.contains("foot_clearance")) {
    if (!doc["foot_clearance"].is_number_integer() || doc["foot_clearance"].get<int>() < 0) {
      *error = "foot_clearance must be a non-negative integer";
      return false;
    }
    w.config.foot_clearance = doc["foot_clearance"].get<int32_t>();
  }
  if (doc.contains("solid")) {
    if (!doc["solid"].is_array()) {
      *error = "solid must be a list of [x, y, z] cells";
      return false;
    }
    for (size_t i = 0; i < doc["solid"].size(); ++i) {
      Cell c;
      if (!read_cell(doc["solid"][i], &c, "solid[" + std::to_string(i) + "]", error)) return false;
      w.solid.push_back(c);
    }
  }
  if (doc.contains("blocks")) {
    const json& blocks = doc["blocks"];
    if (!blocks.is_array()) {
      *error = "blocks must be a list";
      return false;
    }
    std::set<uint32_t> ids;
    for (size_t i = 0; i < blocks.size(); ++i) {
      const json& b = blocks[i];
      const std::string where = "blocks[" + std::to_string(i) + "]";
      if (!b.is_object() || !b.contains("id") || !b["id"].is_number_unsigned() ||
          b["id"].get<uint32_t>() == 0) {
        *error = where + ".id must be an integer >= 1";
        return false;
      }
      BlockSpec s;
      s.id = b["id"].get<uint32_t>();
      if (!ids.insert(s.id).second) {
        *error = where + ": block id " + std::to_string(s.id) + " appears twice";
        return false;
      }
      s.type = b.value("type", "");
      const json size = b.value("size", json());
      if (!size.is_array() || size.size() != 3) {
        *error = where + ".size must be [size_x, size_y, layers]";
        return false;
      }
      for (int k = 0; k < 3; ++k) {
        if (!size[k].is_number_integer() || size[k].get<int>() < 1 || size[k].get<int>() > 16) {
          *error = where + ".size values must be integers 1..16";
          return false;
        }
      }
      s.sx = size[0].get<int32_t>();
      s.sy = size[1].get<int32_t>();
      s.layers = size[2].get<int32_t>();
      w.stock.push_back(s);
    }
  }
  if (doc.contains("feeds")) {
    if (!doc["feeds"].is_array()) {
      *error = "feeds must be a list";
      return false;
    }
    for (size_t i = 0; i < doc["feeds"].size(); ++i) {
      const json& f = doc["feeds"][i];
      const std::string where = "feeds[" + std::to_string(i) + "]";
      Feed feed;
      if (!f.is_object()) {
        *error = where + " must be an object";
        return false;
      }
      feed.id = f.value("id", "feed" + std::to_string(i + 1));
      if (!read_cell(f.value("cell", json()), &feed.cell, where + ".cell", error)) return false;
      w.feeds.push_back(feed);
    }
  }
  if (!doc.contains("robots") || !doc["robots"].is_array() || doc["robots"].empty()) {
    *error = "robots must be a non-empty list";
    return false;
  }
  std::set<std::string> names;
  for (size_t i = 0; i < doc["robots"].size(); ++i) {
    const json& r = doc["robots"][i];
    const std::string where = "robots[" + std::to_string(i) + "]";
    RobotPlacement p;
    if (!r.is_object() || !r.contains("id") || !r["id"].is_string() ||
        r["id"].get<std::string>().empty() || r["id"].get<std::string>().size() > 31) {
      *error = where + ".id must be a string of 1 to 31 bytes";
      return false;
    }
    p.id = r["id"].get<std::string>();
    if (!names.insert(p.id).second) {
      *error = where + ": robot id " + p.id + " appears twice";
      return false;
    }
    if (!read_cell(r.value("foot_a", json()), &p.foot_a, where + ".foot_a", error) ||
        !read_cell(r.value("foot_b", json()), &p.foot_b, where + ".foot_b", error)) {
      return false;
    }
    w.robots.push_back(p);
  }
  *out = w;
  return true;
}

bool load_world_file(const std::string& path, WorldSpec* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = "cannot read world file " + path;
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  if (!parse_world(text.str(), out, error)) {
    *error = "world file " + path + ": " + *error;
    return false;
  }
  return true;
}

WorldSpec default_world(size_t robots) {
  WorldSpec w;
  for (size_t i = 0; i < robots; ++i) {
    const int32_t y = static_cast<int32_t>(6 * i);
    w.robots.push_back({"milabot-" + std::to_string(i + 1), {0, y, 0}, {2, y, 0}});
  }
  return w;
}

Simulation::Simulation(const WorldSpec& spec, const SimOptions& options) : world_(spec.config) {
  for (const Cell& c : spec.solid) world_.add_solid(c);
  for (const BlockSpec& b : spec.stock) world_.add_stock(b);
  for (const Feed& f : spec.feeds) world_.add_feed(f);
  for (size_t i = 0; i < spec.robots.size(); ++i) {
    const RobotPlacement& p = spec.robots[i];
    const size_t index = world_.add_robot(p.id, p.foot_a, p.foot_b);
    RobotSetup setup;
    setup.id = p.id;
    setup.foot_a = p.foot_a;
    setup.foot_b = p.foot_b;
    setup.key = options.key;
    setup.telemetry_ms = options.telemetry_ms;
    setup.faults = options.faults;
    setup.faults.seed = options.faults.seed + 7919u * static_cast<uint32_t>(i);
    robots_.emplace_back(new SoftwareRobot(setup, clock_, world_, index));
  }
}

void Simulation::step() {
  for (auto& r : robots_) r->advance_physics(0.001);
  clock_.advance_us(1000);
  for (auto& r : robots_) r->tick();
  ++steps_;
}

bool Simulation::busy() const {
  for (const auto& r : robots_) {
    if (r->busy()) return true;
  }
  return false;
}

std::string Simulation::state_json() const {
  json doc;
  doc["format"] = "milabot-sim-state";
  doc["version"] = 1;
  doc["time_s"] = clock_.seconds();
  doc["steps"] = steps_;
  json blocks = json::array();
  for (const PlacedBlock& b : world_.placed()) {
    blocks.push_back({{"id", b.spec.id},
                      {"type", b.spec.type},
                      {"size", json::array({b.spec.sx, b.spec.sy, b.spec.layers})},
                      {"origin", cell_json(b.origin)},
                      {"rotation", b.rotation},
                      {"robot", b.robot},
                      {"job_id", b.job_id},
                      {"step_id", b.step_id},
                      {"time_s", b.time_s},
                      {"as_commanded", b.as_commanded},
                      {"settled_elsewhere", b.settled_elsewhere},
                      {"commanded", cell_json(b.commanded)}});
  }
  doc["blocks"] = blocks;
  doc["stock_left"] = world_.stock_left();
  doc["grip_misses"] = world_.grip_misses();
  doc["falls"] = world_.falls();
  json robots = json::array();
  for (size_t i = 0; i < robots_.size(); ++i) {
    const SoftwareRobot& r = *robots_[i];
    const RobotBody& body = world_.robots()[i];
    const master::Interpreter& in = r.interpreter();
    json feet = json::array();
    for (const FootBody& f : body.feet) {
      feet.push_back({{"attached", f.attached},
                      {"vertex", cell_json(f.vertex)},
                      {"sole_m", json::array({f.frame.x, f.frame.y, f.frame.z})}});
    }
    json carriers = json::array();
    for (const auto& c : body.carriers) carriers.push_back(c ? c->id : 0u);
    const hil::I2cStats& bs = r.bus_stats();
    const bus::MasterStats& ms = r.master_stats();
    const FaultCounts& fc = r.faults_injected();
    robots.push_back(
        {{"id", r.id()},
         {"mode", mode_name(in.mode())},
         {"state", master::state_name(in.state())},
         {"job_id", in.job_id()},
         {"step_id", in.current_step_id()},
         {"last_done_step_id", in.last_done_step_id()},
         {"fault_bits", in.fault_bits()},
         {"modules_found", r.modules_found()},
         {"host_connected", r.host_attached()},
         {"authenticated", r.session().authenticated()},
         {"fallen", body.fallen},
         {"feet", feet},
         {"carriers", carriers},
         {"bus",
          {{"writes", bs.writes},
           {"reads", bs.reads},
           {"frames", bs.writes + bs.reads},
           {"bytes", bs.bytes},
           {"nacks", bs.nacks},
           {"corrupted", bs.corrupted},
           {"wire_time_us", bs.wire_time_us},
           {"poll_cycles", r.bus_manager().cycles()},
           {"failed_polls", r.bus_manager().failed_polls()}}},
         {"master",
          {{"transfers", ms.transfers},
           {"failures", ms.failures},
           {"rewrites", ms.rewrites},
           {"rereads", ms.rereads},
           {"bad_responses", ms.bad_responses},
           {"busy", ms.busy},
           {"resyncs", ms.resyncs}}},
         {"faults_injected",
          {{"nacks", fc.nacks},
           {"corruptions", fc.corruptions},
           {"stucks", fc.stucks},
           {"resets", fc.resets},
           {"drops", fc.drops}}}});
  }
  doc["robots"] = robots;
  json events = json::array();
  for (const WorldEvent& e : world_.events()) {
    events.push_back({{"time_s", e.time_s}, {"robot", e.robot}, {"kind", e.kind},
                      {"detail", e.detail}});
  }
  doc["events"] = events;
  return doc.dump();
}

}  // namespace sim
}  // namespace milabot
