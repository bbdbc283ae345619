// ESP32-C3 Wi-Fi bus master (Arduino-ESP32): the portable core (../core) on Wire, WiFi, ESPmDNS,
// links2004/WebSockets, Preferences (NVS) and the USB serial port. Build: pio run -e master_wifi.
//
// Boot: load the configuration record from NVS (Wi-Fi credentials, pre-shared key, calibration;
// written only by USB-serial provisioning), start the I2C master at 400 kHz and scan the bus,
// join Wi-Fi as a station (auto-reconnect), announce ROBOT_ID.local over mDNS, serve WebSocket
// clients on port 81 (one at a time). Loop: every 10 ms poll every module, then tick the
// interpreter; sessions stream telemetry; WebSocket and serial bytes are fed to the sessions.
// Without a configuration the robot still scans and answers on USB serial (to be provisioned),
// and refuses every authentication.
#include <Arduino.h>
#include <ESPmDNS.h>
#include <Preferences.h>
#include <WebSocketsServer.h>
#include <WiFi.h>
#include <Wire.h>
#include <esp_random.h>
#include <string.h>

#include "../core/bus_manager.h"
#include "../core/config_store.h"
#include "../core/hmac.h"
#include "../core/interpreter.h"
#include "../core/session.h"
#include "milabot/bus/bus_master.h"
#include "milabot/serial/frame.h"
#include "pins.h"

namespace {

using namespace milabot;

// ---- Hardware behind the core's interfaces ------------------------------------------------------
class WireI2cPort final : public bus::I2cPort {
 public:
  bool write(uint8_t address, const uint8_t* data, size_t n) override {
    Wire.beginTransmission(address);
    if (Wire.write(data, n) != n) {
      Wire.endTransmission(true);
      return false;
    }
    return Wire.endTransmission(true) == 0;  // 0: every byte acknowledged
  }
  size_t read(uint8_t address, uint8_t* data, size_t n) override {
    const size_t got = Wire.requestFrom(address, n, true);
    size_t i = 0;
    while (i < got && Wire.available()) data[i++] = static_cast<uint8_t>(Wire.read());
    return i;
  }
  void pause_us(uint32_t us) override { delayMicroseconds(us); }
};

// The configuration record as one NVS blob (namespace "milabot", key "config").
class NvsStorage final : public hal::Storage {
 public:
  bool read(uint32_t offset, uint8_t* data, size_t len) override {
    if (!fits(offset, len)) return false;
    uint8_t blob[master::kConfigRecordSize];
    if (!load(blob)) return false;
    memcpy(data, blob + offset, len);
    return true;
  }
  bool write(uint32_t offset, const uint8_t* data, size_t len) override {
    if (!fits(offset, len)) return false;
    uint8_t blob[master::kConfigRecordSize];
    if (!load(blob)) memset(blob, 0xFF, sizeof(blob));
    memcpy(blob + offset, data, len);
    Preferences prefs;
    if (!prefs.begin("milabot", false)) return false;
    const size_t put = prefs.putBytes("config", blob, sizeof(blob));
    prefs.end();
    return put == sizeof(blob);
  }
  size_t size() const override { return master::kConfigRecordSize; }

 private:
  // offset + len could wrap in 32 bits and pass a plain sum check: compare without adding.
  static bool fits(uint32_t offset, size_t len) {
    return offset <= master::kConfigRecordSize && len <= master::kConfigRecordSize - offset;
  }
  bool load(uint8_t* blob) {
    Preferences prefs;
    if (!prefs.begin("milabot", true)) return false;
    const size_t got = prefs.getBytes("config", blob, master::kConfigRecordSize);
    prefs.end();
    return got == master::kConfigRecordSize;
  }
};

class EspRandom final : public master::Random {
 public:
  void fill(uint8_t* out, size_t n) override { esp_fill_random(out, n); }  // RF-seeded TRNG
};

WebSocketsServer ws_server(MILABOT_WS_PORT);
int ws_client = -1;

class WsTransport final : public master::Transport {
 public:
  bool send(const uint8_t* data, size_t n) override {
    return ws_client >= 0 && ws_server.sendBIN(static_cast<uint8_t>(ws_client), data, n);
  }
  void close() override {
    if (ws_client >= 0) ws_server.disconnect(static_cast<uint8_t>(ws_client));
  }
};

class SerialTransport final : public master::Transport {
 public:
  bool send(const uint8_t* data, size_t n) override {
    const size_t framed = serial::encode_frame(data, n, frame_, sizeof(frame_));
    return framed > 0 && Serial.write(frame_, framed) == framed;
  }
  void close() override {}  // a cable is not hung up; the session just challenges again

