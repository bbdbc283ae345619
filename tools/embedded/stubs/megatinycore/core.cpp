// Stand-in bodies of the megaTinyCore stub (Arduino.h, Wire.h, Servo.h, EEPROM.h) and the
// core's main(): setup() once, then loop() forever with the TWI target interrupt's work, as
// cores/megatinycore/main.cpp and the TWI0_TWIS vector do. Volatile registers at the
// ATtiny1624's peripheral addresses (PORTA, ADC0, TCB0/1, TWI0, NVMCTRL) stand in for the
// hardware. No multiplication or division here: what libgcc pulls in is charged to the core, so
// the stand-ins must not pull any of it. Not upstream code.
#include <Arduino.h>
extern "C" void eeprom_write_byte(uint8_t* address, uint8_t value);  // EEPROM.h
#include <Servo.h>
#include <Wire.h>

#include "../standin.h"

using standin::reg16;
using standin::reg32;
using standin::reg8;

namespace {
const uintptr_t kPort = 0x0400;    // PORTA
const uintptr_t kAdc = 0x0600;     // ADC0
const uintptr_t kTcb0 = 0x0A80;    // TCB0 (Servo)
const uintptr_t kTcb1 = 0x0A90;    // TCB1 (millis/micros)
const uintptr_t kTwi = 0x0810;     // TWI0
const uintptr_t kNvm = 0x1000;     // NVMCTRL
}  // namespace

extern "C" {
void pinMode(uint8_t pin, uint8_t mode) { reg8(kPort + 0x10 + (pin & 7u)) = mode; }
void digitalWrite(uint8_t pin, uint8_t val) {
  reg8(kPort + (val ? 0x05u : 0x06u)) = static_cast<uint8_t>(1u << (pin & 7u));
}
int8_t digitalRead(uint8_t pin) { return (reg8(kPort + 0x08) >> (pin & 7u)) & 1u ? HIGH : LOW; }
int analogRead(uint8_t pin) {
  reg8(kAdc + 0x0C) = pin;
  reg8(kAdc + 0x0A) = 1;  // COMMAND: start
  return static_cast<int>(reg16(kAdc + 0x10) & 0x0FFFu);
}
bool analogReadResolution(uint8_t res) {
  reg8(kAdc + 0x08) = res;
  return res == 8 || res == 10 || res == 12;
}
unsigned long millis(void) { return reg32(kTcb1 + 0x0C); }
unsigned long micros(void) { return reg32(kTcb1 + 0x08); }
void delay(unsigned long ms) {
  const unsigned long start = millis();
  while (millis() - start < ms) {
  }
}
void delayMicroseconds(unsigned int us) {
  while (us-- > 0) reg8(kTcb1 + 0x0E) = 0;
}
void init(void) { reg8(kTcb1) = 1; }

void eeprom_write_byte(uint8_t* address, uint8_t value) {
  *reinterpret_cast<volatile uint8_t*>(address) = value;  // into the page buffer
  reg8(kNvm) = 0x03;                                       // CTRLA: erase and write page
  while (reg8(kNvm + 0x02) & 0x02u) {                      // STATUS.EEBUSY
  }
}
}  // extern "C"

// ---- Wire -------------------------------------------------------------------------------------
TwoWire Wire(kTwi);

