// Stub of Arduino-ESP32 2.0.x libraries/ESPmDNS/src/ESPmDNS.h (MDNSResponder on ESP-IDF's mdns
// component): begin(hostName), end(), addService(service, proto, port) in its char* and const
// char* overloads (upstream prefixes "_" to service and proto when missing). Bodies (core.cpp)
// are stand-ins. Not upstream code.
#ifndef MILABOT_STUB_ESP32_ESPMDNS_H
#define MILABOT_STUB_ESP32_ESPMDNS_H

#include "Arduino.h"

class MDNSResponder {
 public:
  MDNSResponder();
  ~MDNSResponder();
  bool begin(const char* hostName);
  void end();

  bool addService(char* service, char* proto, uint16_t port);
  bool addService(const char* service, const char* proto, uint16_t port) {
    return addService((char*)service, (char*)proto, port);
  }
};

extern MDNSResponder MDNS;

#endif  // MILABOT_STUB_ESP32_ESPMDNS_H
