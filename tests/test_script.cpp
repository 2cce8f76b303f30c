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

}  // namespace
}  // namespace brickray
