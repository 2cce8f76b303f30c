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

/// Opening a large volume allocates large buffers (the .brk index, the skip maps, and under
/// llvmpipe the GPU brick pool itself, in host memory), and where page faults are dear (this
/// virtual machine) faulting them in costs more than filling them. glibc backs its large chunks
/// with transparent huge pages only when told at start-up (the tunable glibc.malloc.hugetlb=1,
/// glibc 2.35 and later), so main() restarts `render`, `view` and `bench` once with it added
/// to GLIBC_TUNABLES (8192 wide: 4.8 s to the first image instead of 6.4), unless the tunable
/// is already set, BRICKRAY_HUGE_PAGES=0, or under a sanitizer (whose allocator ignores it).
/// Not `brick`: its peak RSS grew by 521 MiB with it. Returns only when it does not restart
/// (or exec fails).
void restartWithHugePages(int argc, char** argv);
/// Whether this process runs with glibc.malloc.hugetlb=1 (the streamed stats report it).
bool mallocHugePages();

}  // namespace brickray::tools
