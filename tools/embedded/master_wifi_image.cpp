// Link-check image of the master core (tools/embedded_check.py, docs/embedded-check.md): the
// wiring of firmware/master_wifi/board/main.cpp without Arduino-ESP32, so that the linker keeps
// exactly what the board's setup(), loop() and WebSocket callback reach. Never run.
//
// Wire, Preferences (NVS), esp_fill_random, WiFi/mDNS, the WebSocket server and the USB serial
// port are replaced by stub classes on volatile registers at stand-in addresses, so every read and
// write is kept, nothing folds away and the stubs add no RAM of their own. Not in the image (the
// check says so): mbedTLS's HMAC-SHA256 (ESP-IDF's; HmacStub below stands in for MbedTlsHmac)
// and the nanopb runtime (nanopb_stub.c). The WebSocket event callback is reached through a
// volatile function pointer, as the server's loop() would call it.
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "bus_manager.h"
#include "config_store.h"
#include "hmac.h"
#include "interpreter.h"
#include "milabot/bus/bus_master.h"
#include "milabot/serial/frame.h"
#include "session.h"

// firmware/master_wifi/board/pins.h
#define MILABOT_FIRMWARE_VERSION 0x0100

namespace {

using namespace milabot;

inline volatile uint32_t& reg32(uintptr_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}
inline volatile uint8_t& reg8(uintptr_t address) {
  return *reinterpret_cast<volatile uint8_t*>(address);
}
const uintptr_t kMicros = 0x60023000;  // stand-in addresses (the real drivers are ESP-IDF's)
const uintptr_t kI2c = 0x60013000;     // status, data, delay
const uintptr_t kNvs = 0x3C000000;     // the configuration blob
const uintptr_t kRng = 0x600260B0;     // RNG_DATA_REG
const uintptr_t kWs = 0x60030000;      // client state, event, data
const uintptr_t kSerial = 0x60043000;  // available, data
const uintptr_t kWifi = 0x60033000;

uint32_t micros() { return reg32(kMicros); }
uint32_t millis() { return micros() / 1000u; }

// ---- Hardware behind the core's interfaces ----------------------------------------------------
class WireI2cPort final : public bus::I2cPort {
 public:
  bool write(uint8_t address, const uint8_t* data, size_t n) override {
    reg8(kI2c + 4) = address;
    for (size_t i = 0; i < n; ++i) reg8(kI2c + 8) = data[i];
    return (reg32(kI2c) & 1u) == 0;  // every byte acknowledged
  }
  size_t read(uint8_t address, uint8_t* data, size_t n) override {
    reg8(kI2c + 4) = static_cast<uint8_t>(address | 0x80);
    size_t i = 0;
    while (i < n && (reg32(kI2c) & 2u)) data[i++] = reg8(kI2c + 8);
    return i;
  }
  void pause_us(uint32_t us) override { reg32(kI2c + 12) = us; }
};

class NvsStorage final : public hal::Storage {
 public:
  bool read(uint32_t offset, uint8_t* data, size_t len) override {
    if (offset + len > master::kConfigRecordSize) return false;
    uint8_t blob[master::kConfigRecordSize];
    if (!load(blob)) return false;
    memcpy(data, blob + offset, len);
    return true;
  }
  bool write(uint32_t offset, const uint8_t* data, size_t len) override {
    if (offset + len > master::kConfigRecordSize) return false;
    uint8_t blob[master::kConfigRecordSize];
    if (!load(blob)) memset(blob, 0xFF, sizeof(blob));
    memcpy(blob + offset, data, len);
    for (size_t i = 0; i < sizeof(blob); ++i) reg8(kNvs + 4 + i) = blob[i];
    return reg8(kNvs) == 1;
  }
  size_t size() const override { return master::kConfigRecordSize; }

 private:
  bool load(uint8_t* blob) {
    if (reg8(kNvs) != 1) return false;  // no such key
    for (size_t i = 0; i < master::kConfigRecordSize; ++i) blob[i] = reg8(kNvs + 4 + i);
    return true;
  }
};

class EspRandom final : public master::Random {
 public:
  void fill(uint8_t* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) out[i] = static_cast<uint8_t>(reg32(kRng));
  }
};

// Stands in for master::MbedTlsHmac (ESP-IDF's mbedTLS is not part of the image).
class HmacStub final : public master::Hmac {
 public:
  bool sha256(const uint8_t* key, size_t key_len, const master::ByteSpan* parts, size_t count,
              uint8_t out[master::kMacSize]) override {
    uint8_t acc = static_cast<uint8_t>(key_len);
    for (size_t i = 0; i < key_len; ++i) acc = static_cast<uint8_t>(acc ^ key[i]);
    for (size_t p = 0; p < count; ++p) {
      for (size_t i = 0; i < parts[p].size; ++i) acc = static_cast<uint8_t>(acc + parts[p].data[i]);
    }
    reg8(kRng + 4) = acc;
    for (size_t i = 0; i < master::kMacSize; ++i) out[i] = reg8(kRng + 4);
    return true;
  }
};

int ws_client = -1;

class WsTransport final : public master::Transport {
 public:
  bool send(const uint8_t* data, size_t n) override {
    if (ws_client < 0) return false;
    for (size_t i = 0; i < n; ++i) reg8(kWs + 8) = data[i];  // ws_server.sendBIN
    return true;
  }
  void close() override {
    if (ws_client >= 0) reg32(kWs + 12) = static_cast<uint32_t>(ws_client);
  }
};

class SerialTransport final : public master::Transport {
 public:
  bool send(const uint8_t* data, size_t n) override {
    const size_t framed = serial::encode_frame(data, n, frame_, sizeof(frame_));
    for (size_t i = 0; i < framed; ++i) reg8(kSerial + 4) = frame_[i];
    return framed > 0;
  }
  void close() override {}

