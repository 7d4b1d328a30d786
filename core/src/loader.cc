// Graph files -> declarations: modules, mode subgraphs, plug-ins, --set.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <fmt/format.h>

#include "graspflow/registry.h"
#include "internal.h"

namespace graspflow::detail {
namespace fs = std::filesystem;

std::string gate_type_name() { return "mode_gate"; }

namespace {

const std::vector<std::string> kGraphKeys = {"name", "description", "plugins", "execution",
                                             "nodes"};
/// A variant: its base graph with nodes replaced or added and parameters set.
const std::vector<std::string> kVariantKeys = {"name", "description", "base", "plugins", "execution",
                                               "nodes", "set"};
const std::vector<std::string> kModuleKeys = {"name", "description", "plugins", "inputs",
                                              "outputs", "nodes"};
const std::vector<std::string> kNodeKeys = {"id", "type", "module", "params", "inputs",
                                            "modes", "description", "enabled"};
const std::vector<std::string> kModeKeys = {"rule", "params", "switching", "subgraph",
                                            "inputs", "description"};

// A graph is loaded in full before it runs; these bound what a file can make
// the loader build (a file including another twice, nineteen deep, would
// otherwise make 2^18 nodes and never finish).
constexpr std::size_t kMaxIncludeDepth = 32;    ///< subgraphs inside subgraphs
constexpr std::size_t kMaxGraphElements = 10000;  ///< node entries plus subgraph instances

struct ExecutionParams {
  int max_in_flight = 4;
  std::string policy = "block";
  int threads = 0;
  void visit(ParamVisitor& v) {
    v.field("max_in_flight", max_in_flight, "frames inside the graph at once",
            Limits::range(1, 1024));
    v.field("policy", policy, "block: every frame processed; latest: drop the oldest waiting frame",
            Limits::one_of({"block", "latest"}));
    v.field("threads", threads, "worker threads, 0 = one per core", Limits::range(0, 256));
  }
};

bool valid_id(const std::string& id) {
  if (id.empty()) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

class Reader {
 public:
  Reader(const LoadOptions& options, std::vector<Diagnostic>& diagnostics, GraphDecl& out)
      : options_(options), diags_(diagnostics), out_(out) {}

  void read_main(const YAML::Node& root, const std::string& file) {
    if (!root.IsMap()) {
      error(location_of(root, file), "", "a graph file must be a mapping with a 'nodes:' list");
      return;
    }
    if (root["base"]) {
      read_variant(root, file);
      return;
    }
    check_keys(root, file, "", kGraphKeys, "graph file");
    if (root["name"]) out_.name = root["name"].as<std::string>("");
    read_plugins(root, file);
    read_execution(root["execution"], file);
    include_stack_.push_back(canonical(file));
    read_nodes(root["nodes"], file, "", {}, "", location_of(root, file));
    include_stack_.pop_back();
  }

  // `base: FILE` (relative to this file): that graph, read as it is (its
  // diagnostics name its own lines), then this file's `nodes:` replace the
  // base's nodes of the same id in place (or are added after them) and its
  // `set:` entries set parameters as --set does, naming this file's lines.
  // The command line applies after both: --input, --output and --set win.
  void read_variant(const YAML::Node& root, const std::string& file) {
    check_keys(root, file, "", kVariantKeys, "graph file (a variant, with 'base:')");
    const YAML::Node base_node = root["base"];
    if (!base_node.IsScalar() || base_node.Scalar().empty()) {
      error(location_of(base_node, file), "", "'base' must name a graph file (relative to this one)");
      return;
    }
    const std::string base = resolve_path(base_node.Scalar(), file);
    const std::string key = canonical(file), base_key = canonical(base);
    if (base_key == key || std::find(include_stack_.begin(), include_stack_.end(), base_key) != include_stack_.end()) {
      error(location_of(base_node, file), "", "base graph '" + base + "' is this graph or one it is based on");
      return;
    }
    if (include_stack_.size() > kMaxIncludeDepth) {
      error(location_of(base_node, file), "",
            fmt::format("base graphs nest more than {} deep here (a graph file's limit)", kMaxIncludeDepth));
      return;
    }
    const std::size_t before = diags_.size();
    const std::optional<YAML::Node> parsed = parse_yaml(base, diags_);
    if (!parsed) {
      for (std::size_t k = before; k < diags_.size(); ++k)
        diags_[k].message += " (the base graph of " + file + ":" + std::to_string(location_of(base_node, file).line) + ")";
      return;
    }
    include_stack_.push_back(key);
    read_main(*parsed, base);
    include_stack_.pop_back();
    if (root["name"]) out_.name = root["name"].as<std::string>("");
    read_plugins(root, file);
    if (root["execution"]) read_execution(root["execution"], file);
    if (const YAML::Node nodes = root["nodes"]) {
      if (!nodes.IsSequence()) {
        error(location_of(nodes, file), "", "'nodes' must be a list of node entries");
      } else {
        include_stack_.push_back(key);
        for (const auto& entry : nodes) replace_or_add_node(entry, file);
        include_stack_.pop_back();
      }
    }
    if (const YAML::Node set = root["set"]) {
      if (!set.IsMap()) {
        error(location_of(set, file), "", "'set' must be a mapping of NODE.PARAM: VALUE");
        return;
      }
      for (const auto& kv : set) {
        const std::string text = kv.first.as<std::string>("");
        const SourceLocation where = location_of(kv.first, file);
        const auto dot = text.find('.');
        if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) {
          error(where, "", "'" + text + "' in 'set': expected NODE.PARAM");
          continue;
        }
        if (NodeDecl* decl = node_for_param(text.substr(0, dot), where))
          set_param(*decl, text.substr(dot + 1), kv.second, where);
      }
    }
  }

  // A variant's node entry: replaces the base's node of that id where it
  // stands, else is added. Mode gates and subgraph instances expand into
  // nodes of their own and are not replaced (set their parameters instead).
  void replace_or_add_node(const YAML::Node& entry, const std::string& file) {
    const YAML::Node id_node = entry.IsMap() ? entry["id"] : YAML::Node();
    const std::string id = id_node && id_node.IsScalar() ? id_node.Scalar() : "";
    std::optional<std::size_t> at;
    for (std::size_t k = 0; k < out_.nodes.size(); ++k)
      if (out_.nodes[k].id == id) at = k;
    if (at) {
      const NodeDecl& old = out_.nodes[*at];
      const bool expands = old.type == gate_type_name() ||
                           std::any_of(out_.nodes.begin(), out_.nodes.end(), [&](const NodeDecl& n) {
                             return n.id.rfind(id + "/", 0) == 0;
                           });
      if (expands) {
        error(location_of(entry, file), id,
              "a variant cannot replace '" + id + "': it expands into nodes of its own (a mode gate or a "
              "subgraph); set its parameters with 'set:'");
        return;
      }
      out_.nodes.erase(out_.nodes.begin() + static_cast<std::ptrdiff_t>(*at));
      seen_ids_.erase(id);
    }
    const std::size_t end = out_.nodes.size();
    read_node(entry, file, "", {}, "");
    if (at && out_.nodes.size() == end + 1) {
      NodeDecl decl = std::move(out_.nodes.back());
      out_.nodes.pop_back();
      out_.nodes.insert(out_.nodes.begin() + static_cast<std::ptrdiff_t>(*at), std::move(decl));
    }
  }

  void apply_options() {
    apply_source_replacement();
    for (const auto& sink : options_.extra_sinks) add_extra_sink(sink);
    for (const auto& o : options_.type_overrides) apply_type_override(o);
    apply_source_params();
    for (const auto& o : options_.overrides) apply_override(o);
    if (options_.without_file_sinks) drop_file_sinks();
    resolve_aliases();
    drop_disabled();
  }

 private:
  void error(const SourceLocation& where, const std::string& node, const std::string& msg) {
    diags_.push_back({where, node, msg});
  }

  // One more node entry or subgraph instance; false (reported once) past the limit.
  bool count_element(const SourceLocation& where, const std::string& node) {
    if (++elements_ <= kMaxGraphElements) return true;
    if (elements_ == kMaxGraphElements + 1)
      error(where, node,
            fmt::format("the graph expands to more than {} nodes and subgraph instances (subgraphs "
                        "that include others several times multiply); loading stopped here",
                        kMaxGraphElements));
    return false;
  }

  static std::string canonical(const std::string& file) {
    std::error_code ec;
    auto p = fs::weakly_canonical(file, ec);
    return ec ? file : p.string();
  }

  static std::string resolve_path(const std::string& relative, const std::string& from_file) {
    fs::path p(relative);
    if (p.is_absolute()) return p.string();
    return (fs::path(from_file).parent_path() / p).lexically_normal().string();
  }

  void check_keys(const YAML::Node& map, const std::string& file, const std::string& node,
                  const std::vector<std::string>& allowed, const char* what) {
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>("");
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string msg = fmt::format("unknown key '{}' in {}", key, what);
      const std::string guess = did_you_mean(key, allowed);
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      msg += "; valid keys: " + join(allowed);
      error(location_of(kv.first, file), node, msg);
    }
  }

