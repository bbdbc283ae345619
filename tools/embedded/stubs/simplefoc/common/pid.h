// Stub of SimpleFOC 2.3.4 src/common/pid.h. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_PID_H
#define MILABOT_STUB_SIMPLEFOC_PID_H

class PIDController {
 public:
  PIDController(float P, float I, float D, float ramp, float limit);
  ~PIDController() = default;

  float operator()(float error);
  void reset();

  float P;            //!< Proportional gain
  float I;            //!< Integral gain
  float D;            //!< Derivative gain
  float output_ramp;  //!< Maximum speed of change of the output value
  float limit;        //!< Maximum output value

 protected:
  float error_prev;
  float output_prev;
  float integral_prev;
  unsigned long timestamp_prev;
};

#endif  // MILABOT_STUB_SIMPLEFOC_PID_H
