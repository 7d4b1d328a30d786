// Built as C++17 (see foxglove_server.h).
#include "viewer/foxglove_server.h"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

namespace graspflow::viewer {

namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";

struct Client {
  std::map<std::size_t, std::uint32_t> subscription_of;  ///< channel index -> the client's subscription id
};

}  // namespace

struct FoxgloveServer::Impl {
  FoxgloveServerOptions options;
  std::vector<FoxgloveChannel> channels;
  Server server;
  std::thread thread;
  int port = 0;
  // Only the server's thread touches `clients`.
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;
  std::atomic<std::size_t> client_count{0};
  std::unique_ptr<std::atomic<std::size_t>[]> subscriber_count;
  std::unique_ptr<std::atomic<std::uint64_t>[]> sent, skipped;

  std::string server_info() const {
    nlohmann::json j = {{"op", "serverInfo"},
                        {"name", options.name},
                        {"capabilities", nlohmann::json::array()},
                        {"metadata", nlohmann::json::object()},
                        {"sessionId", std::to_string(std::chrono::system_clock::now().time_since_epoch().count())}};
    return j.dump();
  }
  std::string advertise() const {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < channels.size(); ++i) {
      const FoxgloveChannel& c = channels[i];
      list.push_back({{"id", i + 1},
                      {"topic", c.topic},
                      {"encoding", c.encoding},
                      {"schemaName", c.schema_name},
                      {"schema", c.schema},
                      {"schemaEncoding", c.schema_encoding}});
    }
    return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
  }
  void status(Hdl h, int level, const std::string& message) {
    websocketpp::lib::error_code ec;
    server.send(h, nlohmann::json{{"op", "status"}, {"level", level}, {"message", message}}.dump(),
                websocketpp::frame::opcode::text, ec);
  }
  void recount() {
    client_count = clients.size();
    for (std::size_t i = 0; i < channels.size(); ++i) {
      std::size_t n = 0;
      for (const auto& [h, c] : clients) n += c.subscription_of.count(i);
      subscriber_count[i] = n;
    }
  }
  void on_text(Hdl h, const std::string& text) {
    auto it = clients.find(h);
    if (it == clients.end()) return;
    Client& client = it->second;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
      status(h, 2, std::string("not JSON: ") + e.what());
      return;
    }
    const std::string op = j.is_object() && j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "";
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const auto& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
            !s["channelId"].is_number_unsigned()) {
          status(h, 2, "subscribe: each subscription needs an unsigned id and channelId");
          continue;
        }
        const auto channel = s["channelId"].get<std::uint64_t>();
        const auto id = s["id"].get<std::uint64_t>();
        if (channel < 1 || channel > channels.size()) {
          status(h, 2, "subscribe: no channel " + std::to_string(channel));
          continue;
        }
        const bool reused = std::any_of(client.subscription_of.begin(), client.subscription_of.end(),
                                        [&](const auto& kv) { return kv.second == id; });
        if (reused || id > 0xffffffffu) {
          status(h, 2, "subscribe: subscription id " + std::to_string(id) + " is in use or too large");
          continue;
        }
        client.subscription_of[static_cast<std::size_t>(channel - 1)] = static_cast<std::uint32_t>(id);
      }
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
      for (const auto& s : j["subscriptionIds"]) {
        if (!s.is_number_unsigned()) continue;
        const auto id = s.get<std::uint64_t>();
        for (auto kv = client.subscription_of.begin(); kv != client.subscription_of.end();)
          kv = kv->second == id ? client.subscription_of.erase(kv) : std::next(kv);
      }
    } else {
      status(h, 1, "unsupported op '" + op + "' (this server takes subscribe and unsubscribe)");
    }
    recount();
  }
  void send_all(std::size_t index, std::uint64_t stamp_ns, const std::string& payload) {
    for (auto& [h, client] : clients) {
      auto sub = client.subscription_of.find(index);
      if (sub == client.subscription_of.end()) continue;
      websocketpp::lib::error_code ec;
      Server::connection_ptr con = server.get_con_from_hdl(h, ec);
      if (ec || !con) continue;
      if (con->get_buffered_amount() > options.max_buffered) {
        ++skipped[index];
        continue;
      }
      std::string frame(13 + payload.size(), '\0');
      frame[0] = 0x01;
      const std::uint32_t id = sub->second;
      for (int b = 0; b < 4; ++b) frame[1 + b] = static_cast<char>((id >> (8 * b)) & 0xff);
      for (int b = 0; b < 8; ++b) frame[5 + b] = static_cast<char>((stamp_ns >> (8 * b)) & 0xff);
      std::memcpy(frame.data() + 13, payload.data(), payload.size());
      server.send(h, frame, websocketpp::frame::opcode::binary, ec);
      if (!ec) ++sent[index];
    }
  }
};

