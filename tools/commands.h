// The subcommands of the brickray tool. Each registers its options on the CLI11 app and
// returns the function that runs it once the command line has been parsed.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace brickray::tools {

using Command = std::function<int()>;

/// `brickray render`: one image of a volume, on the GPU or with the CPU reference.
Command addRenderCommand(CLI::App& app);
/// `brickray brick`: brick a volume, slab by slab, into a .brk file with levels of detail.
Command addBrickCommand(CLI::App& app);
/// `brickray info`: describe a .brk file.
Command addInfoCommand(CLI::App& app);
/// `brickray view`: the interactive viewer (GLFW window, Dear ImGui panel, scripts).
Command addViewCommand(CLI::App& app);
/// `brickray bench`: benchmarks that write CSV (bench.h: one function per benchmark).
Command addBenchCommand(CLI::App& app);
/// `brickray verify`: check every checksum, apron, region and level of a .brk file.
Command addVerifyCommand(CLI::App& app);

}  // namespace brickray::tools
