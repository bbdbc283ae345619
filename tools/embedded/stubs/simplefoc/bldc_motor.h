// Stub of SimpleFOC 2.3.4 src/BLDCMotor.h. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_BLDCMOTOR_H
#define MILABOT_STUB_SIMPLEFOC_BLDCMOTOR_H

#include "Arduino.h"
#include "common/base_classes/BLDCDriver.h"
#include "common/base_classes/FOCMotor.h"
#include "common/base_classes/Sensor.h"
#include "common/defaults.h"
#include "common/foc_utils.h"

class BLDCMotor : public FOCMotor {
 public:
  // pp pole pairs, R phase resistance [Ohm], KV rating [rpm/V], L phase inductance [H]
  BLDCMotor(int pp, float R = NOT_SET, float KV = NOT_SET, float L = NOT_SET);

  virtual void linkDriver(BLDCDriver* driver);
  BLDCDriver* driver;

  int init() override;
  void disable() override;
  void enable() override;
  int initFOC() override;
  void loopFOC() override;
  void move(float target = NOT_SET) override;

  float Ua, Ub, Uc;  //!< Current phase voltages Ua,Ub and Uc set to motor
  void setPhaseVoltage(float Uq, float Ud, float angle_el) override;

 private:
  int alignSensor();
  long open_loop_timestamp;
};

#endif  // MILABOT_STUB_SIMPLEFOC_BLDCMOTOR_H
