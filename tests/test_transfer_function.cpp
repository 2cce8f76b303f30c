/// Tests of TransferFunction against values that follow from the specification by hand:
/// inline forms at their control points, preset normalisation, errors, and exact round trips.
#include <brickray/core/transfer_function.h>

#include <sys/stat.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <brickray/core/error.h>

namespace brickray {
namespace {

constexpr double kEps = 1e-12;

/// A path in the test temp dir, unique per test so parallel test processes do not collide.
std::string tempPath(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return ::testing::TempDir() + "brickray_tf_" + info->name() + "_" + name;
}

std::string writeFile(const std::string& name, const std::string& text) {
    const std::string path = tempPath(name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

/// The IoError message of `load(path)`, or a test failure when it throws none.
std::string ioErrorOf(const std::string& path) {
    try {
        TransferFunction::readParaViewPreset(path);
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), path);
        return e.what();
    }
    ADD_FAILURE() << "no IoError for " << path;
    return {};
}

double alphaAt(const TransferFunction& tf, double x) {
    return tf.evaluate(x).a;
}

TEST(TransferFunction, RampIsZeroAtLoOneAtHiHalfMidway) {
    const TransferFunction tf = TransferFunction::parse("ramp:0.2:0.6");
    EXPECT_NEAR(alphaAt(tf, 0.0), 0.0, kEps);
    EXPECT_NEAR(alphaAt(tf, 0.2), 0.0, kEps);
    EXPECT_NEAR(alphaAt(tf, 0.4), 0.5, kEps);
    EXPECT_NEAR(alphaAt(tf, 0.6), 1.0, kEps);
    EXPECT_NEAR(alphaAt(tf, 1.0), 1.0, kEps);
    EXPECT_FALSE(tf.hasRange());
}

TEST(TransferFunction, InlineColourIsGreyToWhite) {
    const TransferFunction tf = TransferFunction::parse("ramp:0.2:0.6");
    EXPECT_NEAR(tf.evaluate(0.0).r, 0.3, kEps);
    EXPECT_NEAR(tf.evaluate(0.5).g, 0.65, kEps);
    EXPECT_NEAR(tf.evaluate(1.0).b, 1.0, kEps);
}

TEST(TransferFunction, RampBeyondTheDomainIsClippedKeepingItsSlope) {
    const TransferFunction tf = TransferFunction::parse("ramp:-0.5:0.5");
    EXPECT_NEAR(alphaAt(tf, 0.0), 0.5, kEps);
    EXPECT_NEAR(alphaAt(tf, 0.25), 0.75, kEps);
    EXPECT_NEAR(alphaAt(tf, 0.5), 1.0, kEps);
}

TEST(TransferFunction, BandIsOneInsideZeroOutside) {
    const TransferFunction tf = TransferFunction::parse("band:0.4:0.6");
    for (double x : {0.4, 0.45, 0.5, 0.6}) EXPECT_NEAR(alphaAt(tf, x), 1.0, kEps) << x;
    for (double x : {0.0, 0.3, 0.4 - 1.0 / 64, 0.6 + 1.0 / 64, 0.7, 1.0})
        EXPECT_NEAR(alphaAt(tf, x), 0.0, kEps) << x;
    EXPECT_NEAR(alphaAt(tf, 0.6 + 1.0 / 128), 0.5, kEps);
}

TEST(TransferFunction, BandTouchingTheDomainEdgesStaysOpaqueThere) {
    const TransferFunction tf = TransferFunction::parse("band:0:1");
    EXPECT_NEAR(alphaAt(tf, 0.0), 1.0, kEps);
    EXPECT_NEAR(alphaAt(tf, 1.0), 1.0, kEps);
    for (size_t i = 1; i < tf.opacities.size(); ++i)
        EXPECT_LT(tf.opacities[i - 1].x, tf.opacities[i].x);
}

TEST(TransferFunction, PointsAreSortedAndInterpolated) {
    const TransferFunction tf = TransferFunction::parse("points:1,1;0,0;0.5,0.2");
    ASSERT_EQ(tf.opacities.size(), 3u);
    EXPECT_EQ(tf.opacities[1].x, 0.5);
    EXPECT_NEAR(alphaAt(tf, 0.25), 0.1, kEps);
    EXPECT_NEAR(alphaAt(tf, 0.75), 0.6, kEps);
}

TEST(TransferFunction, EvaluateClampsX) {
    const TransferFunction tf = TransferFunction::parse("points:0.2,0.3;0.8,0.9");
    EXPECT_EQ(tf.evaluate(-5.0), tf.evaluate(0.0));
    EXPECT_EQ(tf.evaluate(7.0), tf.evaluate(1.0));
    EXPECT_NEAR(alphaAt(tf, 0.0), 0.3, kEps);
    EXPECT_NEAR(alphaAt(tf, 1.0), 0.9, kEps);
}

TEST(TransferFunction, RangeSuffixIsParsed) {
    const TransferFunction tf = TransferFunction::parse("ramp:0.2:0.6@0,255");
    EXPECT_TRUE(tf.hasRange());
    EXPECT_EQ(tf.rangeLo, 0.0);
    EXPECT_EQ(tf.rangeHi, 255.0);
    EXPECT_NEAR(alphaAt(tf, 0.4), 0.5, kEps);
    const TransferFunction bone = TransferFunction::parse("bone@-1000,3000");
    EXPECT_EQ(bone.rangeLo, -1000.0);
    EXPECT_EQ(bone.rangeHi, 3000.0);
}

TEST(TransferFunction, BuiltInsHaveTheirDocumentedOpacity) {
    const TransferFunction def = TransferFunction::parse("default");
    EXPECT_EQ(alphaAt(def, 0.1), 0.0);
    EXPECT_NEAR(alphaAt(def, 1.0), 0.6, kEps);
    const TransferFunction bone = TransferFunction::parse("bone");
    EXPECT_EQ(alphaAt(bone, 0.5), 0.0);
    EXPECT_NEAR(alphaAt(bone, 0.8), 0.9, kEps);
    const TransferFunction vessels = TransferFunction::parse("vessels");
    EXPECT_EQ(alphaAt(vessels, 0.3), 0.0);
    EXPECT_NEAR(alphaAt(vessels, 0.6), 0.8, kEps);
    EXPECT_GT(vessels.evaluate(0.6).r, vessels.evaluate(0.6).g);
}

TEST(TransferFunction, BadSpecsThrowInputError) {
    for (const char* spec : {"ramp:0.6:0.2",
                             "ramp:a:b",
                             "ramp:0.2",
                             "ramp:0.2:0.4:0.6",
                             "ramp:nan:1",
                             "ramp:0:inf",
                             "sigmoid:0:1",
                             "",
                             "ramp",
                             "band:0.6:0.4",
                             "points:",
                             "points:0.5",
                             "points:2,0.5",
                             "points:0.5,-1",
                             "points:0,0;",
                             "ramp:0.2:0.6@5,1",
                             "ramp:0.2:0.6@1,1",
                             "ramp:0.2:0.6@x,1",
                             "default@0",
                             "@0,1"})
        EXPECT_THROW(TransferFunction::parse(spec), InputError) << spec;
}

TEST(TransferFunction, UnknownFormMessageListsTheAcceptedForms) {
    try {
        TransferFunction::parse("sigmoid:0:1");
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("sigmoid:0:1"), std::string::npos) << message;
        EXPECT_NE(message.find("ramp:LO:HI"), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

TEST(TransferFunction, ParaViewPresetIsNormalisedByItsOwnRange) {
    const std::string path = writeFile("ct.json", R"({
        "Name": "ct", "ColorSpace": "RGB",
        "RGBPoints": [-1000, 0, 0, 0,  1000, 1, 0, 0,  3000, 1, 1, 1],
        "Points": [-1000, 0, 0.5, 0,  3000, 1, 0.5, 0]})");
    const TransferFunction tf = TransferFunction::readParaViewPreset(path);
    ASSERT_EQ(tf.colors.size(), 3u);
    EXPECT_EQ(tf.colors[0].x, 0.0);
    EXPECT_EQ(tf.colors[1].x, 0.5);
    EXPECT_EQ(tf.colors[2].x, 1.0);
    EXPECT_NEAR(tf.evaluate(0.25).r, 0.5, kEps);
    EXPECT_EQ(tf.evaluate(0.5), glm::dvec4(1.0, 0.0, 0.0, 0.5));
    EXPECT_FALSE(tf.hasRange());
}

TEST(TransferFunction, PresetWithoutPointsRampsOpacityOverTheDomain) {
    const std::string path =
        writeFile("nopoints.json", R"({"RGBPoints": [10, 0, 0, 0, 20, 1, 1, 1]})");
    const TransferFunction tf = TransferFunction::readParaViewPreset(path);
    EXPECT_EQ(alphaAt(tf, 0.0), 0.0);
    EXPECT_NEAR(alphaAt(tf, 0.5), 0.5, kEps);
    EXPECT_EQ(alphaAt(tf, 1.0), 1.0);
}

TEST(TransferFunction, PresetArrayTakesTheFirstObjectWithRGBPoints) {
    const std::string path = writeFile("array.json", R"([
        {"Name": "no points here"},
        {"Name": "first", "RGBPoints": [0, 0, 0, 1, 1, 0, 0, 1]},
        {"Name": "second", "RGBPoints": [0, 1, 0, 0, 1, 1, 0, 0]}])");
    const TransferFunction tf = TransferFunction::parse(path);
    EXPECT_EQ(tf.evaluate(0.5), glm::dvec4(0.0, 0.0, 1.0, 0.5));
}

TEST(TransferFunction, DegeneratePresetRangeMapsEveryPointToZero) {
    const std::string path = writeFile("single.json", R"({"RGBPoints": [42, 0.2, 0.4, 0.6]})");
    const TransferFunction tf = TransferFunction::readParaViewPreset(path);
    ASSERT_EQ(tf.colors.size(), 1u);
    EXPECT_EQ(tf.colors[0].x, 0.0);
    EXPECT_EQ(tf.evaluate(0.7), glm::dvec4(0.2, 0.4, 0.6, 0.7));
}

TEST(TransferFunction, MissingPresetThrowsIoErrorNamingThePath) {
    const std::string path = tempPath("does_not_exist.json");
    EXPECT_NE(ioErrorOf(path).find(path), std::string::npos);
    EXPECT_THROW(TransferFunction::parse(path), IoError);
}

TEST(TransferFunction, AFolderNamedLikeAPresetThrowsIoErrorNamingThePath) {
    const std::string path = tempPath("folder_preset.json");
    std::filesystem::create_directories(path);
    EXPECT_NE(ioErrorOf(path).find(path), std::string::npos);
}

TEST(TransferFunction, ADeviceOrAnEndlessPipeAsAPresetIsRefusedNamingIt) {
    // `--tf /dev/zero` read without end: a device is refused before a byte is read, and a pipe
    // (allowed: `--tf <(...)`) stops at the cap with an error, never a preset of gigabytes.
    std::string message = ioErrorOf("/dev/zero");
    EXPECT_NE(message.find("/dev/zero"), std::string::npos) << message;
    EXPECT_NE(message.find("device"), std::string::npos) << message;
    const std::string fifo = tempPath("endless.json");
    std::filesystem::remove(fifo);
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    std::thread writer([&] {
        FILE* f = std::fopen(fifo.c_str(), "wb");
        if (!f) return;
        std::vector<char> block(1 << 20, ' ');
        // Writes until the reader has closed its end (EPIPE; SIGPIPE ignored below).
        for (int n = 0; n < 2 * 64 + 8; ++n)  // twice the 64 MiB cap
            if (std::fwrite(block.data(), 1, block.size(), f) != block.size()) break;
        std::fclose(f);
    });
    struct sigaction ignore = {}, old = {};
    ignore.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ignore, &old);
    message = ioErrorOf(fifo);
    writer.join();
    sigaction(SIGPIPE, &old, nullptr);
    EXPECT_NE(message.find(fifo), std::string::npos) << message;
    EXPECT_NE(message.find("longer than 64 MiB"), std::string::npos) << message;
    std::filesystem::remove(fifo);
}

TEST(TransferFunction, InvalidJsonThrowsIoErrorNamingThePath) {
    const std::string path = writeFile("broken.json", R"({"RGBPoints": [0, 0, 0,)");
    const std::string message = ioErrorOf(path);
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("invalid JSON"), std::string::npos) << message;
}

