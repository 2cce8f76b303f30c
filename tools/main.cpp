// brickray: the command-line tool. Library code throws brickray::Error for bad input; this is
// the one place that turns it into a single line on stderr and a non-zero exit.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <string>

#include <brickray/core/error.h>
#include <brickray/core/version.h>

#if BRICKRAY_HAVE_MPI
#include <brickray/distributed/mpi_render.h>
#endif

#include "commands.h"

namespace brickray::tools {

namespace {
constexpr const char* kHugeTunable = "glibc.malloc.hugetlb=1";

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif
}  // namespace

bool mallocHugePages() {
    const char* t = std::getenv("GLIBC_TUNABLES");
    return t && std::strstr(t, kHugeTunable) != nullptr;
}

void restartWithHugePages(int argc, char** argv) {
    if (kSanitized || argc < 2) return;
    // Rendering only: `brick` at 8192 wide peaked 521 MiB higher with it (freed huge pages
    // return to the system less readily), for no gain in time.
    const std::string command = argv[1];
    if (command != "render" && command != "view" && command != "bench") return;
    const char* setting = std::getenv("BRICKRAY_HUGE_PAGES");
    if (setting && std::strcmp(setting, "0") == 0) return;
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    std::string t = tunables ? tunables : "";
    if (t.find("glibc.malloc.hugetlb") != std::string::npos) return;  // the user's own choice
    t += (t.empty() ? "" : ":") + std::string(kHugeTunable);
    if (::setenv("GLIBC_TUNABLES", t.c_str(), 1) != 0) return;
    ::execv("/proc/self/exe", argv);
    // exec failed: carry on as started, and do not claim the tunable.
    if (tunables)
        ::setenv("GLIBC_TUNABLES", tunables, 1);
    else
        ::unsetenv("GLIBC_TUNABLES");
}

}  // namespace brickray::tools

int main(int argc, char** argv) {
    brickray::tools::restartWithHugePages(argc, argv);
    CLI::App app{"brickray: a sparse, bricked, out-of-core volume renderer"};
    app.set_version_flag("--version", std::string("brickray ") + brickray::version());
    app.require_subcommand(1);
    std::map<std::string, brickray::tools::Command> commands = {
        {"render", brickray::tools::addRenderCommand(app)},
        {"brick", brickray::tools::addBrickCommand(app)},
        {"info", brickray::tools::addInfoCommand(app)},
        {"verify", brickray::tools::addVerifyCommand(app)},
        {"view", brickray::tools::addViewCommand(app)},
        {"bench", brickray::tools::addBenchCommand(app)}};
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "brickray: error: %s (see brickray --help)\n", e.what());
        return 2;
    }
#if BRICKRAY_HAVE_MPI
    // Under mpirun: MPI for the life of the command; an error on any rank ends the whole job
    // (the others would otherwise wait for its part forever).
    brickray::MpiSession mpi(argc, argv);
    auto fail = [](int code) {
        if (brickray::MpiSession::size() > 1) brickray::MpiSession::abort(code);
        return code;
    };
#else
    auto fail = [](int code) { return code; };
#endif
    try {
        for (CLI::App* sub : app.get_subcommands()) {
#if BRICKRAY_HAVE_MPI
            // Every rank would do the whole of any other command (brick: N writers of one file).
            if (brickray::MpiSession::size() > 1 && sub->get_name() != "render")
                throw brickray::InputError("brickray " + sub->get_name() +
                                           " runs as one process: under mpirun only render is "
                                           "distributed (distributed bricking is not built yet)");
#endif
            return commands.at(sub->get_name())();
        }
    } catch (const brickray::Error& e) {
        std::fprintf(stderr, "brickray: error: %s\n", e.what());
        return fail(1);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "brickray: internal error: %s\n", e.what());
        return fail(3);
    }
    return 0;
}
