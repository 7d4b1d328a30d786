// C++17: websocketpp 0.8 does not compile as C++20.
#include "support/ws_client.h"

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <chrono>
#include <thread>

namespace graspflow::test {

WsSession ws_session(const std::string& uri, const std::vector<std::string>& subprotocols, double seconds,
                     const std::function<std::vector<std::string>(const std::string&)>& reply,
                     const std::function<bool(const std::vector<WsMessage>&)>& enough) {
  using Client = websocketpp::client<websocketpp::config::asio_client>;
  WsSession out;
  Client c;
  c.clear_access_channels(websocketpp::log::alevel::all);
  c.clear_error_channels(websocketpp::log::elevel::all);
  c.init_asio();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  websocketpp::connection_hdl hdl;
  bool done = false;
  c.set_open_handler([&](websocketpp::connection_hdl h) {
    out.opened = true;
    auto con = c.get_con_from_hdl(h);
    out.subprotocol = con->get_response_header("Sec-WebSocket-Protocol");
    out.http_status = static_cast<int>(con->get_response_code());
  });
  c.set_fail_handler([&](websocketpp::connection_hdl h) {
    auto con = c.get_con_from_hdl(h);
    out.http_status = static_cast<int>(con->get_response_code());
    out.error = "failed: " + con->get_ec().message();
    done = true;
  });
  c.set_close_handler([&](websocketpp::connection_hdl h) {
    auto con = c.get_con_from_hdl(h);
    out.error = "closed: " + con->get_remote_close_reason();
    done = true;
  });
  c.set_message_handler([&](websocketpp::connection_hdl h, Client::message_ptr msg) {
    const bool binary = msg->get_opcode() == websocketpp::frame::opcode::binary;
    out.messages.push_back({binary, msg->get_payload(), elapsed()});
    if (!binary)
      for (const std::string& r : reply(msg->get_payload())) c.send(h, r, websocketpp::frame::opcode::text);
    if (enough(out.messages)) {
      websocketpp::lib::error_code ec;
      c.close(h, websocketpp::close::status::normal, "enough", ec);
    }
  });
  websocketpp::lib::error_code ec;
  Client::connection_ptr con = c.get_connection(uri, ec);
  if (ec) {
    out.error = "bad uri: " + ec.message();
    return out;
  }
  for (const auto& p : subprotocols) con->add_subprotocol(p);
  c.connect(con);
  auto& io = c.get_io_service();
  auto step = [&](int ms) {
    if (io.stopped()) io.restart();
    io.run_for(std::chrono::milliseconds(ms));
  };
  while (!done && elapsed() < seconds) step(20);
  if (!done) {
    c.close(con->get_handle(), websocketpp::close::status::normal, "timeout", ec);
    step(200);
  }
  return out;
}

}  // namespace graspflow::test
