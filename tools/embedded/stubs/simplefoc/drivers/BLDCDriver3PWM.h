// Stub of SimpleFOC 2.3.4 src/drivers/BLDCDriver3PWM.h. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_BLDCDRIVER3PWM_H
#define MILABOT_STUB_SIMPLEFOC_BLDCDRIVER3PWM_H

#include "../common/base_classes/BLDCDriver.h"
#include "../common/defaults.h"
#include "../common/foc_utils.h"

class BLDCDriver3PWM : public BLDCDriver {
 public:
  BLDCDriver3PWM(int phA, int phB, int phC, int en1 = NOT_SET, int en2 = NOT_SET,
                 int en3 = NOT_SET);

  int init() override;
  void disable() override;
  void enable() override;

  int pwmA;         //!< phase A pwm pin number
  int pwmB;         //!< phase B pwm pin number
  int pwmC;         //!< phase C pwm pin number
  int enableA_pin;  //!< enable pin number
  int enableB_pin;  //!< enable pin number
  int enableC_pin;  //!< enable pin number

  void setPwm(float Ua, float Ub, float Uc) override;
  void setPhaseState(PhaseState sa, PhaseState sb, PhaseState sc) override;
};

#endif  // MILABOT_STUB_SIMPLEFOC_BLDCDRIVER3PWM_H
