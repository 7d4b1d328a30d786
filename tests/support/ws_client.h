// A WebSocket client for the viewer's tests (websocketpp; plain C++17 header,
// ws_client.cc is C++17 as the server is).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace graspflow::test {

struct WsMessage {
  bool binary = false;
  std::string data;
  double at_s = 0;  ///< seconds after the connection opened
};

struct WsSession {
  bool opened = false;
  std::string subprotocol;  ///< what the server selected
  std::string error;        ///< why it failed or closed, when it did
  int http_status = 0;      ///< the handshake's HTTP status (101 when upgraded)
  std::vector<WsMessage> messages;
};

/// Connects to `uri` asking for `subprotocols`, answers each text message
/// with what `reply` returns (text messages to send; may be empty), and
/// returns after `seconds`, once `enough` says so, or when the server closes.
WsSession ws_session(const std::string& uri, const std::vector<std::string>& subprotocols, double seconds,
                     const std::function<std::vector<std::string>(const std::string&)>& reply,
                     const std::function<bool(const std::vector<WsMessage>&)>& enough);

}  // namespace graspflow::test
