// Errors that name the place: file:line:column, node id, what is valid.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace graspflow {

struct SourceLocation {
  std::string file;  ///< graph file, "<command line>" for --set, "<string>" for inline YAML
  int line = 0;      ///< 1-based; 0 when unknown
  int column = 0;    ///< 1-based; 0 when unknown
  std::string str() const;
};

struct Diagnostic {
  SourceLocation where;
  std::string node;  ///< node id the error belongs to, may be empty
  std::string message;
  /// "graphs/demo.yaml:12:7: node 'scale': unknown parameter 'facter' (did you mean 'factor'?)"
  std::string format() const;
};

/// Thrown by graph loading with every problem found, not only the first.
class GraphError : public std::runtime_error {
 public:
  explicit GraphError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// Closest candidate by edit distance, or "" when none is close enough.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);
/// "a, b, c"
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");

}  // namespace graspflow