  void read_plugins(const YAML::Node& root, const std::string& file) {
    const YAML::Node plugins = root["plugins"];
    if (!plugins) return;
    if (!plugins.IsSequence()) {
      error(location_of(plugins, file), "", "'plugins' must be a list of shared-library paths");
      return;
    }
    for (const auto& p : plugins) {
      const std::string path = resolve_path(p.as<std::string>(""), file);
      try {
        load_plugin(path);
      } catch (const std::exception& e) {
        error(location_of(p, file), "", e.what());
      }
    }
  }

  // Keys not given keep what is set (the defaults, or a variant's base).
  void read_execution(const YAML::Node& exec, const std::string& file) {
    ExecutionParams params;
    params.max_in_flight = out_.execution.max_in_flight;
    params.policy = out_.execution.policy == Policy::kLatest ? "latest" : "block";
    params.threads = out_.execution.threads;
    if (exec) {
      if (!exec.IsMap()) {
        error(location_of(exec, file), "", "'execution' must be a mapping");
        return;
      }
      YamlParamReader reader(param_values(exec, file, &diags_), "", diags_);
      params.visit(reader);
      reader.finish();
    }
    out_.execution.max_in_flight = params.max_in_flight;
    out_.execution.policy = params.policy == "latest" ? Policy::kLatest : Policy::kBlock;
    out_.execution.threads = params.threads;
  }

