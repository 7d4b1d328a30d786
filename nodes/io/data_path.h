// Where config and data files are found, and the error for bad ones.
#pragma once

#include <string>

#include "graspflow/config.h"

namespace graspflow::sources {

/// A config or data file is missing or wrong (file:line:column in what()).
using ConfigError = graspflow::ConfigError;

/// Resolves a relative config path ("configs/scenes/x.yaml"): as given (from the
/// working directory), else under $GRASPFLOW_DATA_DIR, else under the source
/// tree and the installed share/graspflow folder this build knows of.
std::string resolve_data_path(const std::string& path);

/// Throws ConfigError when `resolved` (resolve_data_path(given)) does not
/// exist, listing every place that was searched. `what`: "scene", "camera".
void require_data_file(const std::string& given, const std::string& resolved, const std::string& what);

}  // namespace graspflow::sources
