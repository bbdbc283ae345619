// Stand-in bodies of the WebSockets stub: frames go to a stand-in TX register; loop() reports a
// pending client event (connect, disconnect, a binary or text message in the library's buffer)
// to the callback, as upstream's loop() does. Not upstream code.
#include "WebSocketsServer.h"

#include "../standin.h"

using standin::reg32;

namespace {
const uintptr_t kWs = 0x3FCDF800;     // stand-in words for the TCP stack
const uintptr_t kRxBuffer = 0x3FCE0000;  // the message buffer the library owns
}  // namespace

WebSocketsServerCore::WebSocketsServerCore(const String& origin, const String& protocol)
    : _origin(origin), _protocol(protocol), _cbEvent(nullptr), _runnning(false) {}
WebSocketsServerCore::~WebSocketsServerCore(void) { close(); }
void WebSocketsServerCore::begin(void) { _runnning = true; }
void WebSocketsServerCore::close(void) { _runnning = false; }
void WebSocketsServerCore::onEvent(WebSocketServerEvent cbEvent) { _cbEvent = cbEvent; }
bool WebSocketsServerCore::sendTXT(uint8_t num, const uint8_t* payload, size_t length) {
  if (!clientIsConnected(num)) return false;
  standin::put(kWs + 0x10, payload, length);
  return true;
}
bool WebSocketsServerCore::sendTXT(uint8_t num, const char* payload, size_t length) {
  return sendTXT(num, reinterpret_cast<const uint8_t*>(payload),
                 length ? length : strlen(payload));
}
bool WebSocketsServerCore::sendBIN(uint8_t num, uint8_t* payload, size_t length,
                                   bool headerToPayload) {
  reg32(kWs + 0x14) = headerToPayload ? 1u : 0u;
  return sendBIN(num, const_cast<const uint8_t*>(payload), length);
}
bool WebSocketsServerCore::sendBIN(uint8_t num, const uint8_t* payload, size_t length) {
  if (!clientIsConnected(num)) return false;
  reg32(kWs + 0x18) = static_cast<uint32_t>(length);
  standin::put(kWs + 0x1C, payload, length);
  return true;
}
bool WebSocketsServerCore::broadcastBIN(const uint8_t* payload, size_t length) {
  bool ok = true;
  for (uint8_t i = 0; i < WEBSOCKETS_SERVER_CLIENT_MAX; ++i) {
    if (clientIsConnected(i)) ok = sendBIN(i, payload, length) && ok;
  }
  return ok;
}
void WebSocketsServerCore::disconnect(void) { reg32(kWs + 0x20) = 0x1F; }
void WebSocketsServerCore::disconnect(uint8_t num) { reg32(kWs + 0x20) = 1u << num; }
int WebSocketsServerCore::connectedClients(bool ping) {
  int n = 0;
  for (uint8_t i = 0; i < WEBSOCKETS_SERVER_CLIENT_MAX; ++i) n += clientIsConnected(i) ? 1 : 0;
  if (ping) reg32(kWs + 0x24) = 1;
  return n;
}
bool WebSocketsServerCore::clientIsConnected(uint8_t num) {
  return num < WEBSOCKETS_SERVER_CLIENT_MAX && ((reg32(kWs) >> num) & 1u) != 0;
}
void WebSocketsServerCore::enableHeartbeat(uint32_t pingInterval, uint32_t pongTimeout,
                                           uint8_t disconnectTimeoutCount) {
  reg32(kWs + 0x28) = pingInterval;
  reg32(kWs + 0x2C) = pongTimeout;
  reg32(kWs + 0x30) = disconnectTimeoutCount;
}
void WebSocketsServerCore::disableHeartbeat() { reg32(kWs + 0x28) = 0; }
void WebSocketsServerCore::loop(void) {
  if (!_runnning) return;
  const uint32_t event = reg32(kWs + 0x04);  // client << 0 | type << 8 | length << 16
  if (event == 0) return;
  runCbEvent(static_cast<uint8_t>(event & 0xFFu), static_cast<WStype_t>((event >> 8) & 0xFFu),
             reinterpret_cast<uint8_t*>(kRxBuffer), event >> 16);
}

WebSocketsServer::WebSocketsServer(uint16_t port, const String& origin, const String& protocol)
    : WebSocketsServerCore(origin, protocol), _port(port) {}
WebSocketsServer::~WebSocketsServer(void) { close(); }
void WebSocketsServer::begin(void) {
  reg32(kWs + 0x08) = _port;
  WebSocketsServerCore::begin();
}
void WebSocketsServer::close(void) {
  reg32(kWs + 0x08) = 0;
  WebSocketsServerCore::close();
}
void WebSocketsServer::handleNewClients(void) { reg32(kWs + 0x0C) = 1; }
void WebSocketsServer::loop(void) {
  handleNewClients();
  WebSocketsServerCore::loop();
}