 private:
  uint8_t frame_[serial::kMaxFrame];
};

// ---- The robot (as in board/main.cpp) ---------------------------------------------------------
WireI2cPort i2c;
bus::BusMaster bus_master(i2c);
master::BusManager modules(bus_master, master::BusManagerParams());
NvsStorage nvs;
master::RobotConfig config;
bool configured = false;
master::Interpreter interpreter(modules, master::Geometry(), master::Calibration(),
                                master::InterpreterParams());
HmacStub hmac;
EspRandom rng;
master::SessionHub hub(interpreter);
master::StorageProvisioner provisioner(nvs, config);
master::Session* wifi_session = nullptr;
master::Session* serial_session = nullptr;
WsTransport ws_transport;
SerialTransport serial_transport;
serial::StaticFrameDecoder<serial::kMaxPayload> serial_decoder;
uint32_t last_poll_us = 0;
uint32_t last_wifi_check_ms = 0;
uint32_t provisions_seen = 0;

master::SessionConfig session_config(bool serial_link) {
  master::SessionConfig c;
  c.robot_id = configured ? config.robot_id : "milabot-unprovisioned";
  c.key = configured ? config.key : nullptr;
  c.key_len = configured ? config.key_len : 0;
  c.firmware_version = MILABOT_FIRMWARE_VERSION;
  c.provisioning = serial_link ? &provisioner : nullptr;
  return c;
}

void start_wifi() {
  if (!configured) return;
  reg32(kWifi) = reinterpret_cast<uintptr_t>(config.wifi_ssid);  // WiFi.begin, MDNS.begin
  reg32(kWifi + 4) = reinterpret_cast<uintptr_t>(config.wifi_password);
  reg32(kWifi + 8) = reinterpret_cast<uintptr_t>(config.robot_id);
}

enum WsEvent : uint8_t { kWsConnected = 1, kWsDisconnected = 2, kWsBin = 3, kWsText = 4 };

void on_ws_event(uint8_t num, uint8_t type, uint8_t* payload, size_t length) {
  const uint32_t now = millis();
  switch (type) {
    case kWsConnected:
      if (ws_client >= 0) {
        reg32(kWs + 12) = num;  // ws_server.disconnect(num)
        return;
      }
      ws_client = num;
      wifi_session->connect(ws_transport, now);
      break;
    case kWsDisconnected:
      if (num == ws_client) {
        wifi_session->disconnect();
        ws_client = -1;
      }
      break;
    case kWsBin:
    case kWsText:
      if (num == ws_client) wifi_session->receive(payload, length, now);
      break;
    default:
      break;
  }
  hub.update();
}

bool starts_session(const uint8_t* p, size_t n) { return n >= 2 && p[0] == 0x08 && p[1] == 0x01; }

void poll_serial(uint32_t now) {
  int budget = 512;
  while ((reg32(kSerial) & 1u) && budget-- > 0) {
    const uint8_t c = reg8(kSerial + 4);
    if (serial_decoder.feed(c) != serial::Event::kFrame) continue;
    const uint8_t* payload = serial_decoder.payload();
    const size_t n = serial_decoder.payload_size();
    if (starts_session(payload, n) || serial_session->state() == master::Session::State::kClosed) {
      serial_session->disconnect();
      serial_session->connect(serial_transport, now);
    }
    serial_session->receive(payload, n, now);
    hub.update();
  }
}

void apply_new_config() {
  if (provisioner.provisions() == provisions_seen) return;
  provisions_seen = provisioner.provisions();
  configured = true;
  interpreter.set_calibration(config.calibration);
  wifi_session->set_key(config.key, config.key_len);
  serial_session->set_key(config.key, config.key_len);
  start_wifi();
}

void (*volatile ws_event_callback)(uint8_t, uint8_t, uint8_t*, size_t) = nullptr;

void setup() {
  configured = master::load_config(nvs, &config);
  if (configured) interpreter.set_calibration(config.calibration);
  static master::Session wifi(interpreter, hmac, rng, modules, session_config(false));
  static master::Session usb(interpreter, hmac, rng, modules, session_config(true));
  wifi_session = &wifi;
  serial_session = &usb;
  interpreter.set_events(&hub);
  hub.add(wifi_session);
  hub.add(serial_session);
  modules.scan();
  start_wifi();
  ws_event_callback = on_ws_event;  // ws_server.onEvent
  serial_session->connect(serial_transport, millis());
  last_poll_us = micros();
}

void loop() {
  const uint32_t now_us = micros();
  if (now_us - last_poll_us >= 10000u) {
    last_poll_us += 10000u;
    if (now_us - last_poll_us > 50000u) last_poll_us = now_us;
    const uint32_t now = millis();
    modules.poll(now);
    interpreter.tick(now);
    wifi_session->tick(now);
    serial_session->tick(now);
    hub.update();
  }
  const uint32_t event = reg32(kWs + 4);  // ws_server.loop()
  if (event != 0) {
    // The message in the WebSocket library's buffer (not the core's RAM).
    uint8_t* const payload = reinterpret_cast<uint8_t*>(kWs + 0x100);
    ws_event_callback(static_cast<uint8_t>(event & 0xFF), static_cast<uint8_t>((event >> 8) & 0xFF),
                      payload, event >> 16);
  }
  poll_serial(millis());
  apply_new_config();
  const uint32_t now = millis();
  if (configured && now - last_wifi_check_ms > 5000u) {
    last_wifi_check_ms = now;
    if (reg32(kWifi + 12) == 0) reg32(kWifi + 16) = 1;  // WiFi.reconnect()
  }
}

}  // namespace

int main() {
  setup();
  for (;;) loop();
}
