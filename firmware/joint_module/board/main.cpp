// MILAbot joint module, Adafruit Feather M4 Express board layer. It only wires the portable core
// (../core) to SimpleFOC, Wire and flash:
//   loop(): loopFOC() + move() as fast as the CPU allows (the inner velocity loop), the bus
//   mailbox serviced every pass, and the core's control tick at its fixed rate (1 kHz).
//   Wire callbacks (I2C interrupt): bytes into / out of the bus engine's mailbox, nothing else.
#include <Arduino.h>
#include <SPI.h>
#include <SimpleFOC.h>
#include <SimpleFOCDrivers.h>
#include <Wire.h>

#include "drivers/drv8316/drv8316.h"
#include "encoders/as5047/MagneticSensorAS5047.h"
#include "../core/joint_controller.h"
#include "../core/joint_slave.h"
#include "milabot/bus/registers.h"
#include "pins.h"
#include "samd51_flash.h"

using milabot::joint::JointController;
using milabot::joint::JointParams;
using milabot::joint::JointSlave;
namespace hal = milabot::hal;

namespace {

const uint16_t kFirmwareVersion = 0x0100;  // 1.0
const float kPhaseResistance = 5.6f;       // GM3506, ohm

// ---- SimpleFOC objects ---------------------------------------------------------------------
MagneticSensorAS5047 motor_sensor(pins::kMotorEncoderCs);
MagneticSensorAS5047 output_sensor(pins::kOutputEncoderCs);
DRV8316Driver3PWM driver(pins::kPwmA, pins::kPwmB, pins::kPwmC, pins::kDriverCs, false,
                         pins::kDriverOff, pins::kDriverFault);
BLDCMotor motor(11, kPhaseResistance);

// ---- hal adapters --------------------------------------------------------------------------
class As5047Encoder final : public hal::Encoder {
 public:
  explicit As5047Encoder(MagneticSensorAS5047& s) : s_(s) {}
  hal::EncoderAngle read_angle() override {
    hal::EncoderAngle a;
    a.raw = static_cast<uint16_t>(s_.readRawAngle() & 0x3FFF);
    a.errors = s_.isErrorFlag() ? hal::kEncoderFraming : hal::kEncoderOk;
    return a;
  }
  hal::EncoderDiagnostics read_diagnostics() override {
    hal::EncoderDiagnostics d;
    const AS5047Diagnostics diag = s_.readDiagnostics();
    d.magnitude = static_cast<uint16_t>(s_.readMagnitude() & 0x3FFF);
    d.agc = static_cast<uint8_t>(diag.agc);
    uint8_t e = 0;
    if (diag.magl) e |= hal::kEncoderMagnetLow;
    if (diag.magh) e |= hal::kEncoderMagnetHigh;
    if (diag.cof) e |= hal::kEncoderCordicOverflow;
    const AS5047Error err = s_.clearErrorFlag();  // reads (and clears) ERRFL
    if (err.framingError) e |= hal::kEncoderFraming;
    if (err.commandInvalid) e |= hal::kEncoderCommand;
    if (err.parityError) e |= hal::kEncoderParity;
    d.errors = e;
    return d;
  }

