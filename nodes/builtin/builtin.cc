#include "builtin/builtin.h"

namespace graspflow::nodes {
// Referencing this from an executable keeps libgraspflow_nodes (and with it the
// static registrars of every built-in node) loaded even under --as-needed.
const char* builtin_library() { return "graspflow_nodes"; }
}  // namespace graspflow::nodes
