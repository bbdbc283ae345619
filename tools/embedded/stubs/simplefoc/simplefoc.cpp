// Stand-in bodies of the SimpleFOC stub: the motor's loops read the linked sensor and write the
// linked driver through their virtual interfaces (so the sensor's and driver's code stays
// linked, as the real loopFOC() would keep it), the rest touches volatile stand-in registers.
// Not upstream code: no FOC maths here.
#include "bldc_motor.h"
#include "drivers/BLDCDriver3PWM.h"
#include "../standin.h"

using standin::reg32;
using standin::regf;

namespace {
const uintptr_t kFoc = 0x20030000;  // a RAM word block standing in for the PWM timer (TCC1)

// isset() compares with the double NOT_SET, which pulls soft double conversion from libgcc;
// whatever libgcc adds is charged to the core, so the stand-ins compare in float and int.
bool isset(float v) { return v != static_cast<float>(NOT_SET); }
bool isset(int v) { return v != static_cast<int>(NOT_SET); }
}

float _sin(float a) { return regf(kFoc + 0x00) * a; }
float _cos(float a) { return regf(kFoc + 0x04) * a; }
void _sincos(float a, float* s, float* c) {
  *s = _sin(a);
  *c = _cos(a);
}
float _atan2(float y, float x) { return regf(kFoc + 0x08) * y + x; }
float _normalizeAngle(float angle) { return angle - regf(kFoc + 0x0C); }
float _electricalAngle(float shaft_angle, int pole_pairs) {
  return shaft_angle * static_cast<float>(pole_pairs);
}
float _sqrtApprox(float value) { return regf(kFoc + 0x10) * value; }

PIDController::PIDController(float P_, float I_, float D_, float ramp, float limit_)
    : P(P_), I(I_), D(D_), output_ramp(ramp), limit(limit_), error_prev(0.0f),
      output_prev(0.0f), integral_prev(0.0f), timestamp_prev(0) {}
float PIDController::operator()(float error) {
  integral_prev += I * error;
  const float out = P * error + integral_prev + D * (error - error_prev);
  error_prev = error;
  output_prev = _constrain(out, -limit, limit);
  return output_prev;
}
void PIDController::reset() { error_prev = output_prev = integral_prev = 0.0f; }

LowPassFilter::LowPassFilter(float Tf_) : Tf(Tf_), timestamp_prev(0), y_prev(0.0f) {}
float LowPassFilter::operator()(float x) {
  y_prev = Tf * y_prev + x;
  return y_prev;
}

float Sensor::getMechanicalAngle() { return angle_prev; }
float Sensor::getAngle() { return static_cast<float>(full_rotations) * _2PI + angle_prev; }
double Sensor::getPreciseAngle() { return *reinterpret_cast<volatile double*>(kFoc + 0x40); }
float Sensor::getVelocity() { return velocity; }
int32_t Sensor::getFullRotations() { return full_rotations; }
void Sensor::update() {
  const float angle = getSensorAngle();
  velocity = angle - angle_prev;
  angle_prev = angle;
}
int Sensor::needsSearch() { return 0; }
void Sensor::init() { update(); }

FOCMotor::FOCMotor()
    : target(0.0f), shaft_angle(0.0f), electrical_angle(0.0f), shaft_velocity(0.0f),
      current_sp(0.0f), shaft_velocity_sp(0.0f), shaft_angle_sp(0.0f), voltage{0.0f, 0.0f},
      current{0.0f, 0.0f}, voltage_bemf(0.0f), voltage_sensor_align(DEF_VOLTAGE_SENSOR_ALIGN),
      velocity_index_search(DEF_INDEX_SEARCH_TARGET_VELOCITY), phase_resistance(NOT_SET),
      pole_pairs(0), KV_rating(NOT_SET), phase_inductance(NOT_SET),
      voltage_limit(DEF_POWER_SUPPLY), current_limit(DEF_CURRENT_LIM),
      velocity_limit(DEF_VEL_LIM), foc_modulation(FOCModulationType::SinePWM),
      torque_controller(TorqueControlType::voltage), controller(MotionControlType::angle),
      sensor_offset(0.0f), sensor(nullptr) {}
void FOCMotor::linkSensor(Sensor* s) { sensor = s; }
float FOCMotor::shaftAngle() { return sensor ? sensor->getAngle() : shaft_angle; }
float FOCMotor::shaftVelocity() { return sensor ? LPF_velocity(sensor->getVelocity()) : 0.0f; }
float FOCMotor::electricalAngle() {
  return sensor ? _electricalAngle(sensor->getMechanicalAngle(), pole_pairs) : 0.0f;
}