TEST(TransferFunction, MalformedPresetsThrowIoErrorNamingThePath) {
    const char* bodies[] = {
        R"({"Name": "no RGBPoints"})",
        R"([{"Name": "no RGBPoints either"}])",
        R"(42)",
        R"({"RGBPoints": []})",
        R"({"RGBPoints": [0, 0, 0, 0, 1]})",
        R"({"RGBPoints": [0, 0, "red", 0]})",
        R"({"RGBPoints": {"x": 0}})",
        R"({"RGBPoints": [0, 0, 1.5, 0]})",
        R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 0.5, 0.5]})",
        R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 2, 0.5, 0]})",
        R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, null, 0.5, 0]})",
    };
    int index = 0;
    for (const char* body : bodies) {
        const std::string path = writeFile("bad" + std::to_string(index++) + ".json", body);
        const std::string message = ioErrorOf(path);
        EXPECT_NE(message.find(path), std::string::npos) << body << " -> " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

TEST(TransferFunction, WriteThenReadGivesAnIdenticalTable) {
    for (const char* spec :
         {"default", "bone", "vessels", "band:0:0.3", "points:0.2,0.1;0.7,0.9"}) {
        const TransferFunction tf = TransferFunction::parse(spec);
        const std::string path = tempPath("roundtrip.json");
        tf.writeParaViewPreset(path, spec);
        EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
        EXPECT_EQ(TransferFunction::readParaViewPreset(path).sampleTable(), tf.sampleTable())
            << spec;
    }
}

TEST(TransferFunction, LoadSaveLoadGivesIdenticalPoints) {
    const std::string path = writeFile("source.json", R"([{"Name": "odd",
        "RGBPoints": [-1000, 0.1, 0.2, 0.3,  123.456, 0.7, 0.1, 0.9,  3000, 1, 1, 1],
        "Points": [-900, 0, 0.5, 0,  0.1, 0.33, 0.5, 0,  2999.9, 0.77, 0.5, 0]}])");
    const TransferFunction first = TransferFunction::readParaViewPreset(path);
    const std::string copy = tempPath("copy.json");
    first.writeParaViewPreset(copy, "odd");
    const TransferFunction second = TransferFunction::readParaViewPreset(copy);
    ASSERT_EQ(second.colors.size(), first.colors.size());
    ASSERT_EQ(second.opacities.size(), first.opacities.size());
    for (size_t i = 0; i < first.colors.size(); ++i) {
        EXPECT_EQ(second.colors[i].x, first.colors[i].x);
        EXPECT_EQ(second.colors[i].rgb, first.colors[i].rgb);
    }
    for (size_t i = 0; i < first.opacities.size(); ++i) {
        EXPECT_EQ(second.opacities[i].x, first.opacities[i].x);
        EXPECT_EQ(second.opacities[i].alpha, first.opacities[i].alpha);
    }
    EXPECT_EQ(second.sampleTable(), first.sampleTable());
}

