// Stub of SimpleFOC 2.3.4 src/common/base_classes/FOCMotor.h: the control enums and the FOCMotor
// members the board layer sets (limits, controllers, PID_velocity, LPF_velocity, calibration
// results). Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_FOCMOTOR_H
#define MILABOT_STUB_SIMPLEFOC_FOCMOTOR_H

#include "Arduino.h"
#include "Sensor.h"
#include "../defaults.h"
#include "../foc_utils.h"
#include "../lowpass_filter.h"
#include "../pid.h"

enum MotionControlType : uint8_t {
  torque = 0x00,    //!< Torque control
  velocity = 0x01,  //!< Velocity motion control
  angle = 0x02,     //!< Position/angle motion control
  velocity_openloop = 0x03,
  angle_openloop = 0x04
};

enum TorqueControlType : uint8_t {
  voltage = 0x00,      //!< Torque control using voltage
  dc_current = 0x01,   //!< Torque control using DC current (one current magnitude)
  foc_current = 0x02,  //!< torque control using dq currents
};

enum FOCModulationType : uint8_t {
  SinePWM = 0x00,         //!< Sinusoidal PWM modulation
  SpaceVectorPWM = 0x01,  //!< Space vector modulation method
  Trapezoid_120 = 0x02,
  Trapezoid_150 = 0x03,
};

enum FOCMotorStatus : uint8_t {
  motor_uninitialized = 0x00,
  motor_initializing = 0x01,
  motor_uncalibrated = 0x02,
  motor_calibrating = 0x03,
  motor_ready = 0x04,
  motor_error = 0x08,
  motor_calib_failed = 0x0E,
  motor_init_failed = 0x0F,
};

class FOCMotor {
 public:
  FOCMotor();

  virtual int init() = 0;
  virtual void disable() = 0;
  virtual void enable() = 0;
  void linkSensor(Sensor* sensor);
  virtual int initFOC() = 0;
  virtual void loopFOC() = 0;
  virtual void move(float target = NOT_SET) = 0;
  virtual void setPhaseVoltage(float Uq, float Ud, float angle_el) = 0;

  float shaftAngle();
  float shaftVelocity();
  float electricalAngle();

  // state variables
  float target;             //!< current target value - depends of the controller
  float shaft_angle;        //!< current motor angle
  float electrical_angle;   //!< current electrical angle
  float shaft_velocity;     //!< current motor velocity
  float current_sp;         //!< target current ( q current )
  float shaft_velocity_sp;  //!< current target velocity
  float shaft_angle_sp;     //!< current target angle
  DQVoltage_s voltage;      //!< current d and q voltage set to the motor
  DQCurrent_s current;      //!< current d and q current measured
  float voltage_bemf;       //!< estimated backemf voltage (if provided KV constant)

  // motor configuration parameters
  float voltage_sensor_align;   //!< sensor and motor align voltage parameter
  float velocity_index_search;  //!< target velocity for index search

  // motor physical parameters
  float phase_resistance;  //!< motor phase resistance
  int pole_pairs;          //!< motor pole pairs number
  float KV_rating;         //!< motor KV rating
  float phase_inductance;  //!< motor phase inductance

  // limiting variables
  float voltage_limit;   //!< Voltage limiting variable - global limit
  float current_limit;   //!< Current limiting variable - global limit
  float velocity_limit;  //!< Velocity limiting variable - global limit

  // motor status variables
  int8_t enabled = 0;  //!< enabled or disabled motor flag
  FOCMotorStatus motor_status = FOCMotorStatus::motor_uninitialized;

  // pwm modulation related variables
  FOCModulationType foc_modulation;  //!< parameter determining modulation algorithm
  int8_t modulation_centered = 1;    //!< centered modulation around driver limit /2

  // configuration structures
  TorqueControlType torque_controller;  //!< parameter determining the torque control type
  MotionControlType controller;         //!< parameter determining the control loop to be used

  // controllers and low pass filters
  PIDController PID_current_q{DEF_PID_CURR_P, DEF_PID_CURR_I, DEF_PID_CURR_D, DEF_PID_CURR_RAMP,
                              DEF_POWER_SUPPLY};
  PIDController PID_current_d{DEF_PID_CURR_P, DEF_PID_CURR_I, DEF_PID_CURR_D, DEF_PID_CURR_RAMP,
                              DEF_POWER_SUPPLY};
  LowPassFilter LPF_current_q{DEF_CURR_FILTER_Tf};
  LowPassFilter LPF_current_d{DEF_CURR_FILTER_Tf};
  PIDController PID_velocity{DEF_PID_VEL_P, DEF_PID_VEL_I, DEF_PID_VEL_D, DEF_PID_VEL_RAMP,
                             DEF_PID_VEL_LIMIT};
  PIDController P_angle{DEF_P_ANGLE_P, 0, 0, 0, DEF_VEL_LIM};
  LowPassFilter LPF_velocity{DEF_VEL_FILTER_Tf};
  LowPassFilter LPF_angle{0.0f};
  unsigned int motion_downsample = DEF_MOTION_DOWNSMAPLE;
  unsigned int motion_cnt = 0;

  // sensor related variables
  float sensor_offset;                   //!< user defined sensor zero offset
  float zero_electric_angle = NOT_SET;   //!< absolute zero electric angle - if available
  Direction sensor_direction = Direction::UNKNOWN;  //!< set to UNKNOWN to set by calibration
  bool pp_check_result = false;

  Sensor* sensor;  //!< Sensor link
};

#endif  // MILABOT_STUB_SIMPLEFOC_FOCMOTOR_H
