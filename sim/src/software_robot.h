// One software robot (docs/sim.md): the REAL firmware cores on simulated hardware.
//
//   master   bus::BusMaster + master::BusManager + master::Interpreter + master::Session (the
//            ESP32-C3 core), HMAC by mbedTLS, on a hil::SimI2cBus at 400 kHz
//   joints   5 x (hil::MotorPlant + 2 hil::As5047Model + hil::RamStorage flash ->
//            joint::JointController + joint::JointSlave)
//   grippers 2 feet + 3 carriers x (hil::ServoModel -> gripper::Gripper + gripper::GripperSlave)
//
// Time runs in lock-step with one simulated clock: every millisecond the plants advance, each
// joint core ticks (1 kHz, its control rate), each gripper core updates (its 10 ms ticks fall due
// on the clock) and every module's main loop services its bus mailbox; every 10 ms the master
// polls the bus and its interpreter and session tick. A bus transaction takes wire time on the
// robot's own bus clock (9 bits a byte at 400 kHz), which decides whether a module's main loop has
// had time (kServiceLatencyUs) to service a request before the master reads the answer (else it
// answers BUSY, exactly like the ISR handoff on the board); the cycle itself is instantaneous on
// the cores' clock, so bus faults never perturb the control loops' timing.
//
// The robot tells the World what it physically does: the true joint angles (its free foot follows
// them), its feet closing and opening and its carriers opening and closing, with the step the
// master is running (so a pick knows which block it asked for and a place where it meant it).
#ifndef MILABOT_SIM_SOFTWARE_ROBOT_H
#define MILABOT_SIM_SOFTWARE_ROBOT_H

#include <stdint.h>

#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>

#include "as5047_model.h"
#include "bus_manager.h"
#include "gripper.h"
#include "gripper_slave.h"
#include "hmac.h"
#include "i2c_bus.h"
#include "interpreter.h"
#include "joint_controller.h"
#include "joint_slave.h"
#include "motor_plant.h"
#include "ram_storage.h"
#include "servo_model.h"
#include "session.h"
#include "sim_clock.h"
#include "world.h"

namespace milabot {
namespace sim {

constexpr uint32_t kServiceLatencyUs = 100;  // a module's main loop services its mailbox this often
constexpr uint16_t kFirmwareVersion = 0x0100;

// Fault injection of one robot (docs/sim.md, "Faults"). Probabilities per bus transaction,
// rates per simulated minute.
struct FaultConfig {
  double nack = 0.0;           // a transaction is not acknowledged
  double corrupt = 0.0;        // a transaction has one byte flipped (request or response)
  double stuck_per_min = 0.0;  // SDA held low for stuck_ms
  uint32_t stuck_ms = 40;
  double reset_per_min = 0.0;  // a module reboots
  double drop_per_min = 0.0;   // the host connection drops
  uint32_t seed = 1;
};

struct FaultCounts {
  uint32_t nacks = 0;
  uint32_t corruptions = 0;
  uint32_t stucks = 0;
  uint32_t resets = 0;
  uint32_t drops = 0;
};

// Cryptographic nonces from the OS (a real robot uses its hardware RNG).
class OsRandom final : public master::Random {
 public:
  void fill(uint8_t* out, size_t n) override;

 private:
  std::random_device device_;
};

class JointModule final : public hil::I2cSlave {
 public:
  JointModule(uint8_t address, hil::SimClock& clock, const hil::SimClock& bus_clock, bool yaw,
              double start_rad, uint32_t seed);
  void advance(double dt_s) { plant_.advance(dt_s); }
  void tick(uint32_t now_ms);
  double angle() const { return plant_.output_angle(); }
  hil::MotorPlant& plant() { return plant_; }
  joint::JointController& core() { return *core_; }

  void on_write(const uint8_t* data, size_t n) override;
  size_t on_read(uint8_t* data, size_t n) override;
  void on_reset() override;

 private:
  void boot();

  uint8_t address_;
  hil::SimClock& clock_;
  const hil::SimClock& bus_clock_;
  hil::MotorPlant plant_;
  hil::As5047Model output_encoder_;
  hil::As5047Model motor_encoder_;
  hil::RamStorage flash_;
  std::optional<joint::JointController> core_;
  std::optional<joint::JointSlave> slave_;
  uint64_t received_at_us_ = 0;
  bool pending_ = false;
  uint32_t boots_ = 0;
};

class GripperModule final : public hil::I2cSlave {
 public:
  GripperModule(uint8_t address, hil::SimClock& clock, const hil::SimClock& bus_clock, uint32_t seed);
  void advance(double dt_s) { model_.advance(dt_s); }
  void tick(uint32_t now_ms);
  // 0 at the closed endpoint, 1 at the open one (from the true servo angle).
  double opening() const;
  hil::ServoModel& model() { return model_; }
  gripper::Gripper& core() { return *core_; }

