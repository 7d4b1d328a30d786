#include "builtin/external_source.h"

#include <map>
#include <stdexcept>

#include "graspflow/registry.h"

namespace graspflow::sources {

namespace {
std::mutex g_channels_mutex;
std::map<std::string, std::shared_ptr<FrameChannel>>& channels() {
  static std::map<std::string, std::shared_ptr<FrameChannel>> m;
  return m;
}
}  // namespace

std::shared_ptr<FrameChannel> FrameChannel::open(const std::string& name) {
  std::lock_guard lock(g_channels_mutex);
  auto& c = channels()[name];
  if (!c) c = std::make_shared<FrameChannel>();
  return c;
}

void FrameChannel::release(const std::string& name) {
  std::lock_guard lock(g_channels_mutex);
  channels().erase(name);
}

void FrameChannel::push(DepthFrame depth, std::optional<ImuSample> imu, double stamp) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return closed_ || items_.size() < std::max<std::size_t>(1, capacity); });
  if (closed_) throw std::logic_error("push on a closed frame channel");
  items_.push_back({std::move(depth), std::move(imu), stamp});
  changed_.notify_all();
}

void FrameChannel::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  changed_.notify_all();
}

bool FrameChannel::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

std::optional<FrameChannel::Item> FrameChannel::pop() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return closed_ || !items_.empty(); });
  if (items_.empty()) return std::nullopt;
  Item item = std::move(items_.front());
  items_.pop_front();
  changed_.notify_all();
  return item;
}

void ExternalSourceNode::Params::visit(ParamVisitor& v) {
  v.field("channel", channel, "name of the FrameChannel the program pushes frames into");
}

NodeSpec ExternalSourceNode::spec() {
  return NodeSpec("external_source",
                  "Frames pushed by the program running the graph (the Python bindings, an "
                  "application's camera loop) into a named channel, in push order; the stream "
                  "ends when the channel is closed.")
      .concurrency(Concurrency::kSerial)
      .state("the channel's queue")
      .example(R"(- id: source
  type: external_source
  params: {channel: cam})");
}

ExternalSourceNode::ExternalSourceNode(const Params& p) : channel_(FrameChannel::open(p.channel)) {}

bool ExternalSourceNode::pull(Context& ctx) {
  std::optional<FrameChannel::Item> item = channel_->pop();
  if (!item) return false;
  ctx.set_stamp(item->stamp);
  if (item->imu) ctx.put(kPorts.imu, std::move(*item->imu));
  ctx.put(kPorts.depth, std::move(item->depth));
  return true;
}

GRASPFLOW_REGISTER_NODE(ExternalSourceNode);

}  // namespace graspflow::sources
