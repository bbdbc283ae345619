// Stub of SimpleFOCDrivers 1.0.8 src/encoders/as5047/MagneticSensorAS5047.h: the SimpleFOC
// Sensor on an AS5047 (getSensorAngle() from readRawAngle()). Not upstream code.
#ifndef MILABOT_STUB_MAGNETICSENSORAS5047_H
#define MILABOT_STUB_MAGNETICSENSORAS5047_H

#include "common/base_classes/Sensor.h"
#include "./AS5047.h"

class MagneticSensorAS5047 : public Sensor, public AS5047 {
 public:
  MagneticSensorAS5047(int nCS = -1, bool fastMode = false,
                       SPISettings settings = AS5047SPISettings);
  virtual ~MagneticSensorAS5047();

  virtual float getSensorAngle() override;

  virtual void init(SPIClass* _spi = &SPI);

 private:
  bool fastMode = false;
};

#endif  // MILABOT_STUB_MAGNETICSENSORAS5047_H