FoxgloveServer::FoxgloveServer(const FoxgloveServerOptions& options, std::vector<FoxgloveChannel> channels)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  m.channels = std::move(channels);
  m.subscriber_count = std::make_unique<std::atomic<std::size_t>[]>(m.channels.size());
  m.sent = std::make_unique<std::atomic<std::uint64_t>[]>(m.channels.size());
  m.skipped = std::make_unique<std::atomic<std::uint64_t>[]>(m.channels.size());
  for (std::size_t i = 0; i < m.channels.size(); ++i) m.subscriber_count[i] = m.sent[i] = m.skipped[i] = 0;
  Server& s = m.server;
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  const std::string where = options.address + ":" + std::to_string(options.port);
  websocketpp::lib::error_code ec;
  s.init_asio(ec);
  if (ec) throw std::runtime_error("viewer on " + where + ": " + ec.message());
  s.set_reuse_addr(true);
  s.set_validate_handler([&m](Hdl h) {
    Server::connection_ptr con = m.server.get_con_from_hdl(h);
    const auto& asked = con->get_requested_subprotocols();
    if (std::find(asked.begin(), asked.end(), kSubprotocol) == asked.end()) {
      con->set_status(websocketpp::http::status_code::bad_request);
      con->set_body(std::string("this server speaks the WebSocket subprotocol ") + kSubprotocol + "\n");
      return false;
    }
    con->select_subprotocol(kSubprotocol);
    return true;
  });
  s.set_open_handler([&m](Hdl h) {
    m.clients[h] = Client{};
    websocketpp::lib::error_code e;
    m.server.send(h, m.server_info(), websocketpp::frame::opcode::text, e);
    m.server.send(h, m.advertise(), websocketpp::frame::opcode::text, e);
    m.recount();
  });
  auto gone = [&m](Hdl h) {
    m.clients.erase(h);
    m.recount();
  };
  s.set_close_handler(gone);
  s.set_fail_handler(gone);
  s.set_message_handler([&m](Hdl h, Server::message_ptr msg) {
    if (msg->get_opcode() == websocketpp::frame::opcode::text) m.on_text(h, msg->get_payload());
    else m.status(h, 1, "binary client messages are not supported (no clientPublish capability)");
  });
  s.set_http_handler([&m](Hdl h) {
    Server::connection_ptr con = m.server.get_con_from_hdl(h);
    const std::string resource = con->get_resource();
    if (resource == "/" || resource == "/index.html") {
      con->set_status(websocketpp::http::status_code::ok);
      con->append_header("Content-Type", "text/html; charset=utf-8");
      con->append_header("Cache-Control", "no-store");
      con->set_body(m.options.page_html);
    } else {
      con->set_status(websocketpp::http::status_code::not_found);
      con->append_header("Content-Type", "text/plain");
      con->set_body("not found: " + resource + "\n");
    }
  });
  websocketpp::lib::asio::error_code aec;
  const auto address = websocketpp::lib::asio::ip::address::from_string(options.address, aec);
  if (aec) throw std::runtime_error("viewer: '" + options.address + "' is not an IP address");
  if (options.port < 0 || options.port > 65535)
    throw std::runtime_error("viewer: port " + std::to_string(options.port) + " is not in 0..65535");
  s.listen(websocketpp::lib::asio::ip::tcp::endpoint(address, static_cast<unsigned short>(options.port)), ec);
  if (ec) throw std::runtime_error("viewer cannot listen on " + where + ": " + ec.message());
  s.start_accept(ec);
  if (ec) throw std::runtime_error("viewer cannot accept on " + where + ": " + ec.message());
  m.port = s.get_local_endpoint(aec).port();
  m.thread = std::thread([&m] {
    try {
      m.server.run();
    } catch (...) {
      // A failure inside the server ends the viewer, never the run.
    }
  });
}

FoxgloveServer::~FoxgloveServer() {
  Impl& m = *impl_;
  m.server.get_io_service().post([&m] {
    websocketpp::lib::error_code ec;
    m.server.stop_listening(ec);
    for (auto& [h, c] : m.clients) m.server.close(h, websocketpp::close::status::going_away, "graph stopped", ec);
  });
  // Closing handshakes finish quickly on loopback; do not wait on a stuck client.
  for (int i = 0; i < 50 && m.client_count > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

int FoxgloveServer::port() const { return impl_->port; }

void FoxgloveServer::publish(std::size_t index, std::uint64_t stamp_ns, std::string payload) {
  Impl& m = *impl_;
  if (index >= m.channels.size()) throw std::out_of_range("viewer: no channel " + std::to_string(index));
  if (m.subscriber_count[index] == 0) return;  // nobody listens: nothing to hand over
  auto p = std::make_shared<std::string>(std::move(payload));
  m.server.get_io_service().post([&m, index, stamp_ns, p] { m.send_all(index, stamp_ns, *p); });
}

std::size_t FoxgloveServer::subscribers(std::size_t index) const {
  return index < impl_->channels.size() ? impl_->subscriber_count[index].load() : 0;
}
std::size_t FoxgloveServer::clients() const { return impl_->client_count; }
std::uint64_t FoxgloveServer::sent(std::size_t index) const { return impl_->sent[index]; }
std::uint64_t FoxgloveServer::skipped(std::size_t index) const { return impl_->skipped[index]; }

}  // namespace graspflow::viewer
