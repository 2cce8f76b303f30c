// The GL foundation: headless context, shader loading with #include and file:line errors, and
// the agreement of C++ and GLSL on the shared layouts.
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <br_shared.h>
#include <brickray/core/error.h>
#include <brickray/core/shader.h>
#include <brickray/raycast/gpu_raycaster.h>

#include "test_util.h"

namespace brickray {
namespace {

using test::GlTest;

std::string writeShaderDir(const std::string& name,
                           const std::map<std::string, std::string>& files) {
    std::filesystem::path dir = std::filesystem::path(test::outputDir()) / ("shaders-" + name);
    std::filesystem::create_directories(dir);
    for (const auto& [file, text] : files) std::ofstream(dir / file) << text;
    return dir.string();
}

TEST_F(GlTest, ContextIsGl45) {
    std::string version = test::context().version();
    EXPECT_EQ(version.rfind("4.5", 0), 0u) << version;
    EXPECT_FALSE(test::context().renderer().empty());
}

TEST_F(GlTest, MissingShaderFileNamesTheFile) {
    ShaderLibrary lib(writeShaderDir("missing", {}));
    try {
        lib.compute("no_such_shader.comp");
        FAIL() << "expected ShaderError";
    } catch (const ShaderError& e) {
        EXPECT_NE(std::string(e.what()).find("no_such_shader.comp"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos) << e.what();
    }
}

TEST_F(GlTest, MissingIncludeNamesBothFiles) {
    ShaderLibrary lib(writeShaderDir("missing-include",
                                     {{"main.comp", "#include \"gone.glsl\"\nvoid main() {}\n"}}));
    try {
        lib.compute("main.comp");
        FAIL() << "expected ShaderError";
    } catch (const ShaderError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find("gone.glsl"), std::string::npos) << what;
        EXPECT_NE(what.find("main.comp:1"), std::string::npos) << what;
    }
}

TEST_F(GlTest, CompileErrorReportsFileAndLine) {
    ShaderLibrary lib(writeShaderDir(
        "broken",
        {
            {"main.comp",
             "layout(local_size_x = 1) in;\n#include \"helper.glsl\"\nvoid main() { helper(); }\n"},
            {"helper.glsl", "void helper() {\n    float x = undefined_symbol;\n}\n"},
        }));
    try {
        lib.compute("main.comp");
        FAIL() << "expected ShaderError";
    } catch (const ShaderError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find("helper.glsl:2"), std::string::npos) << what;
    }
}

TEST_F(GlTest, IncludedLinesKeepTheirNumbersAfterAnInclude) {
    ShaderLibrary lib(
        writeShaderDir("after-include", {
                                            {"main.comp",
                                             "layout(local_size_x = 1) in;\n#include "
                                             "\"ok.glsl\"\n\nvoid main() { int y = nope; }\n"},
                                            {"ok.glsl", "int ok() { return 1; }\n"},
                                        }));
    try {
        lib.compute("main.comp");
        FAIL() << "expected ShaderError";
    } catch (const ShaderError& e) {
        EXPECT_NE(std::string(e.what()).find("main.comp:4"), std::string::npos) << e.what();
    }
}

TEST_F(GlTest, LinesAfterAnInactiveIncludeKeepTheirNumbers) {
    ShaderLibrary lib(writeShaderDir(
        "inactive",
        {
            {"main.comp",
             "layout(local_size_x = 1) in;\n#if 0\n#include \"big.glsl\"\n#endif\nvoid main() { "
             "int y = nope; }\n"},
            {"big.glsl", "int a() { return 1; }\nint b() { return 2; }\nint c() { return 3; }\n"},
        }));
    try {
        lib.compute("main.comp");
        FAIL() << "expected ShaderError";
    } catch (const ShaderError& e) {
        EXPECT_NE(std::string(e.what()).find("main.comp:5"), std::string::npos) << e.what();
    }
}

TEST_F(GlTest, EveryProjectShaderCompiles) {
    ShaderLibrary lib;
    // Every variant the ray caster can ask for.
    for (bool dense : {false, true})
        for (Interpolation interp :
             {Interpolation::Linear, Interpolation::Nearest, Interpolation::LinearExact})
            for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip})
                for (SkipMethod method : {SkipMethod::None, SkipMethod::Bricks,
                                          SkipMethod::Occupancy, SkipMethod::Chebyshev,
                                          SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified})
                    for (bool countEmpty : {false, true})
                        for (bool tf2d : {false, true})
                            for (bool lod : {false, true}) {
                                if (dense && (method != SkipMethod::None || countEmpty || lod))
                                    continue;
                                // The 2D table is DVR only and has no voxel classification.
                                if (tf2d && (mode != RenderMode::Dvr ||
                                             method == SkipMethod::VoxelClassified))
                                    continue;
                                RenderSettings s;
                                s.interpolation = interp;
                                s.mode = mode;
                                s.method = method;
                                s.countEmptySamples = countEmpty;
                                if (tf2d) s.transferFunction2D = TransferFunction2D{};
                                EXPECT_NO_THROW(lib.compute(
                                    "raycast.comp", GpuRaycaster::variantDefines(dense, s, lod)))
                                    << dense << " " << int(interp) << " " << int(mode) << " "
                                    << int(method) << " " << tf2d << " " << lod;
                            }
    for (const char* dense : {"0", "1"})
        for (const char* interp : {"0", "1", "2"})
            EXPECT_NO_THROW(lib.compute("test_sample_probe.comp",
                                        {{"BR_DENSE", dense}, {"BR_INTERP", interp}}));
    for (const char* name :
         {"test_params_roundtrip.comp", "test_page_lookup.comp", "skip_occupancy.comp",
          "skip_distance.comp", "skip_brick_occupancy.comp", "skip_voxel_occupancy.comp"})
        EXPECT_NO_THROW(lib.compute(name)) << name;
}