  // "node/port" (relative to prefix) or "$input" (a module input).
  bool resolve_ref(const YAML::Node& value, const std::string& file, const std::string& prefix,
                   const std::map<std::string, Ref>& bindings, const std::string& node_id,
                   Ref& out) {
    const SourceLocation where = location_of(value, file);
    if (!value.IsScalar()) {
      error(where, node_id, "an input must be written 'node/port' or '$module_input'");
      return false;
    }
    const std::string text = value.Scalar();
    if (!text.empty() && text[0] == '$') {
      const std::string name = text.substr(1);
      auto it = bindings.find(name);
      if (it == bindings.end()) {
        std::vector<std::string> names;
        for (const auto& [n, _] : bindings) names.push_back("$" + n);
        error(where, node_id,
              fmt::format("unknown module input '{}'; this module's inputs: {}", text,
                          names.empty() ? "(none)" : join(names)));
        return false;
      }
      out = it->second;
      return true;
    }
    const auto slash = text.rfind('/');
    if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) {
      error(where, node_id,
            fmt::format("input reference '{}' must be written 'node/port'", text));
      return false;
    }
    out = Ref{prefix + text.substr(0, slash), text.substr(slash + 1), where, text};
    return true;
  }

  std::vector<std::pair<std::string, Ref>> read_inputs(const YAML::Node& inputs,
                                                       const std::string& file,
                                                       const std::string& prefix,
                                                       const std::map<std::string, Ref>& bindings,
                                                       const std::string& node_id) {
    std::vector<std::pair<std::string, Ref>> out;
    if (!inputs) return out;
    if (!inputs.IsMap()) {
      error(location_of(inputs, file), node_id, "'inputs' must map port names to 'node/port'");
      return out;
    }
    for (const auto& kv : inputs) {
      Ref ref;
      if (resolve_ref(kv.second, file, prefix, bindings, node_id, ref)) {
        ref.where = location_of(kv.first, file);
        out.emplace_back(kv.first.as<std::string>(""), ref);
      }
    }
    return out;
  }

  void read_nodes(const YAML::Node& nodes, const std::string& file, const std::string& prefix,
                  const std::map<std::string, Ref>& bindings, const std::string& branch,
                  const SourceLocation& owner) {
    if (!nodes) {
      error(owner, "", "missing 'nodes:' list");
      return;
    }
    if (!nodes.IsSequence()) {
      error(location_of(nodes, file), "", "'nodes' must be a list of node entries");
      return;
    }
    for (const auto& entry : nodes) read_node(entry, file, prefix, bindings, branch);
  }

