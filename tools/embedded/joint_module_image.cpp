// Link-check image of the joint core (tools/embedded_check.py, docs/embedded-check.md): the
// wiring of firmware/joint_module/board/main.cpp without Arduino or SimpleFOC, so that the linker
// keeps exactly what the board's setup(), loop() and Wire callbacks reach. Never run.
//
// SimpleFOC (sensors, DRV8316 driver, BLDCMotor's loopFOC/move), SPI, Wire, analogRead and the
// SAMD51 flash are replaced by stub classes on volatile registers at stand-in addresses, so every
// read and write is kept, nothing folds away and the stubs add no RAM of their own. The Wire
// callbacks are reached through volatile function pointers, as the I2C interrupt would call them.
#include <stddef.h>
#include <stdint.h>

#include "joint_controller.h"
#include "joint_params.h"
#include "joint_slave.h"
#include "milabot/bus/registers.h"

using milabot::joint::JointController;
using milabot::joint::JointParams;
using milabot::joint::JointSlave;
namespace hal = milabot::hal;

namespace {

const uint16_t kFirmwareVersion = 0x0100;

// Stand-in peripheral registers (the real ones are SERCOM SPI/I2C, TCC, ADC, NVMCTRL).
inline volatile uint32_t& reg32(uintptr_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}
inline volatile float& regf(uintptr_t address) {
  return *reinterpret_cast<volatile float*>(address);
}
inline volatile uint8_t& reg8(uintptr_t address) {
  return *reinterpret_cast<volatile uint8_t*>(address);
}
const uintptr_t kMicros = 0x40001000;
const uintptr_t kMotorSensor = 0x40002000;   // angle, error flag, diagnostics, magnitude
const uintptr_t kOutputSensor = 0x40002100;
const uintptr_t kDriver = 0x40003000;        // enable, status, limits, target, current, ...
const uintptr_t kGpio = 0x41008000;          // fault pin, address straps, LED
const uintptr_t kFlash = 0x0007E000;         // the reserved erase block
const uintptr_t kI2c = 0x43000000;           // status, data, event

uint32_t micros() { return reg32(kMicros); }
uint32_t millis() { return micros() / 1000u; }

// ---- hal adapters (board: SimpleFOC objects) --------------------------------------------------
class As5047Encoder final : public hal::Encoder {
 public:
  explicit As5047Encoder(uintptr_t base) : base_(base) {}
  hal::EncoderAngle read_angle() override {
    hal::EncoderAngle a;
    a.raw = static_cast<uint16_t>(reg32(base_) & 0x3FFF);
    a.errors = (reg32(base_ + 4) & 1u) ? hal::kEncoderFraming : hal::kEncoderOk;
    return a;
  }
  hal::EncoderDiagnostics read_diagnostics() override {
    hal::EncoderDiagnostics d;
    const uint32_t diag = reg32(base_ + 8);
    d.magnitude = static_cast<uint16_t>(reg32(base_ + 12) & 0x3FFF);
    d.agc = static_cast<uint8_t>(diag & 0xFF);
    d.errors = static_cast<uint8_t>((diag >> 8) & 0x3F);
    return d;
  }

 private:
  const uintptr_t base_;
};

class FocDriver final : public hal::MotorDriver {
 public:
  bool enable() override {
    if ((reg32(kGpio) & 1u) == 0) return false;  // nFAULT low
    reg32(kDriver) = 1;
    return true;
  }
  void disable() override {
    target_ = 0.0f;
    reg32(kDriver) = 0;
  }
  void set_limits(float voltage_v, float current_a, float velocity_rad_s) override {
    regf(kDriver + 4) = voltage_v;
    regf(kDriver + 8) = current_a;
    regf(kDriver + 12) = velocity_rad_s;
    velocity_limit_ = velocity_rad_s;
  }
  void set_velocity(float motor_rad_s) override {
    target_ = motor_rad_s < -velocity_limit_  ? -velocity_limit_
              : motor_rad_s > velocity_limit_ ? velocity_limit_
                                              : motor_rad_s;
  }
  float current_a() const override { return regf(kDriver + 16); }
  uint16_t status() override {
    raw_ = reg32(kDriver + 20) & 0xFFFFFF;
    return static_cast<uint16_t>(reg32(kDriver + 24) & 0xFF);
  }
  uint32_t raw_status() const override { return raw_; }
  float supply_voltage() const override {
    return static_cast<float>(reg32(kDriver + 28) & 0xFFF) * (3.3f / 4095.0f) * 11.0f;
  }
  void clear_faults() override { reg32(kDriver + 32) = 1; }
  bool align(hal::MotorAlignment& out) override {
    reg32(kDriver + 36) = 1;  // motor.initFOC() with nothing known
    out.zero_electric_angle = regf(kDriver + 40);
    out.direction = (reg32(kDriver + 44) & 1u) ? -1 : 1;
    return (reg32(kDriver + 48) & 1u) != 0;
  }
  bool apply_alignment(const hal::MotorAlignment& a) override {
    regf(kDriver + 40) = a.zero_electric_angle;
    reg32(kDriver + 44) = a.direction < 0 ? 1u : 0u;
    return (reg32(kDriver + 48) & 1u) != 0;
  }
  float target() const { return target_; }

