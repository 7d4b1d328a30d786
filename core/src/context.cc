#include <cstring>

#include "internal.h"

namespace graspflow {

namespace {
const detail::BoundPort* find(const std::vector<detail::BoundPort>& ports, const char* key) {
  for (const auto& p : ports)
    if (p.key == key) return &p;
  for (const auto& p : ports)
    if (p.name == key) return &p;
  return nullptr;
}
}  // namespace

std::uint64_t Context::frame() const { return frame_.seq; }
double Context::stamp() const { return frame_.stamp; }
void Context::set_stamp(double seconds) { frame_.stamp = seconds; }
void Context::arrived() { frame_.created_ns = detail::now_ns(); }

const void* Context::read(const char* key) const { return read_shared(key).get(); }

std::shared_ptr<const void> Context::read_shared(const char* key) const {
  const detail::BoundPort* p = find(binding_.inputs, key);
  if (p == nullptr) throw NodeError(std::string("node has no input port '") + key + "'");
  if (p->slot >= 0) return frame_.slots[p->slot];
  for (int slot : p->merged)  // the branch that ran wrote its slot
    if (frame_.slots[slot]) return frame_.slots[slot];
  return nullptr;
}

const void* Context::read_output(const char* key) const {
  const detail::BoundPort* p = find(binding_.outputs, key);
  if (p == nullptr) throw NodeError(std::string("node has no output port '") + key + "'");
  return frame_.slots[p->slot].get();
}

void Context::write(const char* key, std::shared_ptr<const void> value) {
  const detail::BoundPort* p = find(binding_.outputs, key);
  if (p == nullptr) throw NodeError(std::string("node has no output port '") + key + "'");
  frame_.slots[p->slot] = std::move(value);
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kProcessed: return "processed";
    case Outcome::kGated: return "gated";
    case Outcome::kDropped: return "dropped";
    case Outcome::kFailed: return "failed";
  }
  return "unknown";
}

}  // namespace graspflow