  void read_node(const YAML::Node& entry, const std::string& file, const std::string& prefix,
                 const std::map<std::string, Ref>& bindings, const std::string& branch) {
    const SourceLocation where = location_of(entry, file);
    if (!entry.IsMap()) {
      error(where, "", "a node entry must be a mapping with 'id' and 'type' (or 'module')");
      return;
    }
    const YAML::Node id_node = entry["id"];
    if (!id_node || !id_node.IsScalar()) {
      error(where, "", "node entry without 'id'");
      return;
    }
    const std::string local_id = id_node.Scalar();
    const std::string id = prefix + local_id;
    check_keys(entry, file, id, kNodeKeys, "node entry");
    if (!valid_id(local_id)) {
      error(location_of(id_node, file), id,
            "node ids may use letters, digits, '_' and '-' only ('/' namespaces modules)");
      return;
    }
    if (!seen_ids_.insert(id).second) {
      error(location_of(id_node, file), id, "duplicate node id '" + id + "'");
      return;
    }
    if (entry["module"]) {
      if (entry["type"]) error(where, id, "a node entry has either 'type' or 'module', not both");
      if (entry["enabled"])
        error(location_of(entry["enabled"], file), id,
              "'enabled' applies to node entries, not to a subgraph instance");
      include_module(entry["module"], file, prefix, bindings, branch, id, entry["inputs"]);
      return;
    }
    const YAML::Node type = entry["type"];
    if (!type || !type.IsScalar()) {
      error(where, id, "node entry without 'type' (or 'module')");
      return;
    }
    NodeDecl decl;
    decl.id = id;
    decl.type = type.Scalar();
    decl.where = where;
    decl.type_where = location_of(type, file);
    decl.branch = branch;
    if (const YAML::Node params = entry["params"]) {
      if (params.IsMap()) {
        decl.params = param_values(params, file, &diags_, id);
      } else if (!params.IsNull()) {
        error(location_of(params, file), id, "'params' must be a mapping");
      }
    }
    decl.inputs = read_inputs(entry["inputs"], file, prefix, bindings, id);
    if (const YAML::Node enabled = entry["enabled"]) set_enabled(decl, enabled, location_of(enabled, file));
    const bool is_gate = decl.type == gate_type_name();
    if (!count_element(decl.where, id)) return;
    // The gate is declared before the nodes of its mode subgraphs.
    out_.nodes.push_back(std::move(decl));
    const std::size_t index = out_.nodes.size() - 1;
    if (const YAML::Node modes = entry["modes"]) {
      if (!is_gate) {
        error(location_of(modes, file), id, "only a 'mode_gate' node takes 'modes'");
      } else {
        std::vector<ModeDecl> parsed = read_modes(modes, file, prefix, bindings, id);
        out_.nodes[index].modes = std::move(parsed);
      }
    } else if (is_gate) {
      error(where, id, "a mode_gate needs a 'modes:' mapping");
    }
  }

  std::vector<ModeDecl> read_modes(const YAML::Node& modes, const std::string& file,
                                   const std::string& prefix,
                                   const std::map<std::string, Ref>& bindings,
                                   const std::string& gate_id) {
    std::vector<ModeDecl> out;
    if (!modes.IsMap()) {
      error(location_of(modes, file), gate_id, "'modes' must map mode names to their settings");
      return out;
    }
    for (const auto& kv : modes) {
      ModeDecl mode;
      mode.name = kv.first.as<std::string>("");
      mode.where = location_of(kv.first, file);
      const YAML::Node body = kv.second;
      if (!valid_id(mode.name) || mode.name == "none") {
        error(mode.where, gate_id,
              fmt::format("invalid mode name '{}' (letters, digits, '_', '-'; not 'none')",
                          mode.name));
        continue;
      }
      mode.rule = mode.name;
      if (body && body.IsMap()) {
        check_keys(body, file, gate_id, kModeKeys, "mode entry");
        if (body["rule"]) mode.rule = body["rule"].as<std::string>("");
        if (body["params"] && body["params"].IsMap())
          mode.params = param_values(body["params"], file, &diags_, gate_id + " mode " + mode.name);
        if (body["switching"]) {
          if (body["switching"].IsMap())
            mode.switching = param_values(body["switching"], file, &diags_,
                                          gate_id + " mode " + mode.name + " switching");
          else
            error(location_of(body["switching"], file), gate_id,
                  "mode '" + mode.name + "': 'switching' must be a mapping of switching params");
        }
        if (body["subgraph"]) {
          if (!seen_ids_.insert(prefix + mode.name).second) {
            error(mode.where, gate_id,
                  "mode '" + mode.name + "' clashes with a node id of the same name");
          } else {
            include_module(body["subgraph"], file, prefix, bindings, mode.name,
                           prefix + mode.name, body["inputs"], branch_defaults(gate_id, mode));
          }
        }
      } else if (body && !body.IsNull()) {
        error(location_of(body, file), gate_id, "a mode entry must be a mapping");
      }
      out.push_back(std::move(mode));
    }
    return out;
  }

