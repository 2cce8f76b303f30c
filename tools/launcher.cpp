// brickray: the launcher. It starts the tool (brickray-tool, beside it) with glibc's malloc
// backed by transparent huge pages for the commands that render, which glibc reads only at
// process start (GLIBC_TUNABLES). The tool would otherwise restart itself to get them, and
// each start of the tool costs about 0.3 s here: it loads 273 shared libraries, 260 of them
// OpenImageIO's. The launcher links none of them, so the restart costs an exec, not a start.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

constexpr const char* kHugeTunable = "glibc.malloc.hugetlb=1";

/// The tool's path: this executable's folder + "brickray-tool".
std::string toolPath() {
    char self[PATH_MAX];
    ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return "brickray-tool";
    std::string path(self, size_t(n));
    size_t slash = path.rfind('/');
    return (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) +
           "brickray-tool";
}

/// The tunable the tool's restartWithHugePages would add (tools/main.cpp), on the same terms.
void addHugePages(int argc, char** argv) {
#if !BRICKRAY_LAUNCHER_HUGE_PAGES
    (void)argc;
    (void)argv;
#else
    if (argc < 2) return;
    const char* command = argv[1];
    if (std::strcmp(command, "render") != 0 && std::strcmp(command, "view") != 0 &&
        std::strcmp(command, "bench") != 0)
        return;
    const char* setting = std::getenv("BRICKRAY_HUGE_PAGES");
    if (setting && std::strcmp(setting, "0") == 0) return;
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    std::string t = tunables ? tunables : "";
    if (t.find("glibc.malloc.hugetlb") != std::string::npos) return;  // the user's own choice
    t += (t.empty() ? "" : ":") + std::string(kHugeTunable);
    ::setenv("GLIBC_TUNABLES", t.c_str(), 1);
#endif
}

}  // namespace

int main(int argc, char** argv) {
    addHugePages(argc, argv);
    std::string tool = toolPath();
    ::execv(tool.c_str(), argv);
    std::fprintf(stderr, "brickray: cannot run %s: %s\n", tool.c_str(), std::strerror(errno));
    return 127;
}
