// Stand-in bodies of the SimpleFOCDrivers stub: the AS5047 and DRV8316 talk over the SPI stub
// (chip select by digitalWrite, 16-bit frames), so what the board layer reads passes through
// SPIClass::transfer16 as the real drivers' reads do. Not upstream code: no frame parity or
// register decoding beyond what the types need.
#include "drivers/drv8316/drv8316.h"
#include "encoders/as5047/AS5047.h"
#include "encoders/as5047/MagneticSensorAS5047.h"

AS5047::AS5047(SPISettings settings_, int nCS_) : spi(&SPI), settings(settings_), nCS(nCS_) {}
AS5047::~AS5047() {}
void AS5047::init(SPIClass* _spi) {
  spi = _spi;
  if (nCS >= 0) {
    pinMode(static_cast<uint32_t>(nCS), OUTPUT);
    digitalWrite(static_cast<uint32_t>(nCS), HIGH);
  }
}
uint16_t AS5047::calcParity(uint16_t data) {
  uint16_t p = 0;
  for (int i = 0; i < 15; ++i) p = static_cast<uint16_t>(p ^ ((data >> i) & 1u));
  return static_cast<uint16_t>(data | (p << 15));
}
uint16_t AS5047::spi_transfer16(uint16_t outdata) {
  if (nCS >= 0) digitalWrite(static_cast<uint32_t>(nCS), LOW);
  spi->beginTransaction(settings);
  const uint16_t result = spi->transfer16(outdata);
  spi->endTransaction();
  if (nCS >= 0) digitalWrite(static_cast<uint32_t>(nCS), HIGH);
  errorflag = (result & AS5047_ERRFLG) != 0;
  return static_cast<uint16_t>(result & AS5047_RESULT_MASK);
}
uint16_t AS5047::nop() { return spi_transfer16(calcParity(0x0000 | AS5047_RW)); }
float AS5047::getCurrentAngle() {
  return static_cast<float>(readCorrectedAngle()) / static_cast<float>(AS5047_CPR) * _2PI;
}
float AS5047::getFastAngle() { return getCurrentAngle(); }
uint16_t AS5047::readRawAngle() {
  spi_transfer16(calcParity(AS5047_ANGLEUNC_REG | AS5047_RW));
  return nop();
}
uint16_t AS5047::readCorrectedAngle() {
  spi_transfer16(calcParity(AS5047_ANGLECOM_REG | AS5047_RW));
  return nop();
}
uint16_t AS5047::readMagnitude() {
  spi_transfer16(calcParity(AS5047_MAGNITUDE_REG | AS5047_RW));
  return nop();
}
bool AS5047::isErrorFlag() { return errorflag; }
AS5047Error AS5047::clearErrorFlag() {
  spi_transfer16(calcParity(AS5047_ERROR_REG | AS5047_RW));
  const uint16_t bits = nop();
  AS5047Error err;
  err.framingError = (bits & 1u) != 0;
  err.commandInvalid = (bits & 2u) != 0;
  err.parityError = (bits & 4u) != 0;
  return err;
}
AS5047Diagnostics AS5047::readDiagnostics() {
  spi_transfer16(calcParity(AS5047_DIAGNOSTICS_REG | AS5047_RW));
  AS5047Diagnostics d;
  d.reg = nop();
  return d;
}

MagneticSensorAS5047::MagneticSensorAS5047(int nCS, bool fastMode_, SPISettings settings)
    : Sensor(), AS5047(settings, nCS), fastMode(fastMode_) {}
MagneticSensorAS5047::~MagneticSensorAS5047() {}
float MagneticSensorAS5047::getSensorAngle() {
  const uint16_t raw = fastMode ? readCorrectedAngle() : readRawAngle();
  return static_cast<float>(raw) / static_cast<float>(AS5047_CPR) * _2PI;
}
void MagneticSensorAS5047::init(SPIClass* _spi) {
  AS5047::init(_spi);
  Sensor::init();
}