  // What a mode subgraph's inputs bind to when its entry does not list them:
  // the rule's evidence of that name, else the gate's input of that name.
  std::map<std::string, Ref> branch_defaults(const std::string& gate_id, const ModeDecl& mode) {
    std::map<std::string, Ref> out;
    if (const NodeDecl* gate = find(gate_id))
      for (const auto& [port, ref] : gate->inputs) out[port] = ref;
    if (const ModeType* rule = Registry::instance().mode(mode.rule)) {
      for (const PortSpec& p : rule->spec.outputs()) {
        const std::string port = mode.name + "." + p.name;
        out[p.name] = Ref{gate_id, port, mode.where, gate_id + "/" + port};
      }
    }
    return out;
  }

  void include_module(const YAML::Node& module_path, const std::string& file,
                      const std::string& prefix, const std::map<std::string, Ref>& bindings,
                      const std::string& branch, const std::string& instance_id,
                      const YAML::Node& inputs,
                      const std::map<std::string, Ref>& defaults = {}) {
    const SourceLocation where = location_of(module_path, file);
    const std::string path = resolve_path(module_path.as<std::string>(""), file);
    // Not the throwing overload: a path the file system cannot even look at
    // (a name too long, a bad component) is a clear error, not a crash.
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      error(where, instance_id,
            fmt::format("subgraph file '{}' not found (resolved to {}){}", module_path.as<std::string>(""), path,
                        ec ? ": " + ec.message() : std::string()));
      return;
    }
    const std::string key = canonical(path);
    if (std::find(include_stack_.begin(), include_stack_.end(), key) != include_stack_.end()) {
      error(where, instance_id, "subgraph '" + path + "' includes itself");
      return;
    }
    if (include_stack_.size() > kMaxIncludeDepth) {
      error(where, instance_id,
            fmt::format("subgraphs nest more than {} deep here (a graph file's limit)", kMaxIncludeDepth));
      return;
    }
    if (!count_element(where, instance_id)) return;
    const std::optional<YAML::Node> parsed = parse_yaml(path, diags_, instance_id);
    if (!parsed) return;
    const YAML::Node& root = *parsed;
    if (!root.IsMap()) {
      error(SourceLocation{path, 1, 1}, instance_id, "a subgraph file must be a mapping");
      return;
    }
    check_keys(root, path, instance_id, kModuleKeys, "subgraph file");
    read_plugins(root, path);