  void on_write(const uint8_t* data, size_t n) override;
  size_t on_read(uint8_t* data, size_t n) override;
  void on_reset() override;

 private:
  class Output final : public gripper::ServoOutput {
   public:
    explicit Output(hil::ServoModel& m) : m_(m) {}
    void write_us(uint16_t us) override { m_.write_us(us); }

   private:
    hil::ServoModel& m_;
  };
  class Pot final : public gripper::PositionSensor {
   public:
    explicit Pot(hil::ServoModel& m) : m_(m) {}
    uint16_t read_raw() override { return m_.read_pot(); }

   private:
    hil::ServoModel& m_;
  };
  void boot();

  uint8_t address_;
  gripper::Kind kind_;
  hil::SimClock& clock_;
  const hil::SimClock& bus_clock_;
  hil::ServoModel model_;
  Output output_;
  Pot pot_;
  hil::RamStorage eeprom_;
  gripper::Calibration cal_;
  std::optional<gripper::Gripper> core_;
  std::optional<gripper::GripperSlave> slave_;
  uint64_t received_at_us_ = 0;
  bool pending_ = false;
  uint32_t boots_ = 0;
};

struct RobotSetup {
  std::string id = "milabot-1";
  Cell foot_a{0, 0, 0};
  Cell foot_b{2, 0, 0};
  std::string key;  // pre-shared key bytes
  uint32_t telemetry_ms = 40;
  FaultConfig faults;
};

class SoftwareRobot {
 public:
  // `clock` is the simulation's clock (shared by every robot and the world).
  SoftwareRobot(const RobotSetup& setup, hil::SimClock& clock, World& world, size_t world_index);
  SoftwareRobot(const SoftwareRobot&) = delete;
  SoftwareRobot& operator=(const SoftwareRobot&) = delete;

  // One millisecond: call advance_physics(1 ms) for every robot, advance the clock, then tick().
  void advance_physics(double dt_s);
  void tick();

  // Host link (the WebSocket server calls these; `transport` must outlive the connection).
  void host_connected(master::Transport& transport);
  void host_message(const uint8_t* data, size_t n);
  void host_disconnected();
  bool host_attached() const { return transport_ != nullptr; }
  // Fault injection asks the server to drop the connection (set by the server).
  void set_drop_handler(void (*handler)(void*), void* context) {
    drop_handler_ = handler;
    drop_context_ = context;
  }

  // Whether anything is moving or about to (false: idle, holding, faulted or waiting on a sync).
  bool busy() const;
  const std::string& id() const { return setup_.id; }
  uint8_t modules_found() const { return found_; }
  const master::Interpreter& interpreter() const { return interpreter_; }
  const master::BusManager& bus_manager() const { return manager_; }
  const master::Session& session() const { return session_; }
  const hil::I2cStats& bus_stats() const { return bus_.stats(); }
  const bus::MasterStats& master_stats() const { return master_.stats(); }
  const FaultCounts& faults_injected() const { return injected_; }
  JointModule& joint(int j) { return *joints_[j]; }
  GripperModule& foot(int f) { return *grippers_[f]; }
  GripperModule& carrier(int k) { return *grippers_[2 + k]; }
  hil::SimI2cBus& bus() { return bus_; }
  master::JointVector joint_angles() const;

 private:
  struct StepInfo {
    pb_size_t action = 0;
    uint32_t carrier = 0;
    uint32_t block_id = 0;
    Cell origin;
    uint32_t rotation = 0;
  };
  const StepInfo* current_step() const;
  void inject_faults(uint32_t now_ms);
  void watch_grippers(double now_s);
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

  RobotSetup setup_;
  hil::SimClock& clock_;
  World& world_;
  size_t world_index_;
  hil::SimClock bus_clock_;
  hil::SimI2cBus bus_;
  std::unique_ptr<JointModule> joints_[5];
  std::unique_ptr<GripperModule> grippers_[5];
  bus::BusMaster master_;
  master::BusManager manager_;
  master::Interpreter interpreter_;
  master::MbedTlsHmac hmac_;
  OsRandom random_;
  master::Session session_;
  master::SessionHub hub_;
  master::Transport* transport_ = nullptr;
  uint8_t found_ = 0;
  uint32_t ms_ = 0;

  // Physical gripper states seen by the world (with hysteresis).
  bool closed_[5] = {true, true, true, true, true};
  std::map<std::pair<uint32_t, uint32_t>, StepInfo> steps_;  // (job, step id) from the host
  std::unique_ptr<milabot_v1_Envelope> rx_;

  std::mt19937 rng_;
  FaultCounts injected_;
  uint32_t stuck_until_ms_ = 0;
  void (*drop_handler_)(void*) = nullptr;
  void* drop_context_ = nullptr;
};

}  // namespace sim
}  // namespace milabot

#endif  // MILABOT_SIM_SOFTWARE_ROBOT_H
