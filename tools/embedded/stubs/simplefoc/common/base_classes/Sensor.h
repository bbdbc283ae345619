// Stub of SimpleFOC 2.3.4 src/common/base_classes/Sensor.h: the Direction enum and the Sensor
// base class that MagneticSensorAS5047 derives from (getSensorAngle() is what a sensor
// implements; update()/getAngle()/getVelocity() are the base class's). Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_SENSOR_H
#define MILABOT_STUB_SIMPLEFOC_SENSOR_H

#include <stdint.h>

enum Direction : int8_t {
  CW = 1,      // clockwise
  CCW = -1,    // counter clockwise
  UNKNOWN = 0  // not yet known or invalid state
};

enum Pullup : uint8_t {
  USE_INTERN = 0x00,  //!< Use internal pullups
  USE_EXTERN = 0x01   //!< Use external pullups
};

class Sensor {
  friend class SmoothingSensor;

 public:
  virtual ~Sensor() = default;

  virtual float getMechanicalAngle();
  virtual float getAngle();
  virtual double getPreciseAngle();
  virtual float getVelocity();
  virtual int32_t getFullRotations();
  virtual void update();
  virtual int needsSearch();

  float min_elapsed_time = 0.000100f;

 protected:
  virtual float getSensorAngle() = 0;
  virtual void init();

  float velocity = 0.0f;
  float angle_prev = 0.0f;
  long angle_prev_ts = 0;
  float vel_angle_prev = 0.0f;
  long vel_angle_prev_ts = 0;
  int32_t full_rotations = 0;
  int32_t vel_full_rotations = 0;
};

#endif  // MILABOT_STUB_SIMPLEFOC_SENSOR_H