    // Bind the module's declared inputs to the includer's references.
    std::map<std::string, Ref> inner;
    std::map<std::string, std::string> declared;
    if (const YAML::Node decl = root["inputs"]) {
      for (const auto& kv : decl) declared[kv.first.as<std::string>("")] = kv.second.as<std::string>("");
    }
    // "Type?" declares an optional input: left unbound, the inputs fed from
    // it stay unconnected (optional ones only; builder.cc checks).
    std::set<std::string> optional;
    for (auto& [name, type] : declared) {
      if (!type.empty() && type.back() == '?') {
        type.pop_back();
        optional.insert(name);
      }
    }
    for (auto& [name, ref] : read_inputs(inputs, file, prefix, bindings, instance_id)) {
      if (!declared.count(name)) {
        std::vector<std::string> names;
        for (const auto& [n, _] : declared) names.push_back(n);
        error(ref.where, instance_id,
              fmt::format("subgraph {} has no input '{}'; its inputs: {}", path, name,
                          names.empty() ? "(none)" : join(names)));
        continue;
      }
      out_.module_inputs.push_back({instance_id, name, declared[name], ref});
      inner[name] = ref;
    }
    for (const auto& [name, type] : declared) {
      if (inner.count(name)) continue;
      if (auto d = defaults.find(name); d != defaults.end()) {
        out_.module_inputs.push_back({instance_id, name, type, d->second});
        inner[name] = d->second;
        continue;
      }
      if (optional.count(name)) {
        Ref absent;
        absent.absent = true;
        absent.text = "$" + name;
        inner[name] = absent;
        continue;
      }
      error(where, instance_id,
            fmt::format("subgraph input '{}' ({}) is not bound; add it under 'inputs:'", name,
                        type));
      Ref poisoned;
      poisoned.poisoned = true;
      inner[name] = poisoned;
    }
    include_stack_.push_back(key);
    const std::string inner_prefix = instance_id + "/";
    read_nodes(root["nodes"], path, inner_prefix, inner, branch, SourceLocation{path, 1, 1});
    include_stack_.pop_back();
    if (const YAML::Node outs = root["outputs"]) {
      for (const auto& kv : outs) {
        Ref ref;
        if (resolve_ref(kv.second, path, inner_prefix, inner, instance_id, ref))
          out_.aliases[{instance_id, kv.first.as<std::string>("")}] = ref;
      }
    }
  }

  NodeDecl* find(const std::string& id) {
    for (auto& n : out_.nodes)
      if (n.id == id) return &n;
    return nullptr;
  }

  std::vector<std::string> ids() const {
    std::vector<std::string> out;
    for (const auto& n : out_.nodes) out.push_back(n.id);
    return out;
  }

  // A command-line value as YAML; nullopt, with an error at `where`, when it
  // is not valid YAML.
  std::optional<YAML::Node> parse_value(const std::string& text, const SourceLocation& where,
                                        const std::string& node) {
    try {
      return YAML::Load(text);
    } catch (const YAML::Exception& e) {
      error(where, node, "value is not valid YAML: " + e.msg);
      return std::nullopt;
    }
  }

  static bool is_source(const NodeDecl& n) {
    const NodeType* t = Registry::instance().node(n.type);
    return t != nullptr && t->spec.kind() == NodeKind::kSource;
  }

  void apply_override(const Override& o) {
    const SourceLocation where{"--set " + o.text, 0, 0};
    NodeDecl* decl = node_for_param(o.node, where);
    if (decl == nullptr) return;
    // Two options saying where one sink writes: neither silently wins.
    if (const auto it = set_by_option_.find({decl->id, o.param}); it != set_by_option_.end()) {
      error(where, decl->id,
            fmt::format("{} also sets '{}' of node '{}': give one of them", it->second, o.param, decl->id));
      return;
    }
    if (const std::optional<YAML::Node> parsed = parse_value(o.value, where, o.node))
      set_param(*decl, o.param, *parsed, where);
  }

  // The node a --set or a variant's `set:` names; nullptr, with an error
  // listing the nodes, when there is none.
  NodeDecl* node_for_param(const std::string& node, const SourceLocation& where) {
    NodeDecl* decl = find(node);
    if (decl != nullptr) return decl;
    std::string msg = "no node '" + node + "' in the graph";
    const std::string guess = did_you_mean(node, ids());
    if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
    error(where, "", msg + "; nodes: " + join(ids()));
    return nullptr;
  }

  // `enabled:` of a node entry, a variant's `set:` or --set: true or false.
  void set_enabled(NodeDecl& decl, const YAML::Node& value, const SourceLocation& where) {
    bool on = true;
    if (!value.IsScalar() || !YAML::convert<bool>::decode(value, on)) {
      error(where, decl.id, "'enabled' must be true or false");
      return;
    }
    decl.enabled = on;
    decl.enabled_where = where;
  }

  // One parameter of a node (`mode.param` of a gate's mode rule); `enabled`
  // is the node's own switch, not a parameter.
  void set_param(NodeDecl& decl, const std::string& param, const YAML::Node& value, const SourceLocation& where) {
    if (param == "enabled") {
      set_enabled(decl, value, where);
      return;
    }
    const auto dot = param.find('.');
    if (decl.type == gate_type_name() && dot != std::string::npos) {
      const std::string mode = param.substr(0, dot);
      for (auto& m : decl.modes) {
        if (m.name == mode) {
          m.params[param.substr(dot + 1)] = {value, where, {}};
          return;
        }
      }
      error(where, decl.id, "the gate has no mode '" + mode + "'");
      return;
    }
    decl.params[param] = {value, where, {}};
  }

  // Parameters for the graph's source, whatever its id (the CLI's --realtime).
  void apply_source_params() {
    for (const auto& p : options_.source_params) {
      const SourceLocation where{p.origin, 0, 0};
      const std::optional<YAML::Node> value = parse_value(p.value_yaml, where, "");
      if (!value) continue;
      bool found = false;
      for (auto& n : out_.nodes) {
        if (!is_source(n)) continue;
        n.params[p.param] = {*value, where, {}};
        found = true;
      }
      if (!found) error(where, "", "the graph has no source node");
    }
  }

  void apply_source_replacement() {
    if (!options_.source_type) return;
    const SourceLocation where{"--input", 0, 0};
    for (auto& n : out_.nodes) {
      if (!is_source(n)) continue;
      n.type = *options_.source_type;
      n.params.clear();
      n.type_where = where;
      try {
        const YAML::Node params = YAML::Load(options_.source_params_yaml);
        if (params.IsMap())
          for (const auto& kv : params)
            n.params[kv.first.as<std::string>("")] = {kv.second, where, {}};
      } catch (const YAML::Exception& e) {
        error(where, n.id, "bad reader parameters: " + e.msg);
      }
      return;
    }
    error(where, "", "the graph has no source node to replace");
  }

  // After the overrides, so that a --set on such a sink is still checked
  // against the graph. Sinks have no outputs: nothing else depends on them.
  // Nodes with `enabled: false` leave the graph; what reads one of their
  // outputs is an error naming both. A gate and the nodes of its mode
  // subgraphs stay: the branches are the gate's.
  void drop_disabled() {
    std::map<std::string, SourceLocation> off;
    for (const NodeDecl& n : out_.nodes) {
      if (n.enabled) continue;
      if (n.type == gate_type_name() || !n.branch.empty()) {
        error(n.enabled_where, n.id,
              n.branch.empty() ? "a mode_gate cannot be disabled" : "a node of a mode subgraph cannot be disabled");
        continue;
      }
      off.emplace(n.id, n.enabled_where);
    }
    if (off.empty()) return;
    bool read = false;
    for (const NodeDecl& n : out_.nodes) {
      if (off.count(n.id)) continue;
      for (const auto& [port, ref] : n.inputs)
        if (const auto it = off.find(ref.node); it != off.end()) {
          error(n.where, n.id,
                fmt::format("input '{}' reads '{}/{}', but node '{}' is disabled (enabled: false, at {})", port,
                            ref.node, ref.port, ref.node, it->second.str()));
          read = true;
        }
    }
    // Left in when something reads it: the errors above say why, once.
    if (!read) std::erase_if(out_.nodes, [&](const NodeDecl& n) { return off.count(n.id) > 0; });
  }

  void drop_file_sinks() {
    std::erase_if(out_.nodes, [&](const NodeDecl& n) {
      const NodeType* t = Registry::instance().node(n.type);
      return t != nullptr && t->spec.kind() == NodeKind::kSink && t->spec.file_writer() &&
             told_.count(n.id) == 0;
    });
  }

  void add_extra_sink(const LoadOptions::ExtraSink& sink) {
    told_.insert(sink.id);
    NodeDecl decl;
    decl.id = sink.id;
    decl.type = sink.type;
    decl.where = decl.type_where = SourceLocation{"<command line>", 0, 0};
    if (!seen_ids_.insert(decl.id).second) {
      error(decl.where, decl.id, "duplicate node id '" + decl.id + "'");
      return;
    }
    try {
      const YAML::Node params = YAML::Load(sink.params_yaml);
      if (params.IsMap())
        for (const auto& kv : params)
          decl.params[kv.first.as<std::string>("")] = {kv.second, decl.where, {}};
    } catch (const YAML::Exception& e) {
      error(decl.where, decl.id, "bad sink parameters: " + e.msg);
    }
    out_.nodes.push_back(std::move(decl));
  }

  void apply_type_override(const LoadOptions::TypeOverride& o) {
    const SourceLocation where{o.origin.empty() ? "--set " + o.type + "." + o.param : o.origin, 0, 0};
    const std::optional<YAML::Node> value = parse_value(o.value_yaml, where, "");
    if (!value) return;
    bool found = false;
    std::vector<std::string> ids;
    for (auto& n : out_.nodes) {
      if (n.type != o.type) continue;
      n.params[o.param] = {*value, where, {}};
      told_.insert(n.id);
      if (!o.origin.empty()) set_by_option_[{n.id, o.param}] = o.origin;
      ids.push_back(n.id);
      found = true;
    }
    if (o.single && ids.size() > 1)
      error(where, "",
            fmt::format("{} would send {} {} nodes ({}) to one file; set their '{}' separately with --set",
                        o.origin.empty() ? "this option" : o.origin, ids.size(), o.type, join(ids), o.param));
    if (!found && o.fallback) add_extra_sink(*o.fallback);
  }

  // Module outputs are aliases of inner ports; nested modules chain them.
  void resolve_aliases() {
    std::map<PortRef, PortRef> aliases;
    for (const auto& [key, ref] : out_.aliases) aliases[key] = {ref.node, ref.port};
    auto resolve = [&](Ref& ref) { std::tie(ref.node, ref.port) = follow_aliases(aliases, {ref.node, ref.port}); };
    for (auto& n : out_.nodes)
      for (auto& [_, ref] : n.inputs) resolve(ref);
    for (auto& m : out_.module_inputs) resolve(m.bound);
  }

  const LoadOptions& options_;
  std::vector<Diagnostic>& diags_;
  GraphDecl& out_;
  std::set<std::string> seen_ids_;
  std::set<std::string> told_;  ///< sinks the load options point somewhere
  /// (node, parameter) a command-line option such as --output set, and that option
  std::map<std::pair<std::string, std::string>, std::string> set_by_option_;
  std::size_t elements_ = 0;    ///< node entries and subgraph instances read so far
  std::vector<std::string> include_stack_;
};

}  // namespace

