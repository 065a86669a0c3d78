// meshviz --snapshot / --pick: no window, exit when done (cli.hpp).
#pragma once

#include "cli.hpp"

namespace fires::meshviz {

/// Runs the headless job; returns the exit code (0, 2 bad input, 1 internal failure) after
/// printing the result (or one sentence on stderr).
int run_headless(const Options& options);

}  // namespace fires::meshviz