bool TwoWire::pins(uint8_t sda_pin, uint8_t scl_pin) { return sda_pin != scl_pin; }
bool TwoWire::swap(uint8_t state) { return state == 0; }
uint8_t TwoWire::setClock(uint32_t hz) {
  reg32(module_ + 0x10) = hz;  // MBAUD from F_CPU and hz upstream
  return 0;
}
void TwoWire::begin() { reg8(module_ + 0x03) = 1; }
void TwoWire::begin(uint8_t address, bool receive_broadcast, uint8_t second_address) {
  reg8(module_ + 0x0C) = static_cast<uint8_t>((address << 1) | (receive_broadcast ? 1 : 0));
  reg8(module_ + 0x0D) = second_address;
  reg8(module_ + 0x09) = 0x01;  // SCTRLA: enable
}
void TwoWire::end() { reg8(module_ + 0x03) = 0; }
void TwoWire::beginTransmission(uint8_t address) { reg8(module_ + 0x07) = address; }
uint8_t TwoWire::endTransmission(bool stop) {
  reg8(module_ + 0x04) = stop ? 3 : 0;
  return reg8(module_ + 0x05);
}
uint8_t TwoWire::requestFrom(uint8_t address, uint8_t quantity, uint8_t sendStop) {
  reg8(module_ + 0x07) = static_cast<uint8_t>((address << 1) | 1);
  reg8(module_ + 0x04) = sendStop;
  return quantity;
}
size_t TwoWire::write(uint8_t data) {
  reg8(module_ + 0x0E) = data;
  return 1;
}
size_t TwoWire::write(const uint8_t* data, size_t quantity) {
  standin::put(module_ + 0x0E, data, quantity);
  return quantity;
}
int TwoWire::available(void) { return reg8(module_ + 0x0B) & 0x3Fu; }
int TwoWire::read(void) { return available() ? reg8(module_ + 0x0E) : -1; }
int TwoWire::peek(void) { return available() ? reg8(module_ + 0x0F) : -1; }
void TwoWire::flush(void) {}
void TwoWire::onReceive(void (*function)(int)) { user_onReceive = function; }
void TwoWire::onRequest(void (*function)(void)) { user_onRequest = function; }
void TwoWire::onSlaveIRQ(uintptr_t module) {
  const uint8_t status = reg8(module + 0x0B);  // SSTATUS
  if ((status & 0x40u) && Wire.user_onReceive) Wire.user_onReceive(Wire.available());  // stop
  if ((status & 0x82u) == 0x82u && Wire.user_onRequest) Wire.user_onRequest();  // address, read
}

// ---- Servo ------------------------------------------------------------------------------------
namespace {
uint8_t servo_count = 0;
}

Servo::Servo() : servoIndex(servo_count < MAX_SERVOS ? servo_count++ : INVALID_SERVO), min(0),
                 max(0) {}
uint8_t Servo::attach(byte pin) { return attach(pin, MIN_PULSE_WIDTH, MAX_PULSE_WIDTH); }
uint8_t Servo::attach(byte pin, int min_us, int max_us) {
  if (servoIndex >= MAX_SERVOS) return 0;
  pinMode(pin, OUTPUT);
  min = static_cast<int8_t>((MIN_PULSE_WIDTH - min_us) / 4);
  max = static_cast<int8_t>((MAX_PULSE_WIDTH - max_us) / 4);
  reg8(kTcb0 + 0x05) = 0x01;                           // INTCTRL: capture interrupt
  reg8(kTcb0 + 0x10 + servoIndex) = static_cast<uint8_t>(pin | 0x80u);  // channel active
  return servoIndex;
}
void Servo::detach() { reg8(kTcb0 + 0x10 + servoIndex) = 0; }
void Servo::write(unsigned int value) { writeMicroseconds(value); }
void Servo::writeMicroseconds(unsigned int value) {
  if (servoIndex >= MAX_SERVOS) return;
  const unsigned int lo = static_cast<unsigned int>(MIN_PULSE_WIDTH - min * 4);
  const unsigned int hi = static_cast<unsigned int>(MAX_PULSE_WIDTH - max * 4);
  if (value < lo) value = lo;
  if (value > hi) value = hi;
  reg16(kTcb0 + 0x20 + 2u * servoIndex) = static_cast<uint16_t>(value);  // the pulse
}
int Servo::read() { return static_cast<int>(readMicroseconds()); }
unsigned int Servo::readMicroseconds() {
  return servoIndex < MAX_SERVOS ? reg16(kTcb0 + 0x20 + 2u * servoIndex) : 0u;
}
bool Servo::attached() {
  return servoIndex < MAX_SERVOS && (reg8(kTcb0 + 0x10 + servoIndex) & 0x80u) != 0;
}

// ---- cores/megatinycore/main.cpp --------------------------------------------------------------
int main(void) {
  init();
  setup();
  for (;;) {
    loop();
    if (reg8(kTwi + 0x0B) & 0xC2u) TwoWire::onSlaveIRQ(kTwi);  // TWI0_TWIS_vect pending
  }
}