 private:
  uint8_t frame_[serial::kMaxFrame];
};

// ---- The robot ---------------------------------------------------------------------------------
WireI2cPort i2c;
bus::BusMaster bus_master(i2c);
master::BusManager modules(bus_master, master::BusManagerParams());
NvsStorage nvs;
master::RobotConfig config;
bool configured = false;
master::Interpreter interpreter(modules, master::Geometry(), master::Calibration(),
                                master::InterpreterParams());
master::MbedTlsHmac hmac;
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
bool ws_started = false;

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
  // Arduino-ESP32 2.0.x applies the hostname when the mode changes to STA: set it first.
  WiFi.setHostname(config.robot_id);
  WiFi.mode(WIFI_STA);
  WiFi.setAutoReconnect(true);
  WiFi.begin(config.wifi_ssid, config.wifi_password);
  MDNS.end();
  if (MDNS.begin(config.robot_id)) MDNS.addService("milabot", "tcp", MILABOT_WS_PORT);
  // The server's socket needs the TCP/IP stack, which WiFi.mode() starts: listening before it
  // (an unprovisioned robot) would assert in lwIP at boot. Once, on the first start.
  if (!ws_started) {
    ws_server.begin();
    ws_started = true;
  }
}

void on_ws_event(uint8_t num, WStype_t type, uint8_t* payload, size_t length) {
  const uint32_t now = millis();
  switch (type) {
    case WStype_CONNECTED:
      if (ws_client >= 0) {  // one host at a time
        ws_server.disconnect(num);
        return;
      }
      ws_client = num;
      wifi_session->connect(ws_transport, now);
      break;
    case WStype_DISCONNECTED:
      if (num == ws_client) {
        wifi_session->disconnect();
        ws_client = -1;
      }
      break;
    case WStype_BIN:
      if (num == ws_client) wifi_session->receive(payload, length, now);
      break;
    case WStype_TEXT:
      if (num == ws_client) wifi_session->receive(payload, length, now);  // answered MALFORMED
      break;
    default:
      break;
  }
  hub.update();
}

// A frame whose Envelope starts with seq = 1 (field 1, varint 1) opens a new serial session:
// the host (re)opened the port. Over USB this is safe; over Wi-Fi a new session needs a new
// WebSocket connection.
bool starts_session(const uint8_t* p, size_t n) { return n >= 2 && p[0] == 0x08 && p[1] == 0x01; }

void poll_serial(uint32_t now) {
  int budget = 512;
  while (Serial.available() > 0 && budget-- > 0) {
    const int c = Serial.read();
    if (c < 0) break;
    if (serial_decoder.feed(static_cast<uint8_t>(c)) != serial::Event::kFrame) continue;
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
  // Wi-Fi off, then on again in start_wifi(): Arduino-ESP32 2.0.x applies a hostname only when
  // the mode changes to STA (arduino-esp32 #7227), so a new ROBOT_ID needs the restart.
  WiFi.disconnect(true);
  start_wifi();
}

}  // namespace

void setup() {
  Serial.begin(115200);
  configured = master::load_config(nvs, &config);
  if (configured) interpreter.set_calibration(config.calibration);
  static master::Session wifi(interpreter, hmac, rng, modules, session_config(false));
  static master::Session usb(interpreter, hmac, rng, modules, session_config(true));
  wifi_session = &wifi;
  serial_session = &usb;
  interpreter.set_events(&hub);
  hub.add(wifi_session);
  hub.add(serial_session);

  Wire.begin(MILABOT_I2C_SDA, MILABOT_I2C_SCL, MILABOT_I2C_HZ);
  Wire.setTimeOut(5);  // ms: a stuck bus fails the transfer instead of hanging the loop
  modules.scan();

  ws_server.onEvent(on_ws_event);
  start_wifi();  // and the WebSocket server, once Wi-Fi runs
  serial_session->connect(serial_transport, millis());
  last_poll_us = micros();
}

void loop() {
  const uint32_t now_us = micros();
  if (now_us - last_poll_us >= 10000u) {  // 100 Hz bus cycle and interpreter tick
    last_poll_us += 10000u;
    if (now_us - last_poll_us > 50000u) last_poll_us = now_us;  // fell behind: do not burst
    const uint32_t now = millis();
    modules.poll(now);
    interpreter.tick(now);
    wifi_session->tick(now);
    serial_session->tick(now);
    hub.update();
  }
  if (ws_started) ws_server.loop();
  poll_serial(millis());
  apply_new_config();
  const uint32_t now = millis();
  if (configured && now - last_wifi_check_ms > 5000u) {
    last_wifi_check_ms = now;
    if (WiFi.status() != WL_CONNECTED) WiFi.reconnect();
  }
}
