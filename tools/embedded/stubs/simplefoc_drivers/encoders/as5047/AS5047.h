// Stub of SimpleFOCDrivers 1.0.8 src/encoders/as5047/AS5047.h: the register unions
// (AS5047Diagnostics, AS5047Error), the SPI settings (8 MHz, mode 1) and the AS5047 class with
// the reads the board layer uses. Bodies (drivers.cpp) are stand-ins. Not upstream code.
#ifndef MILABOT_STUB_AS5047_H
#define MILABOT_STUB_AS5047_H

#include "Arduino.h"
#include "SPI.h"

union AS5047Diagnostics {
  struct {
    uint16_t agc : 8;
    uint16_t lf : 1;
    uint16_t cof : 1;
    uint16_t magh : 1;
    uint16_t magl : 1;
    uint16_t unused : 4;
  };
  uint16_t reg;
};

struct AS5047Error {
  bool framingError;
  bool commandInvalid;
  bool parityError;
};

#define AS5047_CPR 16384
#define AS5047_ANGLECOM_REG 0x3FFF
#define AS5047_ANGLEUNC_REG 0x3FFE
#define AS5047_MAGNITUDE_REG 0x3FFD
#define AS5047_DIAGNOSTICS_REG 0x3FFC
#define AS5047_ERROR_REG 0x0001
#define AS5047_PARITY 0x8000
#define AS5047_RW 0x4000
#define AS5047_ERRFLG 0x4000
#define AS5047_RESULT_MASK 0x3FFF
#define AS5047_BITORDER MSBFIRST

static SPISettings AS5047SPISettings(8000000, AS5047_BITORDER, SPI_MODE1);

class AS5047 {
 public:
  AS5047(SPISettings settings = AS5047SPISettings, int nCS = -1);
  virtual ~AS5047();

  virtual void init(SPIClass* _spi = &SPI);

  float getCurrentAngle();
  float getFastAngle();

  uint16_t readRawAngle();        // 14bit angle value
  uint16_t readCorrectedAngle();  // 14bit corrected angle value
  uint16_t readMagnitude();       // 14bit magnitude value

  bool isErrorFlag();
  AS5047Error clearErrorFlag();

  AS5047Diagnostics readDiagnostics();

  uint16_t calcParity(uint16_t data);

 private:
  uint16_t nop();
  uint16_t spi_transfer16(uint16_t outdata);
  SPIClass* spi;
  SPISettings settings;
  bool errorflag = false;
  int nCS = -1;
};

#endif  // MILABOT_STUB_AS5047_H
