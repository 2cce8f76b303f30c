// brickray verify FILE.brk: every checksum, every apron, every region min/max and every level
// of detail, recomputed from the file alone (verifyBrkFile). A problem is an IoError naming the
// first bad brick, which main prints as one line with a non-zero exit.
#include <cstdio>
#include <memory>
#include <string>

#include <brickray/bricking/brk_file.h>

#include "commands.h"
#include "progress.h"

namespace brickray::tools {
namespace {

struct VerifyOptions {
    std::string path;
    bool quiet = false;
};

int run(const VerifyOptions& o) {
    ProgressBar bar("verifying", !o.quiet);
    BrkVerifyReport report =
        verifyBrkFile(o.path, [&bar](uint64_t done, uint64_t total) { bar.update(done, total); });
    bar.finish();
    std::printf(
        "%s: ok (%llu bricks, %s of payloads, %llu regions, %llu level-of-detail voxels checked)\n",
        o.path.c_str(), static_cast<unsigned long long>(report.bricks),
        formatBytes(report.payloadBytes).c_str(), static_cast<unsigned long long>(report.regions),
        static_cast<unsigned long long>(report.lodVoxels));
    return 0;
}

}  // namespace

Command addVerifyCommand(CLI::App& app) {
    auto o = std::make_shared<VerifyOptions>();
    CLI::App* cmd = app.add_subcommand(
        "verify", "Check a .brk file: checksums, aprons, region min/max, levels");
    cmd->add_option("FILE", o->path, "the .brk file")->required();
    cmd->add_flag("--quiet", o->quiet, "no progress bar");
    return [o] { return run(*o); };
}

}  // namespace brickray::tools
