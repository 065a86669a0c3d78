// fires/launch/describe.hpp — asking a node executable for its interface (`EXE ARGS --describe`),
// the graph_file::Describer that `fires validate` and the launcher type-check graphs with.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fires/graph_file/graph_file.hpp"
#include "fires/runtime/interface.hpp"

namespace fires::launch {

/// Runs `EXE ARGS --describe` (5 s timeout) and parses its last stdout line. `args` are the node's
/// `args:`, which come before the runtime's own options when it runs too (a node whose interface
/// depends on them, such as `fires replay FILE`, describes itself as it will run). nullopt, with
/// one problem in `diag`, when the executable fails, times out or is not a FIRES node.
std::optional<runtime::NodeInterface> describe_executable(const std::string& exe, const std::vector<std::string>& args,
                                                          graph_file::Diagnostics& diag);

}  // namespace fires::launch
