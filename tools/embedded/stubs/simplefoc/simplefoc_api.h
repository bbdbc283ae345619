// Stub of SimpleFOC 2.3.4 (simplefoc/Arduino-FOC, library "Simple FOC" as pinned in
// platformio.ini): src/SimpleFOC.h, which includes every motor, driver and sensor class. This
// stub declares the ones the joint board layer and SimpleFOCDrivers 1.0.8 use (BLDCMotor,
// BLDCDriver3PWM, Sensor, FOCMotor and their enums, PIDController, LowPassFilter, the
// foc_utils macros NOT_SET and _constrain), written from the upstream headers at that version:
// same names, member types, enum values and default arguments. Bodies (simplefoc.cpp) are
// stand-ins. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_H
#define MILABOT_STUB_SIMPLEFOC_H

#include "bldc_motor.h"
#include "common/base_classes/Sensor.h"
#include "common/foc_utils.h"
#include "common/lowpass_filter.h"
#include "common/pid.h"
#include "drivers/BLDCDriver3PWM.h"

#endif  // MILABOT_STUB_SIMPLEFOC_H
