// Stub of links2004/WebSockets 2.6.1 (Links2004/arduinoWebSockets) src/WebSocketsServer.h and
// the WStype_t enum of src/WebSockets.h: WebSocketsServerCore/WebSocketsServer with the members
// the master board layer uses and their upstream signatures (the constructor's port, origin = ""
// and protocol = "arduino"; sendBIN(num, const uint8_t*, length); disconnect(num); loop()).
// Upstream's WebSocketServerEvent is a std::function on the ESP32 and a plain function pointer
// on AVR; this toolchain has no C++ standard library, so the stub uses upstream's AVR typedef
// (a function converts to both, so the board code compiles the same against either). loop()
// (websockets.cpp) calls the event callback, as upstream's does when a client event arrives.
// Not upstream code.
#ifndef MILABOT_STUB_WEBSOCKETSSERVER_H
#define MILABOT_STUB_WEBSOCKETSSERVER_H

#include <Arduino.h>

#define WEBSOCKETS_SERVER_CLIENT_MAX (5)

typedef enum {
  WStype_ERROR,
  WStype_DISCONNECTED,
  WStype_CONNECTED,
  WStype_TEXT,
  WStype_BIN,
  WStype_FRAGMENT_TEXT_START,
  WStype_FRAGMENT_BIN_START,
  WStype_FRAGMENT,
  WStype_FRAGMENT_FIN,
  WStype_PING,
  WStype_PONG,
} WStype_t;

class WebSocketsServerCore {
 public:
  WebSocketsServerCore(const String& origin = "", const String& protocol = "arduino");
  virtual ~WebSocketsServerCore(void);

  void begin(void);
  void close(void);

  typedef void (*WebSocketServerEvent)(uint8_t num, WStype_t type, uint8_t* payload,
                                       size_t length);

  void onEvent(WebSocketServerEvent cbEvent);

  bool sendTXT(uint8_t num, const uint8_t* payload, size_t length = 0);
  bool sendTXT(uint8_t num, const char* payload, size_t length = 0);
  bool sendBIN(uint8_t num, uint8_t* payload, size_t length, bool headerToPayload = false);
  bool sendBIN(uint8_t num, const uint8_t* payload, size_t length);
  bool broadcastBIN(const uint8_t* payload, size_t length);

  void disconnect(void);
  void disconnect(uint8_t num);

  int connectedClients(bool ping = false);
  bool clientIsConnected(uint8_t num);

  void enableHeartbeat(uint32_t pingInterval, uint32_t pongTimeout, uint8_t disconnectTimeoutCount);
  void disableHeartbeat();

  void loop(void);  // handle client data only

 protected:
  String _origin;
  String _protocol;
  WebSocketServerEvent _cbEvent;
  bool _runnning;

  void runCbEvent(uint8_t num, WStype_t type, uint8_t* payload, size_t length) {
    if (_cbEvent) _cbEvent(num, type, payload, length);
  }
};

class WebSocketsServer : public WebSocketsServerCore {
 public:
  WebSocketsServer(uint16_t port, const String& origin = "", const String& protocol = "arduino");
  virtual ~WebSocketsServer(void);

  void begin(void);
  void close(void);
  void loop(void);  // handle incoming client and client data

 protected:
  void handleNewClients(void);
  uint16_t _port;
};

#endif  // MILABOT_STUB_WEBSOCKETSSERVER_H
