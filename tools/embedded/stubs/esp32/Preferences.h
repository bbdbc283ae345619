// Stub of Arduino-ESP32 2.0.x libraries/Preferences/src/Preferences.h (NVS key/value storage):
// begin(name, readOnly = false, partition_label = NULL), end(), and the byte-blob accessors with
// upstream's types. Bodies (core.cpp) are stand-ins. Not upstream code.
#ifndef MILABOT_STUB_ESP32_PREFERENCES_H
#define MILABOT_STUB_ESP32_PREFERENCES_H

#include "Arduino.h"

typedef enum { PT_I8, PT_U8, PT_I16, PT_U16, PT_I32, PT_U32, PT_I64, PT_U64, PT_STR, PT_BLOB,
               PT_INVALID } PreferenceType;

class Preferences {
 protected:
  uint32_t _handle;
  bool _started;
  bool _readOnly;

 public:
  Preferences();
  ~Preferences();

  bool begin(const char* name, bool readOnly = false, const char* partition_label = NULL);
  void end();

  bool clear();
  bool remove(const char* key);
  bool isKey(const char* key);
  size_t putBytes(const char* key, const void* value, size_t len);
  size_t getBytesLength(const char* key);
  size_t getBytes(const char* key, void* buf, size_t maxLen);
  size_t freeEntries();
};

#endif  // MILABOT_STUB_ESP32_PREFERENCES_H
