// A Foxglove WebSocket server (protocol foxglove.websocket.v1; the spec:
// github.com/foxglove/ws-protocol docs/spec.md) on websocketpp
// (libwebsocketpp-dev), that also serves one HTML page over plain HTTP on the
// same port. Foxglove users connect their own tool to ws://HOST:PORT; the
// built-in page is a client of the same stream.
//
// What it speaks: on connect, Server Info and one Advertise of every channel;
// Subscribe and Unsubscribe from the client; Message Data (opcode 0x01,
// uint32 subscription id, uint64 timestamp ns, payload) per published
// message to every subscriber. Publishing never blocks: messages are handed
// to the server's own thread, and a client whose connection already holds
// `max_buffered` bytes unsent is skipped for that message (it gets the next
// one that fits: a viewer that falls behind sees the latest frame and never
// stalls the graph). Counted per channel (skipped()).
//
// This header is plain C++17 (websocketpp 0.8 does not compile as C++20:
// template-id constructors); foxglove_server.cc is the one file that sees it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace graspflow::viewer {

struct FoxgloveChannel {
  std::string topic;            ///< e.g. "/graspflow/overlay"
  std::string encoding = "json";
  std::string schema_name;      ///< e.g. "foxglove.CompressedImage"
  std::string schema;           ///< a JSON Schema (text)
  std::string schema_encoding = "jsonschema";
};

struct FoxgloveServerOptions {
  std::string address = "127.0.0.1";  ///< the interface to listen on
  int port = 8765;                     ///< 0: any free port (see port())
  std::string name = "graspflow";
  std::string page_html;               ///< served at / and /index.html
  std::size_t max_buffered = 4u << 20; ///< bytes unsent per client before messages are skipped
};

class FoxgloveServer {
 public:
  /// Listens and starts the server's thread; throws std::runtime_error
  /// naming the address and port when it cannot listen (in use, no permission).
  FoxgloveServer(const FoxgloveServerOptions& options, std::vector<FoxgloveChannel> channels);
  /// Closes every connection (going away) and joins the thread.
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  int port() const;  ///< the port listened on
  /// Sends `payload` on channel `index` (0-based, as given) to its
  /// subscribers; returns at once. stamp_ns: the message's timestamp.
  void publish(std::size_t index, std::uint64_t stamp_ns, std::string payload);
  /// Clients with a subscription to channel `index` now (an estimate: the
  /// count the server thread last saw).
  std::size_t subscribers(std::size_t index) const;
  std::size_t clients() const;
  std::uint64_t sent(std::size_t index) const;     ///< messages sent on the channel (all clients)
  std::uint64_t skipped(std::size_t index) const;  ///< ... skipped for clients behind

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspflow::viewer
