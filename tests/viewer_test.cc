// The live viewer: the Foxglove WebSocket server speaks the protocol
// (serverInfo, advertise, subscribe, Message Data framing, status on bad
// requests, the subprotocol required), serves its page, never blocks on a
// client that does not read; and `graspflow run --view` streams a running
// graph's decisions, overlays and node latencies.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <thread>

#include <nlohmann/json.hpp>

#include "support/ws_client.h"
#include "viewer/foxglove_server.h"
#include "viewer/live_view.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;
using viewer::FoxgloveChannel;
using viewer::FoxgloveServer;
using viewer::FoxgloveServerOptions;

std::vector<FoxgloveChannel> two_channels() {
  return {{"/a", "json", "test.A", R"({"type":"object"})", "jsonschema"},
          {"/b", "json", "test.B", R"({"type":"object"})", "jsonschema"}};
}

std::uint64_t le(const std::string& s, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int b = 0; b < bytes; ++b) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(s[at + b])) << (8 * b);
  return v;
}

// A plain TCP connection to 127.0.0.1:port (-1 on failure).
int tcp_connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string http_get(int port, const std::string& path) {
  const int fd = tcp_connect(port);
  if (fd < 0) return "";
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
  if (::send(fd, req.data(), req.size(), 0) < 0) return "";
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return out;
}

TEST(FoxgloveServer, SpeaksTheProtocol) {
  FoxgloveServerOptions o;
  o.port = 0;
  FoxgloveServer server(o, two_channels());
  ASSERT_GT(server.port(), 0);
  const std::string uri = "ws://127.0.0.1:" + std::to_string(server.port()) + "/";
  std::atomic<bool> stop{false};
  // Publish on both channels until the client has what it needs.
  std::thread publisher([&] {
    for (std::uint64_t k = 1; !stop; ++k) {
      server.publish(0, 1000 + k, R"({"n":)" + std::to_string(k) + "}");
      server.publish(1, 2000 + k, R"({"b":true})");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  int texts = 0;
  const WsSession s = ws_session(
      uri, {"foxglove.websocket.v1"}, 10.0,
      [&](const std::string& text) -> std::vector<std::string> {
        const auto j = nlohmann::json::parse(text);
        if (++texts == 2)  // after serverInfo and advertise: channel /a, a bad one, an id used twice
          return {R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1},{"id":8,"channelId":9}]})",
                  R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":2}]})", R"({"op":"hello"})"};
        (void)j;
        return {};
      },
      [](const std::vector<WsMessage>& m) {
        int binary = 0;
        for (const auto& x : m) binary += x.binary;
        return binary >= 5;
      });
  stop = true;
  publisher.join();
  ASSERT_TRUE(s.opened) << s.error;
  EXPECT_EQ(s.subprotocol, "foxglove.websocket.v1");
  ASSERT_GE(s.messages.size(), 7u);
  const auto info = nlohmann::json::parse(s.messages[0].data);
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "graspflow");
  EXPECT_TRUE(info["capabilities"].is_array());
  const auto adv = nlohmann::json::parse(s.messages[1].data);
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][0]["id"], 1);
  EXPECT_EQ(adv["channels"][0]["topic"], "/a");
  EXPECT_EQ(adv["channels"][1]["schemaName"], "test.B");
  EXPECT_EQ(adv["channels"][1]["encoding"], "json");
  EXPECT_EQ(adv["channels"][1]["schemaEncoding"], "jsonschema");
  std::vector<std::string> statuses;
  std::uint64_t last_stamp = 0;
  for (const auto& m : s.messages) {
    if (!m.binary) {
      const auto j = nlohmann::json::parse(m.data);
      if (j["op"] == "status") statuses.push_back(std::to_string(j["level"].get<int>()) + " " + j["message"].get<std::string>());
      continue;
    }
    ASSERT_GE(m.data.size(), 13u);
    EXPECT_EQ(static_cast<std::uint8_t>(m.data[0]), 0x01);  // Message Data
    EXPECT_EQ(le(m.data, 1, 4), 7u);                          // the subscription id of /a
    const std::uint64_t stamp = le(m.data, 5, 8);
    EXPECT_GT(stamp, 1000u);
    EXPECT_LT(stamp, 2000u);  // only /a: /b was never subscribed
    EXPECT_GT(stamp, last_stamp);
    last_stamp = stamp;
    EXPECT_EQ(m.data.substr(13), R"({"n":)" + std::to_string(stamp - 1000) + "}");
  }
  EXPECT_THAT(statuses, ::testing::Contains(HasSubstr("no channel 9")));
  EXPECT_THAT(statuses, ::testing::Contains(HasSubstr("subscription id 7 is in use")));
  EXPECT_THAT(statuses, ::testing::Contains(HasSubstr("unsupported op 'hello'")));
  EXPECT_GE(server.sent(0), 5u);
  EXPECT_EQ(server.sent(1), 0u);
}

