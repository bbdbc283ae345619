// Stub of Arduino-ESP32 2.0.x libraries/WiFi/src/WiFi.h, WiFiGeneric.h, WiFiSTA.h and
// WiFiType.h: wifi_mode_t (WIFI_STA = WIFI_MODE_STA), wl_status_t, and the station calls the
// master board layer makes, with upstream's signatures and defaults (begin(ssid, passphrase =
// NULL, channel = 0, bssid = NULL, connect = true) with its String and char* overloads (a
// char array argument picks the char* one), disconnect(wifioff = false, eraseap = false),
// static status()). Bodies (core.cpp) are stand-ins. Not upstream code.
#ifndef MILABOT_STUB_ESP32_WIFI_H
#define MILABOT_STUB_ESP32_WIFI_H

#include "Arduino.h"

typedef enum {
  WIFI_MODE_NULL = 0,
  WIFI_MODE_STA,
  WIFI_MODE_AP,
  WIFI_MODE_APSTA,
  WIFI_MODE_MAX
} wifi_mode_t;

#define WIFI_OFF WIFI_MODE_NULL
#define WIFI_STA WIFI_MODE_STA
#define WIFI_AP WIFI_MODE_AP
#define WIFI_AP_STA WIFI_MODE_APSTA

typedef enum {
  WL_NO_SHIELD = 255,
  WL_IDLE_STATUS = 0,
  WL_NO_SSID_AVAIL = 1,
  WL_SCAN_COMPLETED = 2,
  WL_CONNECTED = 3,
  WL_CONNECT_FAILED = 4,
  WL_CONNECTION_LOST = 5,
  WL_DISCONNECTED = 6
} wl_status_t;

class WiFiGenericClass {
 public:
  WiFiGenericClass();
  bool mode(wifi_mode_t);
  static wifi_mode_t getMode();
};

class WiFiSTAClass {
 public:
  wl_status_t begin(const char* ssid, const char* passphrase = NULL, int32_t channel = 0,
                    const uint8_t* bssid = NULL, bool connect = true);
  wl_status_t begin(const String& ssid, const String& passphrase = (const char*)NULL,
                    int32_t channel = 0, const uint8_t* bssid = NULL, bool connect = true);
  wl_status_t begin(char* ssid, char* passphrase = NULL, int32_t channel = 0,
                    const uint8_t* bssid = NULL, bool connect = true);
  wl_status_t begin();
  bool reconnect();
  bool disconnect(bool wifioff = false, bool eraseap = false);
  bool isConnected();
  bool setAutoReconnect(bool autoReconnect);
  bool getAutoReconnect();
  const char* getHostname();
  bool setHostname(const char* hostname);
  static wl_status_t status();
};

class WiFiClass : public WiFiGenericClass, public WiFiSTAClass {};

extern WiFiClass WiFi;

#endif  // MILABOT_STUB_ESP32_WIFI_H
