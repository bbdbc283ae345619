// Stub of SimpleFOCDrivers 1.0.8 src/drivers/drv8316/drv8316.h: the status classes
// (DRV8316Status and its three bases with their is...() accessors), DRV8316Driver (SPI
// configuration and status) and DRV8316Driver3PWM, with upstream's constructor arguments and
// defaults (cs, currentLimit = false, en = NOT_SET, nFault = NOT_SET; enable is active low).
// Declares the members the board layer uses and a few configuration setters. Bodies
// (drivers.cpp) are stand-ins on the SPI stub. Not upstream code.
#ifndef MILABOT_STUB_DRV8316_H
#define MILABOT_STUB_DRV8316_H

#include "Arduino.h"
#include <SPI.h>
#include <drivers/BLDCDriver3PWM.h>

#include "./drv8316_registers.h"

enum DRV8316_PWMMode {
  PWM6_Mode = 0b00,
  PWM6_CurrentLimit_Mode = 0b01,
  PWM3_Mode = 0b10,
  PWM3_CurrentLimit_Mode = 0b11
};

enum DRV8316_Slew { Slew_25Vus = 0b00, Slew_50Vus = 0b01, Slew_150Vus = 0b10, Slew_200Vus = 0b11 };

class DRV8316ICStatus {
 public:
  DRV8316ICStatus(IC_Status status) : status(status){};
  ~DRV8316ICStatus(){};

  bool isFault() { return status.FAULT == 0b1; };
  bool isOverTemperature() { return status.OT == 0b1; };
  bool isOverCurrent() { return status.OCP == 0b1; };
  bool isOverVoltage() { return status.OVP == 0b1; };
  bool isSPIError() { return status.SPI_FLT == 0b1; };
  bool isBuckError() { return status.BK_FLT == 0b1; };
  bool isPowerOnReset() { return status.NPOR == 0b1; };

  IC_Status status;
};

class DRV8316Status1 {
 public:
  DRV8316Status1(Status__1 status1) : status1(status1){};
  ~DRV8316Status1(){};

  bool isOverCurrent_Ah() { return status1.OCP_HA == 0b1; };
  bool isOverCurrent_Al() { return status1.OCP_LA == 0b1; };
  bool isOverCurrent_Bh() { return status1.OCP_HB == 0b1; };
  bool isOverCurrent_Bl() { return status1.OCP_LB == 0b1; };
  bool isOverCurrent_Ch() { return status1.OCP_HC == 0b1; };
  bool isOverCurrent_Cl() { return status1.OCP_LC == 0b1; };
  bool isOverTemperatureShutdown() { return status1.OTS == 0b1; };
  bool isOverTemperatureWarning() { return status1.OTW == 0b1; };

  Status__1 status1;
};

class DRV8316Status2 {
 public:
  DRV8316Status2(Status__2 status2) : status2(status2){};
  ~DRV8316Status2(){};

  bool isOneTimeProgrammingError() { return status2.OTP_ERR == 0b1; };
  bool isBuckOverCurrent() { return status2.BUCK_OCP == 0b1; };
  bool isBuckUnderVoltage() { return status2.BUCK_UV == 0b1; };
  bool isChargePumpUnderVoltage() { return status2.VCP_UV == 0b1; };
  bool isSPIParityError() { return status2.SPI_PARITY == 0b1; };
  bool isSPIClockFramingError() { return status2.SPI_SCLK_FLT == 0b1; };
  bool isSPIAddressError() { return status2.SPI_ADDR_FLT == 0b1; };

  Status__2 status2;
};

class DRV8316Status : public DRV8316ICStatus, public DRV8316Status1, public DRV8316Status2 {
 public:
  DRV8316Status(IC_Status status, Status__1 status1, Status__2 status2)
      : DRV8316ICStatus(status), DRV8316Status1(status1), DRV8316Status2(status2){};
  ~DRV8316Status(){};
};

class DRV8316Driver {
 public:
  DRV8316Driver(int cs, bool currentLimit = false, int nFault = NOT_SET)
      : currentLimit(currentLimit), cs(cs), nFault(nFault), spi(&SPI),
        settings(1000000, MSBFIRST, SPI_MODE1){};
  virtual ~DRV8316Driver(){};

  virtual void init(SPIClass* _spi = &SPI);

  void clearFault();
  DRV8316Status getStatus();

  bool isRegistersLocked();
  void setRegistersLocked(bool lock);
  DRV8316_PWMMode getPWMMode();
  void setPWMMode(DRV8316_PWMMode pwmMode);
  DRV8316_Slew getSlew();
  void setSlew(DRV8316_Slew slewRate);

 private:
  uint16_t readSPI(uint8_t addr);
  uint16_t writeSPI(uint8_t addr, uint8_t data);
  bool getParity(uint16_t data);

  bool currentLimit;
  int cs;
  int nFault;
  SPIClass* spi;
  SPISettings settings;
};

class DRV8316Driver3PWM : public DRV8316Driver, public BLDCDriver3PWM {
 public:
  DRV8316Driver3PWM(int phA, int phB, int phC, int cs, bool currentLimit = false,
                    int en = NOT_SET, int nFault = NOT_SET)
      : DRV8316Driver(cs, currentLimit, nFault), BLDCDriver3PWM(phA, phB, phC, en) {
    enable_active_high = false;
  };
  virtual ~DRV8316Driver3PWM(){};

  virtual void init(SPIClass* _spi = &SPI) override;
};

#endif  // MILABOT_STUB_DRV8316_H