namespace {

constexpr int kMaxYamlNesting = 100;  ///< flow collections ([ and {) inside each other
constexpr std::uintmax_t kMaxYamlBytes = std::uintmax_t{16} << 20;

// Where flow collections nest deeper than kMaxYamlNesting (yaml-cpp recurses
// once per level: 100 000 '[' would exhaust the stack or fail as "bad file").
// Quoted scalars and comments are skipped.
std::optional<SourceLocation> too_deep(const std::string& text, const std::string& file) {
  int depth = 0, line = 1, column = 0;
  char quote = 0;
  bool comment = false;
  char prev = '\n';
  for (const char ch : text) {
    ++column;
    if (ch == '\n') {
      ++line, column = 0, comment = false;
      if (quote == 0) prev = ch;
      continue;
    }
    if (comment) continue;
    if (quote != 0) {
      if (ch == quote) quote = 0;
      continue;
    }
    if (ch == '#' && (prev == ' ' || prev == '\t' || prev == '\n')) {
      comment = true;
    } else if (ch == '"' || (ch == '\'' && (prev == ' ' || prev == '[' || prev == '{' ||
                                             prev == ',' || prev == ':' || prev == '\n'))) {
      quote = ch;
    } else if (ch == '[' || ch == '{') {
      if (++depth > kMaxYamlNesting) return SourceLocation{file, line, column};
    } else if ((ch == ']' || ch == '}') && depth > 0) {
      --depth;
    }
    prev = ch;
  }
  return std::nullopt;
}

}  // namespace