TEST(SharedLayout, HostOffsets) {
    using shared::BrRenderParams;
    static_assert(offsetof(BrRenderParams, camForward) == 0);
    static_assert(offsetof(BrRenderParams, eyeBox) == 48);
    static_assert(offsetof(BrRenderParams, imageSize) == 128);
    static_assert(offsetof(BrRenderParams, gridDims) == 176);
    static_assert(offsetof(BrRenderParams, skip) == 192);
    static_assert(offsetof(BrRenderParams, octantStride) == 224);
    static_assert(offsetof(BrRenderParams, modeParams) == 240);
    static_assert(offsetof(BrRenderParams, residency) == 272);
    static_assert(offsetof(BrRenderParams, lodParams) == 304);
    static_assert(offsetof(BrRenderParams, levelGrid) == 320);
    static_assert(offsetof(BrRenderParams, levelDims) == 320 + 16 * shared::BR_MAX_LEVELS);
    static_assert(offsetof(BrRenderParams, levelRegions) == 320 + 32 * shared::BR_MAX_LEVELS);
    static_assert(offsetof(BrRenderParams, partLo) == 320 + 48 * shared::BR_MAX_LEVELS);
    static_assert(offsetof(BrRenderParams, partHi) == 336 + 48 * shared::BR_MAX_LEVELS);
    static_assert(offsetof(BrRenderParams, adaptive) == 352 + 48 * shared::BR_MAX_LEVELS);
    static_assert(sizeof(BrRenderParams) == 368 + 48 * shared::BR_MAX_LEVELS);
    SUCCEED();
}

