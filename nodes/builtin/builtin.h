#pragma once
namespace graspflow::nodes {
/// Call once (e.g. in main) to make sure the built-in node library is linked.
const char* builtin_library();
}  // namespace graspflow::nodes