std::optional<YAML::Node> parse_yaml(const std::string& file, std::vector<Diagnostic>& diagnostics,
                                     const std::string& node, const std::string* text) {
  std::string content;
  if (text == nullptr) {
    auto cannot_read = [&](const std::string& why) -> std::optional<YAML::Node> {
      diagnostics.push_back({SourceLocation{file, 0, 0}, node, "cannot read: " + why});
      return std::nullopt;
    };
    std::error_code ec;
    if (fs::is_directory(file, ec)) return cannot_read("it is a folder");
    // A device or FIFO (/dev/zero, /dev/stdin) would be read forever; a YAML
    // file past kMaxYamlBytes is not a graph, scene or camera description.
    if (fs::exists(file, ec) && !fs::is_regular_file(file, ec))
      return cannot_read("not a regular file (a device, FIFO or socket)");
    if (const auto bytes = fs::file_size(file, ec); !ec && bytes > kMaxYamlBytes)
      return cannot_read(fmt::format("{} bytes, more than a YAML file's limit of {} MB", bytes,
                                     kMaxYamlBytes >> 20));
    std::ifstream in(file, std::ios::binary);
    if (in) content.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!in.is_open() || in.bad()) return cannot_read(std::strerror(errno));
    text = &content;
  }
  if (const auto at = too_deep(*text, file)) {
    diagnostics.push_back({*at, node,
                           fmt::format("'[' and '{{' nest more than {} deep here (a YAML file's "
                                       "limit in graspflow)",
                                       kMaxYamlNesting)});
    return std::nullopt;
  }
  try {
    return YAML::Load(*text);
  } catch (const YAML::ParserException& e) {
    diagnostics.push_back({SourceLocation{file, e.mark.line + 1, e.mark.column + 1}, node,
                           "YAML syntax error: " + e.msg});
  } catch (const std::exception& e) {
    diagnostics.push_back({SourceLocation{file, 0, 0}, node, std::string("cannot read: ") + e.what()});
  }
  return std::nullopt;
}

PortRef follow_aliases(const std::map<PortRef, PortRef>& aliases, PortRef at) {
  for (std::size_t depth = 0; depth <= aliases.size(); ++depth) {  // a chain visits each alias once
    auto next = aliases.find(at);
    if (next == aliases.end()) break;
    at = next->second;
  }
  return at;
}

GraphDecl read_graph(const YAML::Node& root, const std::string& file, const LoadOptions& options,
                     std::vector<Diagnostic>& diagnostics) {
  GraphDecl out;
  out.file = file;
  Reader reader(options, diagnostics, out);
  reader.read_main(root, file);
  reader.apply_options();
  return out;
}

}  // namespace graspflow::detail

namespace graspflow {

Override Override::parse(const std::string& text) {
  const auto eq = text.find('=');
  const auto dot = text.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 ||
      dot + 1 == eq)
    throw std::invalid_argument("--set '" + text + "': expected NODE.PARAM=VALUE");
  return Override{text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1),
                  text};
}

}  // namespace graspflow