TEST_F(GlTest, SharedLayoutRoundTripsThroughTheGpu) {
    using shared::BrRenderParams;
    BrRenderParams in{};
    float* f = reinterpret_cast<float*>(&in);
    int32_t* n = reinterpret_cast<int32_t*>(&in);
    // Words 0-31, 60-67, 76-79 and the last 12 (partLo, partHi, adaptive) are vec4 members;
    // 32-59, 68-75 and 80 on (the level arrays) ivec4 members.
    int words = int(sizeof in / 4);
    for (int i = 0; i < words; ++i)
        if (i < 32 || (i >= 60 && i < 68) || (i >= 76 && i < 80) || i >= words - 12)
            f[i] = 0.25f * float(i) - 3.0f;
        else
            n[i] = 1000 * i - 7;
    gl::Buffer params(sizeof in, &in);
    gl::Buffer out(sizeof(BrRenderParams) + 16 + 3 * sizeof(glm::vec4));
    params.bindUniform(shared::BR_BIND_PARAMS);
    out.bindStorage(shared::BR_BIND_DEBUG);
    ShaderLibrary().compute("test_params_roundtrip.comp").dispatch({1, 1, 1});
    BrRenderParams copy{};
    out.download(0, sizeof copy, &copy);
    EXPECT_EQ(std::memcmp(&in, &copy, sizeof copy), 0);
    uint32_t constants[4];
    out.download(sizeof copy, sizeof constants, constants);
    EXPECT_EQ(constants[0], shared::BR_PAGE_RESIDENT << shared::BR_PAGE_KIND_SHIFT);
    EXPECT_EQ(constants[1], uint32_t(shared::BR_STAT_LANES));
    // The page-entry helpers of br_shared.h encode and decode alike in GLSL and C++.
    EXPECT_EQ(constants[2], PageTable::residentEntry({5, 1023, 77}));
    EXPECT_EQ(shared::br_entryKind(constants[2]), shared::BR_PAGE_RESIDENT);
    EXPECT_EQ(shared::br_entrySlot(constants[2]), glm::uvec3(5, 1023, 77));
    EXPECT_EQ(constants[3], 5u + 1024u * (1023u + 1024u * 77u));
    // The real constants: GLSL's floats are the host's doubles rounded to float (the literal's
    // float), and the headlight agrees within float precision.
    glm::vec4 reals[3];
    out.download(sizeof copy + sizeof constants, sizeof reals, reals);
    using namespace shared;
    EXPECT_EQ(reals[0], glm::vec4(float(BR_SHADE_AMBIENT), float(BR_SHADE_DIFFUSE),
                                  float(BR_SHADE_SPECULAR), float(BR_SHADE_EXPONENT)));
    EXPECT_EQ(reals[0], glm::vec4(0.15f, 0.75f, 0.25f, 32.0f));
    EXPECT_EQ(reals[1], glm::vec4(float(BR_HEADLIGHT_UP), float(BR_HEADLIGHT_RIGHT),
                                  float(BR_GRADIENT_OFFSET), BR_OCCUPANCY_MARGIN));
    glm::dvec3 light = br_headlight(glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0), glm::dvec3(1, 0, 0));
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(reals[2][a], light[a], 1e-6) << a;
}

TEST(SharedLayout, PageEntriesRoundTrip) {
    using namespace shared;
    for (uint32_t id : {0u, 1u, 123456u, BR_MISSING_ID_MASK})
        for (bool bad : {false, true}) {
            uint32_t e = PageTable::missingEntry(id, bad);
            EXPECT_EQ(br_entryKind(e), BR_PAGE_MISSING);
            EXPECT_EQ(br_missingId(br_entryPayload(e)), id);
            EXPECT_EQ(br_missingIsBad(br_entryPayload(e)), bad);
        }
    EXPECT_EQ(br_entryKind(PageTable::constantEntry(77)), BR_PAGE_CONSTANT);
    EXPECT_EQ(br_entryPayload(PageTable::constantEntry(77)), 77u);
    EXPECT_EQ(br_entryKind(PageTable::emptyEntry()), BR_PAGE_EMPTY);
    for (glm::ivec3 s : {glm::ivec3(0), glm::ivec3(1023), glm::ivec3(3, 700, 12)})
        EXPECT_EQ(br_entrySlot(PageTable::residentEntry(s)), glm::uvec3(s));
    // A directory entry: a stored block's atlas coordinates, or a uniform Empty or Constant entry.
    for (glm::uvec3 b : {glm::uvec3(0), glm::uvec3(1023), glm::uvec3(3, 700, 12)}) {
        EXPECT_TRUE(br_dirIsBlock(br_encodeDirBlock(b)));
        EXPECT_EQ(br_dirBlock(br_encodeDirBlock(b)), b);
    }
    EXPECT_FALSE(br_dirIsBlock(PageTable::constantEntry(BR_PAGE_PAYLOAD_MASK)));
    EXPECT_FALSE(br_dirIsBlock(PageTable::emptyEntry()));
}

}  // namespace
}  // namespace brickray
