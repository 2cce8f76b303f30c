// Viewer scripts name their input files (a .json transfer-function preset, a 2D transfer
// function) relative to the script, as a project file does, so that a script and its files
// can be moved together and run from any working directory; screenshots, outputs, stay
// relative to the working directory, like --output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <brickray/core/error.h>
#include <brickray/viewer/script.h>

#include "test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream(path) << text;
}

TEST(Script, InputFilesResolveBesideTheScript) {
    fs::path dir = fs::path(test::outputDir()) / "script" / "tour";
    fs::create_directories(dir);
    writeText(dir / "widgets.json",
              R"({"widgets": [{"value": [0.2, 0.6], "color": [1, 0.5, 0], "opacity": 0.3}]})");
    writeText(dir / "preset.json", R"({"RGBPoints": [-10, 0, 0, 1, 10, 1, 1, 0]})");
    writeText(dir / "script.json", R"({"actions": [{"tf2d": "widgets.json"},
        {"tf": "preset.json"}, {"tf": "ramp:0.2:0.8"}, {"screenshot": "shot.png"}]})");
    // The working directory is not the script's folder (ctest runs in the build tree).
    ASSERT_NE(fs::current_path(), dir);
    viewer::Script script = viewer::readScript((dir / "script.json").string());
    ASSERT_EQ(script.actions.size(), 4u);
    EXPECT_EQ(fs::path(*script.actions[0].tf2d), dir / "widgets.json");
    EXPECT_EQ(fs::path(*script.actions[1].tf), dir / "preset.json");
    EXPECT_EQ(*script.actions[2].tf, "ramp:0.2:0.8");      // a spec, not a file
    EXPECT_EQ(*script.actions[3].screenshot, "shot.png");  // an output: the caller's cwd
}

TEST(Script, AbsoluteInputsStayAndAMissingFileIsNamed) {
    fs::path dir = fs::path(test::outputDir()) / "script" / "abs";
    fs::create_directories(dir);
    fs::path widgets = fs::absolute(dir / "w.json");
    writeText(widgets,
              R"({"widgets": [{"value": [0.2, 0.6], "color": [1, 0.5, 0], "opacity": 0.3}]})");
    writeText(dir / "a.json", R"({"actions": [{"tf2d": ")" + widgets.string() + R"("}]})");
    EXPECT_EQ(fs::path(*viewer::readScript((dir / "a.json").string()).actions[0].tf2d), widgets);
    writeText(dir / "b.json", R"({"actions": [{"tf2d": "missing.json"}]})");
    try {
        viewer::readScript((dir / "b.json").string());
        FAIL() << "a missing tf2d file must be refused";
    } catch (const Error& e) {
        std::string what = e.what();
        EXPECT_NE(what.find((dir / "missing.json").string()), std::string::npos) << what;
        EXPECT_NE(what.find("action 0"), std::string::npos) << what;
    }
}

// A folder where a file is expected: the fuzzer found `{"tf2d": ""}`, which resolves to the
// script's own folder. libstdc++'s filebuf throws std::ios_base::failure when a read fails
// (EISDIR), and the JSON parser reads the streambuf directly, so the exception escaped every
// reader as something other than an Error and ended the viewer.
TEST(Script, AFolderWhereAFileIsExpectedIsAnErrorNamingIt) {
    fs::path dir = fs::path(test::outputDir()) / "script" / "folder";
    fs::create_directories(dir / "sub.json");
    const std::string actions[] = {R"({"tf2d": ""})", R"({"tf2d": "sub.json"})",
                                   R"({"tf": "sub.json"})"};
    for (const std::string& action : actions) {
        writeText(dir / "s.json", R"({"actions": [)" + action + "]}");
        try {
            viewer::readScript((dir / "s.json").string());
            ADD_FAILURE() << action << ": a folder must be refused";
        } catch (const Error& e) {
            std::string what = e.what();
            EXPECT_NE(what.find(dir.filename().string()), std::string::npos) << what;
            EXPECT_NE(what.find("action 0"), std::string::npos) << what;
        }
    }
    // The script itself given as a folder.
    EXPECT_THROW(viewer::readScript((dir / "sub.json").string()), Error);
}

}  // namespace
}  // namespace brickray
