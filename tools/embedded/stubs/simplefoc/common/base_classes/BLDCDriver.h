// Stub of SimpleFOC 2.3.4 src/common/base_classes/BLDCDriver.h. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_BLDCDRIVER_H
#define MILABOT_STUB_SIMPLEFOC_BLDCDRIVER_H

#include "Arduino.h"
#include "FOCDriver.h"

class BLDCDriver : public FOCDriver {
 public:
  float dc_a;  //!< currently set duty cycle on phaseA
  float dc_b;  //!< currently set duty cycle on phaseB
  float dc_c;  //!< currently set duty cycle on phaseC

  virtual void setPwm(float Ua, float Ub, float Uc) = 0;
  virtual void setPhaseState(PhaseState sa, PhaseState sb, PhaseState sc) = 0;

  DriverType type() override { return DriverType::BLDC; }
};

#endif  // MILABOT_STUB_SIMPLEFOC_BLDCDRIVER_H
