// Link-check image of the gripper core (tools/embedded_check.py, docs/embedded-check.md): the
// wiring of firmware/gripper/board/main.cpp without Arduino, so that the linker keeps exactly what
// the board's setup(), loop() and Wire callbacks reach. Never run: it only has to link.
//
// The hardware (megaTinyCore's micros/millis, Servo, analogRead, EEPROM, Wire) is replaced by
// stub classes on volatile registers at stand-in addresses of the data space, so every read and
// write is kept and nothing folds away, and the stubs add no RAM of their own. The Wire callbacks
// are reached through volatile function pointers, as the TWI interrupt would call them.
#include <stddef.h>
#include <stdint.h>

#include "gripper.h"
#include "gripper_slave.h"
#include "milabot/bus/frame.h"

// firmware/gripper/board/pins.h (it includes Arduino.h, so its values are repeated here).
#define MILABOT_GRIPPER_ADDRESS 0x20
#define MILABOT_GRIPPER_FW_VERSION 0x0100

namespace {

using milabot::gripper::Gripper;
using milabot::gripper::GripperSlave;

// Stand-in registers (the real ones are megaTinyCore's timers, ADC, NVM and TWI).
inline volatile uint8_t& reg8(uintptr_t address) {
  return *reinterpret_cast<volatile uint8_t*>(address);
}
inline volatile uint16_t& reg16(uintptr_t address) {
  return *reinterpret_cast<volatile uint16_t*>(address);
}
inline volatile uint32_t& reg32(uintptr_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}
const uintptr_t kMicros = 0x0A00;     // a free-running microsecond count
const uintptr_t kServoUs = 0x0A10;    // the servo pulse width
const uintptr_t kAdcResult = 0x0610;  // ADC0 result
const uintptr_t kEeprom = 0x1400;     // EEPROM, mapped into the data space on tinyAVR 2
const size_t kEepromBytes = 256;
const uintptr_t kSerial = 0x1103;     // SIGROW.SERNUM0..9
const uintptr_t kTwiStatus = 0x08A0;  // bit 0: a byte is available
const uintptr_t kTwiData = 0x08A8;
const uintptr_t kTwiEvent = 0x08A4;   // bit 0: a frame was received, bit 1: the master reads

uint32_t micros() { return reg32(kMicros); }
uint32_t millis() { return micros() / 1000u; }

class MicrosClock : public milabot::hal::Clock {
 public:
  uint32_t micros() const override { return ::micros(); }
};

class ServoPin : public milabot::gripper::ServoOutput {
 public:
  void begin(uint16_t first_us) {
    reg16(kServoUs) = first_us;
    attached_ = true;
  }
  void write_us(uint16_t pulse_us) override {
    last_us_ = pulse_us;
    if (attached_) reg16(kServoUs) = pulse_us;
  }
  uint16_t last_us() const { return last_us_; }

 private:
  bool attached_ = false;  // stands in for the Servo object
  uint16_t last_us_ = 1500;
};

class PotPin : public milabot::gripper::PositionSensor {
 public:
  uint16_t read_raw() override { return reg16(kAdcResult); }
};

class EepromStorage : public milabot::hal::Storage {
 public:
  bool read(uint32_t offset, uint8_t* data, size_t len) override {
    if (offset + len > size()) return false;
    const uintptr_t base = kEeprom + static_cast<uintptr_t>(offset);
    for (size_t i = 0; i < len; ++i) data[i] = reg8(base + i);
    return true;
  }
  bool write(uint32_t offset, const uint8_t* data, size_t len) override {
    if (offset + len > size()) return false;
    const uintptr_t base = kEeprom + static_cast<uintptr_t>(offset);
    for (size_t i = 0; i < len; ++i) {
      if (reg8(base + i) != data[i]) reg8(base + i) = data[i];  // EEPROM.update()
    }
    return true;
  }
  size_t size() const override { return kEepromBytes; }
};

uint32_t chip_uid() {
  uint32_t hash = 2166136261u;
  for (uint8_t i = 0; i < 10; ++i) {
    hash ^= reg8(kSerial + i);
    hash *= 16777619u;
  }
  return hash;
}

MicrosClock clock_source;
ServoPin servo;
PotPin pot;
EepromStorage storage;
Gripper core(milabot::gripper::kind_for_bus_address(MILABOT_GRIPPER_ADDRESS), clock_source, servo,
             pot, storage);
GripperSlave slave(MILABOT_GRIPPER_ADDRESS, core);

// ---- Wire target callbacks (the TWI interrupt) ----------------------------------------------
void on_receive(int count) {
  uint8_t frame[milabot::bus::kMaxFrame];
  size_t n = 0;
  while (reg8(kTwiStatus) & 1u) {
    const uint8_t byte = reg8(kTwiData);
    if (n < sizeof frame) frame[n] = byte;
    ++n;
  }
  (void)count;
  slave.receive(frame, n > sizeof frame ? sizeof frame + 1 : n);
}

void on_request() {
  uint8_t frame[milabot::bus::kMaxFrame];
  const size_t n = slave.respond(frame, sizeof frame);
  for (size_t i = 0; i < n; ++i) reg8(kTwiData) = frame[i];
}

void (*volatile receive_isr)(int) = nullptr;
void (*volatile request_isr)() = nullptr;

void setup() {
  core.begin();
  servo.begin(servo.last_us());
  slave.begin(chip_uid(), MILABOT_GRIPPER_FW_VERSION, millis());
  receive_isr = on_receive;  // Wire.onReceive / Wire.onRequest
  request_isr = on_request;
}

void loop() {
  core.update();
  slave.poll(millis());
}

}  // namespace

int main() {
  setup();
  for (;;) {
    loop();
    const uint8_t event = reg8(kTwiEvent);  // what the TWI interrupt would do
    if (event & 1u) receive_isr(static_cast<int>(reg8(kTwiData)));
    if (event & 2u) request_isr();
  }
}