BLDCMotor::BLDCMotor(int pp, float R, float KV, float L)
    : FOCMotor(), driver(nullptr), Ua(0.0f), Ub(0.0f), Uc(0.0f), open_loop_timestamp(0) {
  pole_pairs = pp;
  phase_resistance = R;
  KV_rating = KV;
  phase_inductance = L;
}
void BLDCMotor::linkDriver(BLDCDriver* d) { driver = d; }
int BLDCMotor::init() {
  if (!driver || !driver->initialized) return 0;
  if (isset(phase_resistance)) PID_velocity.limit = current_limit;
  motor_status = FOCMotorStatus::motor_uncalibrated;
  return 1;
}
void BLDCMotor::disable() {
  if (driver) driver->disable();
  enabled = 0;
}
void BLDCMotor::enable() {
  if (driver) driver->enable();
  enabled = 1;
}
int BLDCMotor::alignSensor() {
  if (!isset(zero_electric_angle)) zero_electric_angle = regf(kFoc + 0x14);
  if (sensor_direction == Direction::UNKNOWN) {
    sensor_direction = (reg32(kFoc + 0x18) & 1u) ? Direction::CCW : Direction::CW;
  }
  return (reg32(kFoc + 0x1C) & 1u) ? 1 : 0;
}
int BLDCMotor::initFOC() {
  if (sensor) sensor->update();
  const int ok = alignSensor();
  motor_status = ok ? FOCMotorStatus::motor_ready : FOCMotorStatus::motor_calib_failed;
  return ok;
}
void BLDCMotor::loopFOC() {
  if (!sensor) return;
  sensor->update();
  electrical_angle = electricalAngle();
  setPhaseVoltage(voltage.q, voltage.d, electrical_angle);
}
void BLDCMotor::move(float new_target) {
  if (isset(new_target)) target = new_target;
  shaft_velocity = shaftVelocity();
  current_sp = PID_velocity(target - shaft_velocity);
  voltage.q = isset(phase_resistance) ? current_sp * phase_resistance : current_sp;
  voltage.q = _constrain(voltage.q, -voltage_limit, voltage_limit);
}
void BLDCMotor::setPhaseVoltage(float Uq, float Ud, float angle_el) {
  float s = 0.0f;
  float c = 0.0f;
  _sincos(angle_el, &s, &c);
  Ua = c * Ud - s * Uq;
  Ub = s * Ud + c * Uq;
  Uc = -(Ua + Ub);
  if (driver) driver->setPwm(Ua, Ub, Uc);
}

BLDCDriver3PWM::BLDCDriver3PWM(int phA, int phB, int phC, int en1, int en2, int en3)
    : pwmA(phA), pwmB(phB), pwmC(phC), enableA_pin(en1), enableB_pin(en2), enableC_pin(en3) {
  pwm_frequency = NOT_SET;
  voltage_power_supply = DEF_POWER_SUPPLY;
  voltage_limit = NOT_SET;
  dc_a = dc_b = dc_c = 0.0f;
}
int BLDCDriver3PWM::init() {
  pinMode(static_cast<uint32_t>(pwmA), OUTPUT);
  pinMode(static_cast<uint32_t>(pwmB), OUTPUT);
  pinMode(static_cast<uint32_t>(pwmC), OUTPUT);
  if (isset(enableA_pin)) pinMode(static_cast<uint32_t>(enableA_pin), OUTPUT);
  if (!isset(voltage_limit) || voltage_limit > voltage_power_supply) {
    voltage_limit = voltage_power_supply;
  }
  reg32(kFoc + 0x20) = static_cast<uint32_t>(pwm_frequency);
  initialized = true;
  return 1;
}
void BLDCDriver3PWM::enable() {
  if (isset(enableA_pin)) {
    digitalWrite(static_cast<uint32_t>(enableA_pin), enable_active_high ? HIGH : LOW);
  }
  setPwm(0.0f, 0.0f, 0.0f);
}
void BLDCDriver3PWM::disable() {
  setPwm(0.0f, 0.0f, 0.0f);
  if (isset(enableA_pin)) {
    digitalWrite(static_cast<uint32_t>(enableA_pin), enable_active_high ? LOW : HIGH);
  }
}
void BLDCDriver3PWM::setPwm(float Ua_, float Ub_, float Uc_) {
  dc_a = _constrain(Ua_, 0.0f, voltage_limit) / voltage_power_supply;
  dc_b = _constrain(Ub_, 0.0f, voltage_limit) / voltage_power_supply;
  dc_c = _constrain(Uc_, 0.0f, voltage_limit) / voltage_power_supply;
  regf(kFoc + 0x24) = dc_a;
  regf(kFoc + 0x28) = dc_b;
  regf(kFoc + 0x2C) = dc_c;
}
void BLDCDriver3PWM::setPhaseState(PhaseState sa, PhaseState sb, PhaseState sc) {
  reg32(kFoc + 0x30) = static_cast<uint32_t>(sa) | (static_cast<uint32_t>(sb) << 8) |
                       (static_cast<uint32_t>(sc) << 16);
}