 private:
  float target_ = 0.0f;
  float velocity_limit_ = 0.0f;
  uint32_t raw_ = 0;
};

class MicrosClock final : public hal::Clock {
 public:
  uint32_t micros() const override { return ::micros(); }
};

// board/samd51_flash.cpp: one 512-byte page at the end of the application area.
class Samd51FlashStorage final : public hal::Storage {
 public:
  static const size_t kPageBytes = 512;
  bool read(uint32_t offset, uint8_t* data, size_t len) override {
    if (offset + len > kPageBytes) return false;
    for (size_t i = 0; i < len; ++i) data[i] = reg8(kFlash + offset + i);
    return true;
  }
  bool write(uint32_t offset, const uint8_t* data, size_t len) override {
    if (offset + len > kPageBytes) return false;
    for (size_t i = 0; i < len; ++i) reg8(kFlash + offset + i) = data[i];
    return true;
  }
  size_t size() const override { return kPageBytes; }
};

As5047Encoder output_encoder(kOutputSensor);
As5047Encoder motor_encoder(kMotorSensor);
FocDriver foc;
MicrosClock clock_source;
Samd51FlashStorage flash;
JointParams params = milabot::joint::default_joint_params();
JointController core(params, output_encoder, motor_encoder, foc, clock_source, flash);
JointSlave* slave = nullptr;
uint32_t last_tick_us = 0;
uint32_t period_us = 1000;

uint8_t bus_address() {
  int index = static_cast<int>((reg32(kGpio) >> 1) & 7u);  // the three address straps
  if (index >= milabot::bus::kJointCount) index = 0;
  return static_cast<uint8_t>(milabot::bus::kJointAddressBase + index);
}

// ---- I2C target callbacks ---------------------------------------------------------------------
void on_receive(int n) {
  uint8_t buf[milabot::bus::kMaxFrame + 1];
  size_t got = 0;
  while (reg32(kI2c) & 1u) {
    const uint8_t c = reg8(kI2c + 4);
    if (got < sizeof(buf)) buf[got++] = c;
  }
  (void)n;
  if (slave) slave->on_receive(buf, got);
}

void on_request() {
  uint8_t buf[milabot::bus::kMaxFrame];
  const size_t n = slave ? slave->on_request(buf, sizeof(buf)) : 0;
  for (size_t i = 0; i < n; ++i) reg8(kI2c + 4) = buf[i];
}

uint32_t chip_uid() {
  const uint32_t* w0 = reinterpret_cast<const uint32_t*>(0x008061FC);
  const uint32_t* w1 = reinterpret_cast<const uint32_t*>(0x00806010);
  return *w0 ^ w1[0] ^ w1[1] ^ w1[2];
}

void (*volatile receive_isr)(int) = nullptr;
void (*volatile request_isr)() = nullptr;

void setup() {
  period_us = 1000000u / params.control_hz;
  core.boot();
  static JointSlave slave_instance(bus_address(), core);
  slave = &slave_instance;
  slave->begin(chip_uid(), kFirmwareVersion, millis());
  receive_isr = on_receive;  // Wire.onReceive / Wire.onRequest
  request_isr = on_request;
  last_tick_us = micros();
}

void loop() {
  regf(kDriver + 52) = foc.target();  // motor.loopFOC(); motor.move(foc.target());
  slave->service(millis());
  const uint32_t now = micros();
  if (now - last_tick_us >= period_us) {
    last_tick_us += period_us;
    if (now - last_tick_us > 10u * period_us) last_tick_us = now;
    core.tick();
    slave->poll(millis());
    reg32(kGpio + 4) = core.state() == milabot::joint::State::kFault ? 1u : 0u;  // LED
  }
}

}  // namespace

int main() {
  setup();
  for (;;) {
    loop();
    const uint32_t event = reg32(kI2c + 8);  // what the I2C interrupt would do
    if (event & 1u) receive_isr(static_cast<int>(event >> 8));
    if (event & 2u) request_isr();
  }
}