TEST(FoxgloveServer, RefusesAClientWithoutTheSubprotocolAndServesThePage) {
  FoxgloveServerOptions o;
  o.port = 0;
  o.page_html = "<html>the page</html>";
  FoxgloveServer server(o, two_channels());
  const WsSession s = ws_session("ws://127.0.0.1:" + std::to_string(server.port()) + "/", {"something.else"}, 5.0,
                                 [](const std::string&) { return std::vector<std::string>{}; },
                                 [](const std::vector<WsMessage>&) { return false; });
  EXPECT_FALSE(s.opened);
  EXPECT_EQ(s.http_status, 400);
  const std::string page = http_get(server.port(), "/");
  EXPECT_THAT(page, HasSubstr("200 OK"));
  EXPECT_THAT(page, HasSubstr("text/html"));
  EXPECT_THAT(page, HasSubstr("<html>the page</html>"));
  EXPECT_THAT(http_get(server.port(), "/secret"), HasSubstr("404"));
}

TEST(FoxgloveServer, ACannotListenIsAClearError) {
  FoxgloveServerOptions o;
  o.port = 0;
  FoxgloveServer first(o, two_channels());
  o.port = first.port();
  try {
    FoxgloveServer second(o, two_channels());
    // SO_REUSEADDR may let a second listener bind on some kernels; then it must work.
    EXPECT_EQ(second.port(), first.port());
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(std::to_string(first.port())));
  }
  o.address = "not-an-address";
  EXPECT_THROW(FoxgloveServer(o, two_channels()), std::runtime_error);
}

// A client that subscribes and then never reads: the server skips what it
// cannot take and publish() never waits for it.
TEST(FoxgloveServer, AClientThatDoesNotReadIsSkippedNeverWaitedFor) {
  FoxgloveServerOptions o;
  o.port = 0;
  o.max_buffered = 1u << 20;
  FoxgloveServer server(o, two_channels());
  const int fd = tcp_connect(server.port());
  ASSERT_GE(fd, 0);
  const std::string hs =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
      "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
  ASSERT_GT(::send(fd, hs.data(), hs.size(), 0), 0);
  char buf[512];
  const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
  ASSERT_GT(n, 0);
  EXPECT_THAT(std::string(buf, static_cast<std::size_t>(n)), HasSubstr("101"));
  // One masked text frame: subscribe to channel 1.
  const std::string sub = R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})";
  std::string frame;
  frame += static_cast<char>(0x81);
  frame += static_cast<char>(0x80 | sub.size());
  const char mask[4] = {0x11, 0x22, 0x33, 0x44};
  frame.append(mask, 4);
  for (std::size_t i = 0; i < sub.size(); ++i) frame += static_cast<char>(sub[i] ^ mask[i % 4]);
  ASSERT_GT(::send(fd, frame.data(), frame.size(), 0), 0);
  for (int i = 0; i < 200 && server.subscribers(0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server.subscribers(0), 1u);
  const std::string big(1u << 20, 'x');
  for (int k = 0; k < 300; ++k) server.publish(0, static_cast<std::uint64_t>(k), big);  // 300 MB offered
  for (int i = 0; i < 300 && server.sent(0) + server.skipped(0) < 300; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server.sent(0) + server.skipped(0), 300u);
  EXPECT_GT(server.skipped(0), 250u);  // the socket holds a few MB, the rest is skipped
  ::close(fd);
}

