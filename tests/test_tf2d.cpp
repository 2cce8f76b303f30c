// 2D transfer functions (value x gradient magnitude): JSON reading and its errors, the sampled
// table and its bilinear lookup, the GPU image against the reference, lossless skipping with
// the conservative occupancy (GPU == CPU exactly), and a demonstration that the gradient bound
// is what keeps high-gradient boundaries from being skipped.
#include <cmath>
#include <fstream>

#include <brickray/bricking/bricker.h>
#include <brickray/core/error.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>
#include <brickray/raycast/transfer_function_2d.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::Scene;

std::string writeJson(const std::string& name, const std::string& text) {
    std::string path = test::outputDir() + "/" + name + ".json";
    std::ofstream(path) << text;
    return path;
}

/// Boundaries of any value with a gradient magnitude of at least 20 data units per voxel.
const char* kBoundaries =
    R"({"widgets":[{"value":[0.1,1],"gradient":[20,1e9],"color":[1,0.8,0.6],"opacity":0.3}]})";
/// A value band at any gradient, plus steep boundaries of higher values in another colour.
const char* kBandAndEdges = R"({"widgets":[{"value":[0.3,0.6],"color":[0.2,0.4,1],"opacity":0.05},
    {"value":[0.5,1],"gradient":[40,1e9],"color":[1,0.3,0.2],"opacity":0.6}]})";

TransferFunction2D fromText(const std::string& name, const std::string& text) {
    return TransferFunction2D::readJson(writeJson(name, text));
}

TEST(Tf2dJson, ReadsWidgetsRangeAndGradientMax) {
    TransferFunction2D tf = fromText("tf2d-full", R"({"widgets":[
        {"value":[0.2,0.4],"gradient":[1,5],"color":[1,0,0.5],"opacity":0.25},
        {"value":[0.5,0.5],"color":[0,1,0],"opacity":1}], "range":[10,90], "gradientMax":12.5})");
    ASSERT_EQ(tf.widgets.size(), 2u);
    EXPECT_EQ(tf.widgets[0].value, glm::dvec2(0.2, 0.4));
    EXPECT_EQ(tf.widgets[0].gradient, glm::dvec2(1, 5));
    EXPECT_EQ(tf.widgets[0].color, glm::dvec3(1, 0, 0.5));
    EXPECT_EQ(tf.widgets[0].opacity, 0.25);
    EXPECT_TRUE(std::isinf(tf.widgets[1].gradient.y));  // no "gradient": every magnitude
    EXPECT_EQ(tf.rangeLo, 10.0);
    EXPECT_EQ(tf.rangeHi, 90.0);
    EXPECT_EQ(tf.gradientMax, 12.5);
    VolumeDesc desc;
    desc.valueMin = 0, desc.valueMax = 200;
    EXPECT_EQ(transferRange2D(tf, desc), glm::dvec2(10, 90));
    EXPECT_EQ(gradientMax2D(tf, desc), 12.5);
    tf.rangeLo = tf.rangeHi = 0, tf.gradientMax = 0;
    EXPECT_EQ(transferRange2D(tf, desc), glm::dvec2(0, 200));
    EXPECT_EQ(gradientMax2D(tf, desc), 200.0);  // default: the range's spread per voxel
}