 private:
  MagneticSensorAS5047& s_;
};

class FocDriver final : public hal::MotorDriver {
 public:
  bool enable() override {
    if (digitalRead(pins::kDriverFault) == LOW) return false;
    motor.enable();
    return true;
  }
  void disable() override {
    target_ = 0.0f;
    motor.disable();
  }
  void set_limits(float voltage_v, float current_a, float velocity_rad_s) override {
    motor.voltage_limit = voltage_v;
    motor.current_limit = current_a;
    motor.PID_velocity.limit = current_a;  // with phase_resistance set the PID outputs amps
    motor.velocity_limit = velocity_rad_s;
    velocity_limit_ = velocity_rad_s;
  }
  void set_velocity(float motor_rad_s) override {
    target_ = _constrain(motor_rad_s, -velocity_limit_, velocity_limit_);
  }
  float current_a() const override { return motor.current_sp; }
  uint16_t status() override {
    DRV8316Status s = driver.getStatus();
    uint16_t bits = 0;
    if (s.isFault() || digitalRead(pins::kDriverFault) == LOW) bits |= hal::kDriverFault;
    if (s.isOverCurrent()) bits |= hal::kDriverOverCurrent;
    if (s.isOverTemperatureShutdown()) bits |= hal::kDriverOverTemperature;
    if (s.isOverTemperatureWarning()) bits |= hal::kDriverTemperatureWarning;
    if (s.isOverVoltage()) bits |= hal::kDriverOverVoltage;
    if (s.isChargePumpUnderVoltage() || s.isBuckUnderVoltage()) bits |= hal::kDriverUnderVoltage;
    if (s.isSPIError() || s.isSPIParityError() || s.isSPIClockFramingError() ||
        s.isSPIAddressError()) {
      bits |= hal::kDriverSpiError;
    }
    // Raw registers rebuilt from the decoded bits (DRV8316 datasheet bit positions).
    uint32_t ic = (s.isFault() ? 1u : 0u) | (s.isOverTemperature() ? 2u : 0u) |
                  (s.isOverVoltage() ? 4u : 0u) | (s.isPowerOnReset() ? 8u : 0u) |
                  (s.isOverCurrent() ? 16u : 0u) | (s.isSPIError() ? 32u : 0u) |
                  (s.isBuckError() ? 64u : 0u);
    uint32_t st1 = (s.isOverCurrent_Al() ? 1u : 0u) | (s.isOverCurrent_Ah() ? 2u : 0u) |
                   (s.isOverCurrent_Bl() ? 4u : 0u) | (s.isOverCurrent_Bh() ? 8u : 0u) |
                   (s.isOverCurrent_Cl() ? 16u : 0u) | (s.isOverCurrent_Ch() ? 32u : 0u) |
                   (s.isOverTemperatureShutdown() ? 64u : 0u) |
                   (s.isOverTemperatureWarning() ? 128u : 0u);
    uint32_t st2 = (s.isSPIAddressError() ? 1u : 0u) | (s.isSPIClockFramingError() ? 2u : 0u) |
                   (s.isSPIParityError() ? 4u : 0u) | (s.isChargePumpUnderVoltage() ? 8u : 0u) |
                   (s.isBuckUnderVoltage() ? 16u : 0u) | (s.isBuckOverCurrent() ? 32u : 0u) |
                   (s.isOneTimeProgrammingError() ? 64u : 0u);
    raw_ = ic | (st1 << 8) | (st2 << 16);
    return bits;
  }
  uint32_t raw_status() const override { return raw_; }
  float supply_voltage() const override {
    return static_cast<float>(analogRead(pins::kSupplySense)) * (3.3f / 4095.0f) *
           pins::kSupplyDivider;
  }
  void clear_faults() override { driver.clearFault(); }
  bool align(hal::MotorAlignment& out) override {
    motor.zero_electric_angle = NOT_SET;
    motor.sensor_direction = Direction::UNKNOWN;
    const bool ok = motor.initFOC() == 1;  // blocking: turns the rotor a few electrical degrees
    out.zero_electric_angle = motor.zero_electric_angle;
    out.direction = motor.sensor_direction == Direction::CCW ? -1 : 1;
    return ok;
  }
  bool apply_alignment(const hal::MotorAlignment& a) override {
    motor.zero_electric_angle = a.zero_electric_angle;
    motor.sensor_direction = a.direction < 0 ? Direction::CCW : Direction::CW;
    return motor.initFOC() == 1;  // both known: no motion, only the checks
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

As5047Encoder output_encoder(output_sensor);
As5047Encoder motor_encoder(motor_sensor);
FocDriver foc;
MicrosClock clock_source;
Samd51FlashStorage flash;
JointParams params = milabot::joint::default_joint_params();
JointController core(params, output_encoder, motor_encoder, foc, clock_source, flash);
JointSlave* slave = nullptr;
uint32_t last_tick_us = 0;
uint32_t period_us = 1000;

uint8_t bus_address() {
  const int b0 = digitalRead(pins::kAddressStrap0) == LOW ? 0 : 1;
  const int b1 = digitalRead(pins::kAddressStrap1) == LOW ? 0 : 1;
  const int b2 = digitalRead(pins::kAddressStrap2) == LOW ? 0 : 1;
  int index = b0 | (b1 << 1) | (b2 << 2);
  if (index >= milabot::bus::kJointCount) index = 0;
  return static_cast<uint8_t>(milabot::bus::kJointAddressBase + index);
}

// ---- I2C target callbacks (interrupt context: copy bytes, nothing else) ----------------------
void on_receive(int n) {
  uint8_t buf[milabot::bus::kMaxFrame + 1];
  size_t got = 0;
  while (Wire.available()) {
    const int c = Wire.read();
    if (got < sizeof(buf)) buf[got++] = static_cast<uint8_t>(c);
  }
  (void)n;
  if (slave) slave->on_receive(buf, got);  // an over-long frame arrives as 33 bytes: BAD_LENGTH
}

void on_request() {
  uint8_t buf[milabot::bus::kMaxFrame];
  const size_t n = slave ? slave->on_request(buf, sizeof(buf)) : 0;
  Wire.write(buf, n);
}

uint32_t chip_uid() {
  // SAMD51 serial number words (datasheet 9.6), folded into 32 bits.
  const uint32_t* w0 = reinterpret_cast<const uint32_t*>(0x008061FC);
  const uint32_t* w1 = reinterpret_cast<const uint32_t*>(0x00806010);
  return *w0 ^ w1[0] ^ w1[1] ^ w1[2];
}

}  // namespace

void setup() {
  pinMode(pins::kLed, OUTPUT);
  pinMode(pins::kAddressStrap0, INPUT_PULLUP);
  pinMode(pins::kAddressStrap1, INPUT_PULLUP);
  pinMode(pins::kAddressStrap2, INPUT_PULLUP);
  pinMode(pins::kDriverFault, INPUT_PULLUP);
  analogReadResolution(12);

  SPI.begin();
  motor_sensor.init(&SPI);
  output_sensor.init(&SPI);
  motor.linkSensor(&motor_sensor);

  driver.voltage_power_supply = 14.0f;
  driver.init(&SPI);  // DRV8316 configured over SPI (3-PWM mode), then the PWM timer
  motor.linkDriver(&driver);

  motor.controller = MotionControlType::velocity;
  motor.torque_controller = TorqueControlType::voltage;
  motor.foc_modulation = FOCModulationType::SpaceVectorPWM;
  motor.PID_velocity.P = 0.06f;  // A per rad/s (the hil_mocks plant uses the same gains)
  motor.PID_velocity.I = 2.0f;
  motor.PID_velocity.D = 0.0f;
  motor.PID_velocity.output_ramp = 1000.0f;
  motor.LPF_velocity.Tf = 0.005f;
  motor.init();

  period_us = 1000000u / params.control_hz;
  core.boot();  // loads the calibration (apply_alignment -> initFOC without motion) or not
  static JointSlave slave_instance(bus_address(), core);
  slave = &slave_instance;
  slave->begin(chip_uid(), kFirmwareVersion, millis());

  Wire.begin(slave->registers().address());  // I2C target
  Wire.onReceive(on_receive);
  Wire.onRequest(on_request);
  last_tick_us = micros();
}

void loop() {
  motor.loopFOC();
  motor.move(foc.target());
  slave->service(millis());  // a pending bus request, as soon as possible
  const uint32_t now = micros();
  if (now - last_tick_us >= period_us) {
    last_tick_us += period_us;
    if (now - last_tick_us > 10u * period_us) last_tick_us = now;  // after a long stall
    core.tick();
    slave->poll(millis());
    digitalWrite(pins::kLed, core.state() == milabot::joint::State::kFault ? HIGH : LOW);
  }
}