// `graspflow run --view 0` on the simulated approach: the page is served, and
// a client gets every frame's decision, overlays (PNG) and node latencies.
TEST(LiveViewer, RunWithViewStreamsTheRunningGraph) {
  const std::string cmd = std::string(GRASPFLOW_CLI) + " --log-level warn run " GRASPFLOW_SOURCE_DIR
                          "/graphs/paper.yaml --view 0 --realtime --set source.frames=150 "
                          "--set overlay.enabled=false --set results.enabled=false 2>&1";
  FILE* proc = popen(cmd.c_str(), "r");
  ASSERT_NE(proc, nullptr);
  char line[512];
  int port = 0;
  while (port == 0 && fgets(line, sizeof line, proc) != nullptr)
    if (const char* at = std::strstr(line, "viewer: http://127.0.0.1:")) port = std::atoi(at + 25);
  ASSERT_GT(port, 0) << "no viewer line";
  EXPECT_THAT(http_get(port, "/"), HasSubstr("graspflow live"));
  std::map<std::uint32_t, std::string> topic_of;
  const WsSession s = ws_session(
      "ws://127.0.0.1:" + std::to_string(port) + "/", {"foxglove.websocket.v1"}, 20.0,
      [&](const std::string& text) -> std::vector<std::string> {
        const auto j = nlohmann::json::parse(text);
        if (j["op"] != "advertise") return {};
        nlohmann::json subs = nlohmann::json::array();
        for (const auto& c : j["channels"]) {
          subs.push_back({{"id", c["id"]}, {"channelId", c["id"]}});
          topic_of[c["id"].get<std::uint32_t>()] = c["topic"].get<std::string>();
        }
        return {nlohmann::json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()};
      },
      [](const std::vector<WsMessage>&) { return false; });  // until the run ends and the server closes
  std::string rest;
  while (fgets(line, sizeof line, proc) != nullptr) rest += line;
  EXPECT_EQ(WEXITSTATUS(pclose(proc)), 0) << rest;
  ASSERT_TRUE(s.opened) << s.error;
  EXPECT_THAT(s.error, HasSubstr("graph stopped"));  // closed by the server at the end
  int frames = 0, overlays = 0, latencies = 0;
  std::size_t overlay_bytes = 0;
  double first_overlay_s = 0, last_overlay_s = 0;
  std::uint64_t last_frame = 0;
  bool saw_plane_node = false;
  for (const auto& m : s.messages) {
    if (!m.binary) continue;
    const std::string topic = topic_of[static_cast<std::uint32_t>(le(m.data, 1, 4))];
    const auto j = nlohmann::json::parse(m.data.substr(13));
    if (topic == "/graspflow/frame") {
      if (frames > 0) {
        EXPECT_GT(j["frame"].get<std::uint64_t>(), last_frame);  // in frame order
      }
      last_frame = j["frame"].get<std::uint64_t>();
      ++frames;
      EXPECT_EQ(j["mode"], "tabletop");  // the table approach
      EXPECT_GT(j["confidence"].get<double>(), 0.3);
      EXPECT_EQ(j["outcome"], "processed");
    } else if (topic == "/graspflow/overlay") {
      ++overlays;
      if (overlays == 1) first_overlay_s = m.at_s;
      last_overlay_s = m.at_s;
      overlay_bytes = std::max(overlay_bytes, m.data.size());
      EXPECT_EQ(j["format"], "png");
      const std::string data = j["data"].get<std::string>();
      EXPECT_EQ(data.substr(0, 8), "iVBORw0K");  // base64 of the PNG signature
    } else if (topic == "/graspflow/latency") {
      ++latencies;
      for (const auto& n : j["nodes"]) saw_plane_node |= n["id"] == "plane" && n["mean_ms"].get<double>() > 0;
    }
  }
  // 150 frames at 60 Hz: 2.5 s (longer in a sanitizer build); the client
  // joins within a fraction of it.
  EXPECT_GT(frames, 60);
  EXPECT_GT(overlays, 20);
  // At most --view-fps (30) a second over the time they came in: one more
  // than the span allows, plus a quarter period of slack in the schedule and
  // the delivery's jitter at the client (a frame's worth each end).
  EXPECT_LE(overlays, 30.0 * (last_overlay_s - first_overlay_s) + 3) << last_overlay_s - first_overlay_s << " s";
  EXPECT_GT(latencies, 20);
  EXPECT_TRUE(saw_plane_node);
  EXPECT_LT(overlay_bytes, 200000u);  // a 480x408 PNG at zlib level 1, base64 in JSON: ~35 KB
}

}  // namespace
}  // namespace graspflow::test