void expectError(const std::string& name, const std::string& text, const std::string& expected,
                 bool io) {
    std::string path = writeJson(name, text);
    try {
        TransferFunction2D::readJson(path);
        ADD_FAILURE() << name << ": no error";
    } catch (const IoError& e) {
        EXPECT_TRUE(io) << name << ": " << e.what();
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    } catch (const InputError& e) {
        EXPECT_FALSE(io) << name << ": " << e.what();
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
}

TEST(Tf2dJson, ErrorsNameTheFileAndTheProblem) {
    EXPECT_THROW(TransferFunction2D::readJson("/nonexistent/tf2d.json"), IoError);
    expectError("bad-json", "{\"widgets\": [", "invalid JSON", true);
    expectError("not-object", "[1,2]", "expected an object", false);
    expectError("no-widgets", R"({"range":[0,1]})", "missing \"widgets\"", false);
    expectError("no-opacity", R"({"widgets":[{"value":[0,1],"color":[1,1,1]}]})",
                "widget 0: missing \"opacity\"", false);
    expectError("bad-interval", R"({"widgets":[{"value":[0.6,0.2],"color":[1,1,1],"opacity":1}]})",
                "lo <= hi", false);
    expectError("bad-color", R"({"widgets":[{"value":[0,1],"color":[1,1],"opacity":1}]})",
                "array of 3", false);
    expectError("bad-opacity", R"({"widgets":[{"value":[0,1],"color":[1,1,1],"opacity":2}]})",
                "in [0,1]", false);
    expectError("bad-range", R"({"widgets":[],"range":[5,5]})", "lo < hi", false);
    expectError("bad-gmax", R"({"widgets":[],"gradientMax":-1})", "positive", false);
}

TEST(Tf2dTable, EntriesAndBilinearLookupAtKnownPoints) {
    const int V = TransferFunction2D::kValues, G = TransferFunction2D::kGradients;
    TransferFunction2D tf;
    tf.widgets = {{{0.0, 0.5}, {0.0, 10.0}, {1, 0, 0}, 0.2},
                  {{0.25, 1.0}, {5.0, 1e9}, {0, 0, 1}, 0.6}};
    std::vector<glm::vec4> t = tf.sampleTable(127.0);  // row j is gradient magnitude j
    ASSERT_EQ(t.size(), size_t(V * G));
    auto at = [&](int i, int j) { return t[size_t(j * V + i)]; };
    EXPECT_EQ(at(0, 0), glm::vec4(1, 0, 0, 0.2f));     // only widget 0
    EXPECT_EQ(at(200, 0), glm::vec4(0));               // none
    EXPECT_EQ(at(200, 20), glm::vec4(0, 0, 1, 0.6f));  // only widget 1
    glm::vec4 both = at(100, 7);                       // value 100/255, gradient 7: overlap
    EXPECT_FLOAT_EQ(both.a, 0.6f);                     // largest opacity
    EXPECT_FLOAT_EQ(both.r, 0.25f);                    // opacity-weighted colour: 0.2 / 0.8
    EXPECT_FLOAT_EQ(both.b, 0.75f);
    // Bilinear lookup: exact at entries, the mean of four entries at a cell centre.
    std::vector<glm::dvec4> d(t.begin(), t.end());
    EXPECT_EQ(lookupTable2D(d, 200.0 / 255, 20.0 / 127), glm::dvec4(at(200, 20)));
    glm::dvec4 mid = lookupTable2D(d, 127.5 / 255, 10.5 / 127);
    glm::dvec4 mean = (glm::dvec4(at(127, 10)) + glm::dvec4(at(128, 10)) + glm::dvec4(at(127, 11)) +
                       glm::dvec4(at(128, 11))) /
                      4.0;
    EXPECT_NEAR(glm::length(mid - mean), 0.0, 1e-12);
    EXPECT_EQ(lookupTable2D(d, 2.0, 1e6), glm::dvec4(at(V - 1, G - 1)));  // clamped
    // The summed-area table counts non-transparent entries.
    std::vector<uint32_t> sat = alphaSummedArea(t);
    uint32_t brute = 0;
    for (const glm::vec4& e : t) brute += e.a > 0.0f;
    EXPECT_EQ(sat.back(), brute);
    EXPECT_EQ(sat[size_t(1 * (V + 1) + 201)] - sat[size_t(1 * (V + 1) + 200)],
              0u);  // (200, 0) empty
}

RenderSettings tf2dSettings(int w, int h, const TransferFunction2D& tf, Interpolation interp) {
    RenderSettings s;
    s.width = w, s.height = h;
    s.stepVoxels = 0.5;
    s.interpolation = interp;
    s.transferFunction = TransferFunction::parse("default");  // bound, but not read by BR_TF2D
    s.transferFunction2D = tf;
    return s;
}

TEST_F(GlTest, Tf2dImageMatchesTheReferenceRenderer) {
    // linear-exact: the gradient differentiates the interpolant, and hardware filtering's
    // 8-bit weights turn into gradient noise: with --interp linear this scene gives 44-49 dB but
    // about 2% of channels over 2/255 (up to 64/255 where a boundary widget's edge is crossed).
    Scene scene(generate("shell", {48, 44, 40}), 16, 8, false);
    Camera camera = Camera::orbit(scene.volume.desc(), 35, 20, 2.0);
    for (const char* text : {kBoundaries, kBandAndEdges}) {
        RenderSettings s =
            tf2dSettings(63, 57, fromText("tf2d-ref", text), Interpolation::LinearExact);
        s.method = SkipMethod::Chebyshev;
        Image gpu = scene.render(camera, s);
        Image ref = renderReference(scene.volume, camera, s);
        test::ImageDiff d = test::compareImages(gpu, ref);
        if (d.psnr < 40.0 || d.fractionOver > 0.01) test::writeComparison("tf2d-vs-ref", gpu, ref);
        EXPECT_GE(d.psnr, 40.0);
        EXPECT_LE(d.fractionOver, 0.01);
        EXPECT_GT(test::coverage(gpu), 0.1);
    }
}

TEST_F(GlTest, Tf2dSkippingIsLossless) {
    const SkipMethod methods[] = {SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                                  SkipMethod::ChebyshevAniso};
    uint64_t noneSamples = 0, chebyshevSamples = 0;
    for (const char* volume : {"shell", "vessels"}) {
        Scene scene(generate(volume, {45, 38, 33}), 16, 8, true);
        for (glm::dvec3 cam :
             {glm::dvec3(30, 20, 2.2), glm::dvec3(0, 90, 2.0), glm::dvec3(15, 10, 0.2)}) {
            Camera camera = Camera::orbit(scene.volume.desc(), cam.x, cam.y, cam.z);
            for (const char* text : {kBoundaries, kBandAndEdges}) {
                RenderSettings s =
                    tf2dSettings(47, 41, fromText("tf2d-lossless", text), Interpolation::Linear);
                RenderStats stats;
                Image none = scene.render(camera, s, &stats);
                noneSamples += stats.samples;
                EXPECT_GT(test::coverage(none), 0.02) << volume;
                for (SkipMethod m : methods) {
                    s.method = m;
                    test::ImageDiff d = test::compareImages(scene.render(camera, s, &stats), none);
                    if (m == SkipMethod::Chebyshev) chebyshevSamples += stats.samples;
                    EXPECT_EQ(d.differing, 0u)
                        << volume << " " << cam.x << " " << skipMethodName(m);
                }
                s.method = SkipMethod::None;
            }
        }
    }
    EXPECT_LT(chebyshevSamples, noneSamples) << "skipping never skipped anything";
}

TEST_F(GlTest, Tf2dGpuOccupancyEqualsCpu) {
    Scene scene(generate("vessels", {45, 38, 33}), 16, 8, true);
    RegionGrid grid = computeRegionMinMax(scene.bricked, 8);
    size_t occupied = 0;
    for (const char* text : {kBoundaries, kBandAndEdges}) {
        RenderSettings s = tf2dSettings(8, 8, fromText("tf2d-occ", text), Interpolation::Linear);
        s.method = SkipMethod::Occupancy;
        SkipMapRequest req = GpuRaycaster::skipRequest(scene.volume.desc(), s);
        ASSERT_TRUE(req.tf2d);
        scene.maps->rebuild(req);
        std::vector<uint8_t> cpu = occupancyFromMinMax2D(
            grid, alphaSummedArea(req.table), req.scale, req.offset, req.gradientBoundScale);
        EXPECT_EQ(GpuSkipMaps::download(scene.maps->occupancy()), cpu);
        for (uint8_t o : cpu) occupied += o;
        EXPECT_LT(std::count(cpu.begin(), cpu.end(), uint8_t(1)), std::ptrdiff_t(cpu.size()))
            << "nothing empty";
    }
    EXPECT_GT(occupied, 0u);
}

TEST(Tf2dOccupancy, TheGradientBoundIsNeeded) {
    // A boundaries-only function has no opacity at gradient 0: a value-only test calls every
    // region empty, yet samples with |g| > 0 inside some region are visible.
    DenseVolume volume = generate("shell", {40, 36, 32});
    RegionGrid grid = computeRegionMinMaxDense(volume, 8);
    RenderSettings s =
        tf2dSettings(8, 8, fromText("tf2d-bound", kBoundaries), Interpolation::Linear);
    SkipMapRequest req = GpuRaycaster::skipRequest(volume.desc(), s);
    std::vector<uint32_t> sat = alphaSummedArea(req.table);
    std::vector<uint8_t> occ =
        occupancyFromMinMax2D(grid, sat, req.scale, req.offset, req.gradientBoundScale);
    std::vector<uint8_t> naive = occupancyFromMinMax2D(grid, sat, req.scale, req.offset, 0.0f);
    std::vector<glm::dvec4> table(req.table.begin(), req.table.end());
    glm::dvec2 range = transferRange2D(*s.transferFunction2D, volume.desc());
    double gCoord = 1.0 / gradientMax2D(*s.transferFunction2D, volume.desc());
    size_t visible = 0, lostByNaive = 0;
    for (int z = 0; z < 2 * volume.dims().z; ++z)
        for (int y = 0; y < 2 * volume.dims().y; ++y)
            for (int x = 0; x < 2 * volume.dims().x; ++x) {
                glm::dvec3 u = (glm::dvec3(x, y, z) + 0.25) * 0.5;  // a half-voxel grid of samples
                glm::dvec3 g = referenceGradient(volume, u, Interpolation::Linear);
                size_t r = grid.index(glm::ivec3(glm::floor(u / 8.0)));
                glm::vec2 mm = grid.minMax[r];
                // The bound holds for every sample (with a little room for rounding).
                EXPECT_LE(glm::length(g), std::sqrt(3.0) * (mm.y - mm.x) * (1 + 1e-9) + 1e-9);
                double c = (referenceSample(volume, u, Interpolation::Linear) - range.x) /
                           (range.y - range.x);
                double alpha = lookupTable2D(table, c, glm::length(g) * gCoord).a;
                if (alpha <= 0.0) continue;
                ++visible;
                EXPECT_EQ(occ[r], 1) << "a visible sample in a region called empty";
                if (!naive[r]) ++lostByNaive;
            }
    EXPECT_GT(visible, 100u);
    EXPECT_EQ(std::count(naive.begin(), naive.end(), uint8_t(1)), 0)
        << "value-only test should see nothing";
    EXPECT_GT(lostByNaive, 100u);
}

TEST(Tf2dSettings, RejectsOtherModesAndVoxelClassification) {
    RenderSettings s = tf2dSettings(8, 8, TransferFunction2D{}, Interpolation::Linear);
    EXPECT_NO_THROW(validate(s));
    s.mode = RenderMode::Iso;
    EXPECT_THROW(validate(s), InputError);
    s.mode = RenderMode::Dvr;
    s.method = SkipMethod::VoxelClassified;
    EXPECT_THROW(validate(s), InputError);
}

}  // namespace
}  // namespace brickray
