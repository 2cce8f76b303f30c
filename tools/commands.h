// The subcommands of the brickray tool. Each registers its options on the CLI11 app and
// returns the function that runs it once the command line has been parsed.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace brickray::tools {

using Command = std::function<int()>;

/// `brickray render`: one image of a volume, on the GPU or with the CPU reference.
Command addRenderCommand(CLI::App& app);

}  // namespace brickray::tools
