// Gripper module firmware for the ATtiny1624 (megaTinyCore): the portable core (../core) on
// megaTinyCore's Servo, analogRead, Wire (as a target) and EEPROM. Build: pio run -e gripper.
//
// Loop: the I2C ISRs only copy bytes into and out of the slave's mailbox; loop() executes the
// request, runs the 10 ms control tick and publishes the state, so the core never runs in an ISR.
#include <Arduino.h>
#include <EEPROM.h>
#include <Servo.h>
#include <Wire.h>

#include "../core/gripper.h"
#include "../core/gripper_slave.h"
#include "milabot/bus/frame.h"
#include "pins.h"

namespace {

using milabot::gripper::Gripper;
using milabot::gripper::GripperSlave;

static_assert(MILABOT_GRIPPER_ADDRESS >= 0x08 && MILABOT_GRIPPER_ADDRESS <= 0x77,
              "MILABOT_GRIPPER_ADDRESS must be a 7-bit I2C address");

class MicrosClock final : public milabot::hal::Clock {
 public:
  uint32_t micros() const override { return ::micros(); }
};

class ServoPin final : public milabot::gripper::ServoOutput {
 public:
  // megaTinyCore's Servo keeps a pulse written before attach() and starts pulsing with it, so
  // whatever the core wrote during begin() is the servo's first pulse (1500 us if nothing).
  void attach() { servo_.attach(MILABOT_PIN_SERVO); }
  void write_us(uint16_t pulse_us) override { servo_.writeMicroseconds(pulse_us); }

 private:
  Servo servo_;
};

class PotPin final : public milabot::gripper::PositionSensor {
 public:
  uint16_t read_raw() override { return static_cast<uint16_t>(analogRead(MILABOT_PIN_POT)); }
};

class EepromStorage final : public milabot::hal::Storage {
 public:
  // megaTinyCore indexes a 256-byte EEPROM with uint8_t; the bounds are checked first, in 16 bits
  // (a 32-bit offset + len could wrap).
  bool read(uint32_t offset, uint8_t* data, size_t len) override {
    if (!fits(offset, len)) return false;
    for (size_t i = 0; i < len; ++i) data[i] = EEPROM.read(static_cast<uint8_t>(offset + i));
    return true;
  }
  bool write(uint32_t offset, const uint8_t* data, size_t len) override {
    if (!fits(offset, len)) return false;
    // update() skips unchanged cells: EEPROM wear only where the calibration changed.
    for (size_t i = 0; i < len; ++i) EEPROM.update(static_cast<uint8_t>(offset + i), data[i]);
    return true;
  }
  size_t size() const override { return static_cast<size_t>(EEPROMClass::length()); }

 private:
  static bool fits(uint32_t offset, size_t len) {
    const size_t n = static_cast<size_t>(EEPROMClass::length());
    return offset <= n && len <= n - static_cast<size_t>(offset);
  }
};

static_assert(EEPROMClass::length() <= 256, "EEPROM indexes are uint8_t on this part");

// FNV-1a over the chip's 10-byte serial number (SIGROW.SERNUM0..9): the UID register.
uint32_t chip_uid() {
  const volatile uint8_t* serial = &SIGROW.SERNUM0;
  uint32_t hash = 2166136261u;
  for (uint8_t i = 0; i < 10; ++i) {
    hash ^= serial[i];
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

// ---- I2C ISRs (Wire target callbacks run in the TWI interrupt) -----------------------------
void on_receive(int count) {
  uint8_t frame[milabot::bus::kMaxFrame];
  size_t n = 0;
  while (Wire.available()) {
    const int byte = Wire.read();
    if (n < sizeof frame) frame[n] = static_cast<uint8_t>(byte);
    ++n;  // counts past the buffer so an over-long frame is seen as such
  }
  (void)count;
  // Over-long frames are passed as 33 bytes: the engine answers BAD_LENGTH.
  slave.receive(frame, n > sizeof frame ? sizeof frame + 1 : n);
}

void on_request() {
  uint8_t frame[milabot::bus::kMaxFrame];
  const size_t n = slave.respond(frame, sizeof frame);
  Wire.write(frame, n);
}

}  // namespace

void setup() {
  analogReadResolution(12);  // tinyAVR 2-series ADC: the core works in 12-bit counts
  core.begin();              // loads the calibration, measures, picks the first pulse
  servo.attach();           // starts pulsing with the pulse the core chose
  slave.begin(chip_uid(), MILABOT_GRIPPER_FW_VERSION, millis());
  Wire.onReceive(on_receive);
  Wire.onRequest(on_request);
  Wire.begin(MILABOT_GRIPPER_ADDRESS);
}

void loop() {
  core.update();
  slave.poll(millis());
}