TEST(TransferFunction, HandBuiltFunctionNotSpanningTheDomainRoundTrips) {
    TransferFunction tf;
    tf.colors = {{0.25, {0.1, 0.2, 0.3}}, {0.75, {0.9, 0.8, 0.7}}};
    tf.opacities = {{0.3, 0.2}, {0.6, 0.4}};
    const std::string path = tempPath("hand.json");
    tf.writeParaViewPreset(path, "hand");
    EXPECT_EQ(TransferFunction::readParaViewPreset(path).sampleTable(), tf.sampleTable());
}

TEST(TransferFunction, WriteIntoAMissingFolderThrowsIoErrorNamingThePath) {
    const std::string path = tempPath("no_such_folder/preset.json");
    try {
        TransferFunction::parse("default").writeParaViewPreset(path, "default");
        FAIL() << "no IoError";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
}

TEST(TransferFunction, SampleTableMatchesEvaluateAtItsEnds) {
    const TransferFunction tf = TransferFunction::parse("default");
    const std::vector<glm::vec4> table = tf.sampleTable();
    ASSERT_EQ(table.size(), static_cast<size_t>(TransferFunction::kTableSize));
    EXPECT_EQ(table.front(), glm::vec4(tf.evaluate(0.0)));
    EXPECT_EQ(table.back(), glm::vec4(tf.evaluate(1.0)));
    const int mid = TransferFunction::kTableSize / 2;
    EXPECT_EQ(table[mid], glm::vec4(tf.evaluate(static_cast<double>(mid) /
                                                (TransferFunction::kTableSize - 1))));
}

}  // namespace
}  // namespace brickray
