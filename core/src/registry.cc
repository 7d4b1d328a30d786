#include "graspflow/registry.h"

#include <dlfcn.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "graspflow/graph.h"

namespace graspflow {

namespace detail {
std::vector<std::string> check_ports(const PortLists& ports) {
  std::vector<std::string> errors;
  auto check = [&](const std::vector<PortSpec>& list, const char* what) {
    std::set<std::string> seen;
    for (const PortSpec& p : list) {
      if (p.name.empty()) errors.push_back(std::string("an ") + what + " port has an empty name");
      else if (!seen.insert(p.name).second)
        errors.push_back(std::string(what) + " port '" + p.name + "' is declared twice");
    }
  };
  check(ports.inputs, "input");
  check(ports.outputs, "output");
  return errors;
}
std::vector<std::string> check_contract(const NodeSpec& spec, const PortLists& ports) {
  std::vector<std::string> errors = check_ports(ports);
  if (!spec.state_doc().empty() && spec.concurrency() == Concurrency::kUnlimited)
    errors.push_back("it keeps state (" + spec.state_doc() +
                     ") but runs frames in parallel: a node with state must be serial");
  return errors;
}
}  // namespace detail

Registry& Registry::instance() {
  static Registry registry;
  return registry;
}

void Registry::add_node(NodeType type) {
  std::lock_guard lock(mutex_);
  type.origin = origin_;
  const std::string name = type.spec.type();
  if (nodes_.count(name)) {
    spdlog::warn("node type '{}' from {} registered again; keeping the first ({})", name, origin_,
                 nodes_.at(name).origin);
    return;
  }
  for (const std::string& e : type.contract_errors)
    spdlog::error("node type '{}' ({}): {}", name, origin_, e);
  nodes_.emplace(name, std::move(type));
}

void Registry::add_mode(ModeType type) {
  std::lock_guard lock(mutex_);
  type.origin = origin_;
  const std::string name = type.spec.name();
  if (modes_.count(name)) {
    spdlog::warn("mode '{}' from {} registered again; keeping the first ({})", name, origin_,
                 modes_.at(name).origin);
    return;
  }
  for (const std::string& e : type.contract_errors)
    spdlog::error("mode '{}' ({}): {}", name, origin_, e);
  modes_.emplace(name, std::move(type));
}

const NodeType* Registry::node(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = nodes_.find(name);
  return it == nodes_.end() ? nullptr : &it->second;
}

const ModeType* Registry::mode(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = modes_.find(name);
  return it == modes_.end() ? nullptr : &it->second;
}

std::vector<std::string> Registry::node_names() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, _] : nodes_) out.push_back(name);
  return out;
}

std::vector<std::string> Registry::mode_names() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, _] : modes_) out.push_back(name);
  return out;
}

void Registry::set_origin(std::string origin) {
  std::lock_guard lock(mutex_);
  origin_ = std::move(origin);
}

std::optional<std::string> reader_for(const std::string& path) {
  const Registry& reg = Registry::instance();
  for (const auto& name : reg.node_names()) {
    const NodeType* t = reg.node(name);
    if (t->spec.kind() == NodeKind::kSource && t->accepts_input && t->accepts_input(path))
      return name;
  }
  return std::nullopt;
}

namespace {
std::atomic<bool> g_plugins_allowed{true};
}  // namespace

void set_plugins_allowed(bool allowed) { g_plugins_allowed.store(allowed); }

void load_plugin(const std::string& path) {
  if (!g_plugins_allowed.load())
    throw std::runtime_error("plug-in " + path + " not loaded: plug-ins are disabled (--no-plugins)");
  static std::mutex mutex;
  static std::set<std::string> loaded;  // dlopen handles are kept for the process lifetime
  static std::set<std::string> empty;   // loaded, but registered nothing
  std::lock_guard lock(mutex);
  std::error_code ec;
  const std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
  auto nothing = [&] {
    return std::runtime_error("plug-in " + path +
                              " registered no node type and no mode rule (is it a graspflow plug-in, built "
                              "with GRASPFLOW_REGISTER_NODE or GRASPFLOW_REGISTER_MODE?)");
  };
  if (empty.count(canonical)) throw nothing();
  if (loaded.count(canonical)) return;
  if (!std::filesystem::exists(canonical))
    throw std::runtime_error("plug-in file not found: " + path);
  const std::size_t before = Registry::instance().node_names().size() + Registry::instance().mode_names().size();
  Registry::instance().set_origin(canonical);
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_GLOBAL);
  Registry::instance().set_origin("builtin");
  if (handle == nullptr) {
    const char* why = dlerror();
    throw std::runtime_error("cannot load plug-in " + path + ": " + (why ? why : "unknown error"));
  }
  loaded.insert(canonical);
  // A library that adds nothing is almost always the wrong file (or one built
  // without its GRASPFLOW_REGISTER_NODE / _MODE lines): say so.
  if (Registry::instance().node_names().size() + Registry::instance().mode_names().size() == before) {
    empty.insert(canonical);
    throw nothing();
  }
  spdlog::debug("loaded plug-in {}", canonical);
}

}  // namespace graspflow