// ---- DRV8316 ---------------------------------------------------------------------------------
bool DRV8316Driver::getParity(uint16_t data) {
  bool p = false;
  for (int i = 0; i < 16; ++i) p = p != (((data >> i) & 1u) != 0);
  return p;
}
namespace {
// One 16-bit DRV8316 SPI frame (R/W bit 15, address bits 14..9, parity bit 8, data 7..0).
uint16_t drv8316_frame(SPIClass* spi, const SPISettings& settings, int cs, uint16_t frame) {
  digitalWrite(static_cast<uint32_t>(cs), LOW);
  spi->beginTransaction(settings);
  const uint16_t result = spi->transfer16(frame);
  spi->endTransaction();
  digitalWrite(static_cast<uint32_t>(cs), HIGH);
  return result;
}
}  // namespace

uint16_t DRV8316Driver::readSPI(uint8_t addr) {
  uint16_t frame = static_cast<uint16_t>(0x8000u | ((addr & 0x3Fu) << 9));
  if (getParity(frame)) frame = static_cast<uint16_t>(frame | 0x0100u);
  return drv8316_frame(spi, settings, cs, frame);
}
uint16_t DRV8316Driver::writeSPI(uint8_t addr, uint8_t data) {
  uint16_t frame = static_cast<uint16_t>(((addr & 0x3Fu) << 9) | data);
  if (getParity(frame)) frame = static_cast<uint16_t>(frame | 0x0100u);
  return drv8316_frame(spi, settings, cs, frame);
}
void DRV8316Driver::init(SPIClass* _spi) {
  spi = _spi;
  pinMode(static_cast<uint32_t>(cs), OUTPUT);
  digitalWrite(static_cast<uint32_t>(cs), HIGH);
  if (nFault != static_cast<int>(NOT_SET)) pinMode(static_cast<uint32_t>(nFault), INPUT_PULLUP);
  setRegistersLocked(false);
  setPWMMode(currentLimit ? PWM3_CurrentLimit_Mode : PWM3_Mode);
}
void DRV8316Driver::clearFault() {
  writeSPI(CTRL2_REG, static_cast<uint8_t>(readSPI(CTRL2_REG) | 0x01u));
}
DRV8316Status DRV8316Driver::getStatus() {
  IC_Status ic;
  Status__1 s1;
  Status__2 s2;
  ic.reg = static_cast<uint8_t>(readSPI(IC_STATUS_REG) & 0xFFu);
  s1.reg = static_cast<uint8_t>(readSPI(STATUS1_REG) & 0xFFu);
  s2.reg = static_cast<uint8_t>(readSPI(STATUS2_REG) & 0xFFu);
  return DRV8316Status(ic, s1, s2);
}
bool DRV8316Driver::isRegistersLocked() { return (readSPI(CTRL1_REG) & 0x7u) == 0x6u; }
void DRV8316Driver::setRegistersLocked(bool lock) { writeSPI(CTRL1_REG, lock ? 0x6 : 0x3); }
DRV8316_PWMMode DRV8316Driver::getPWMMode() {
  return static_cast<DRV8316_PWMMode>((readSPI(CTRL2_REG) >> 1) & 0x3u);
}
void DRV8316Driver::setPWMMode(DRV8316_PWMMode pwmMode) {
  const uint16_t old = readSPI(CTRL2_REG);
  writeSPI(CTRL2_REG, static_cast<uint8_t>((old & ~0x6u) | (static_cast<unsigned>(pwmMode) << 1)));
}
DRV8316_Slew DRV8316Driver::getSlew() {
  return static_cast<DRV8316_Slew>((readSPI(CTRL2_REG) >> 3) & 0x3u);
}
void DRV8316Driver::setSlew(DRV8316_Slew slewRate) {
  const uint16_t old = readSPI(CTRL2_REG);
  writeSPI(CTRL2_REG, static_cast<uint8_t>((old & ~0x18u) | (static_cast<unsigned>(slewRate) << 3)));
}

void DRV8316Driver3PWM::init(SPIClass* _spi) {
  DRV8316Driver::init(_spi);
  delayMicroseconds(1);
  BLDCDriver3PWM::init();
}
