// brickray: the command-line tool. Library code throws brickray::Error for bad input; this is
// the one place that turns it into a single line on stderr and a non-zero exit.
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include <brickray/core/error.h>
#include <brickray/core/version.h>

#include "commands.h"

int main(int argc, char** argv) {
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
    try {
        for (CLI::App* sub : app.get_subcommands()) return commands.at(sub->get_name())();
    } catch (const brickray::Error& e) {
        std::fprintf(stderr, "brickray: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "brickray: internal error: %s\n", e.what());
        return 3;
    }
    return 0;
}
