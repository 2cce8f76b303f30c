// Tests of the procedural volumes: value ranges, sparsity, analytic cases (sphere volume,
// exact ramp), slab independence, determinism and spec parsing.
#include <brickray/bricking/generators.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <brickray/core/error.h>

namespace brickray {
namespace {

// Odd, non-cubic, non-power-of-two: catches axis mix-ups and off-by-one plane offsets.
constexpr glm::ivec3 kOddDims{45, 37, 29};

std::vector<float> generateValues(std::string_view name, glm::ivec3 dims) {
    return generateDense(*makeGenerator(name, dims)).values();
}

double nonZeroFraction(const std::vector<float>& values) {
    auto nonZero = std::count_if(values.begin(), values.end(), [](float v) { return v != 0.0f; });
    return double(nonZero) / double(values.size());
}

TEST(Generators, NamesListsAllFive) {
    std::vector<std::string> names = generatorNames();
    std::vector<std::string> expected = {"shell", "rock", "vessels", "sphere", "ramp"};
    EXPECT_EQ(names, expected);
}

TEST(Generators, ValuesAreWholeNumbersInByteRange) {
    for (const std::string& name : generatorNames()) {
        SCOPED_TRACE(name);
        std::vector<float> values = generateValues(name, kOddDims);
        ASSERT_EQ(values.size(), size_t(45 * 37 * 29));
        for (float v : values) {
            ASSERT_GE(v, 0.0f);
            ASSERT_LE(v, 255.0f);
            ASSERT_EQ(v, std::round(v));
        }
        EXPECT_GT(*std::max_element(values.begin(), values.end()), 0.0f);
    }
}

TEST(Generators, DescIsU8WithNominalRange) {
    for (const std::string& name : generatorNames()) {
        SCOPED_TRACE(name);
        auto generator = makeGenerator(name, kOddDims);
        VolumeDesc desc = generator->desc();
        EXPECT_EQ(desc.dims, kOddDims);
        EXPECT_EQ(desc.type, VoxelType::U8);
        EXPECT_EQ(desc.spacing, glm::dvec3(1.0));
        EXPECT_EQ(desc.valueMin, 0.0);
        EXPECT_EQ(desc.valueMax, 255.0);
        EXPECT_EQ(desc.source, "gen:" + name + ":45x37x29");
        DenseVolume volume = generateDense(*generator);
        EXPECT_EQ(volume.desc().source, desc.source);
        EXPECT_EQ(volume.desc().valueMax, 255.0);  // nominal, not the voxels' own maximum
    }
}

TEST(Generators, ShellIsMostlyEmpty) {
    double fraction = nonZeroFraction(generateValues("shell", kOddDims));
    EXPECT_GT(fraction, 0.02);
    EXPECT_LT(fraction, 0.25);
}

TEST(Generators, ShellHasThinFullValueFeatures) {
    std::vector<float> values = generateValues("shell", glm::ivec3(96));
    EXPECT_EQ(*std::max_element(values.begin(), values.end()), 255.0f);  // rings and washer
    EXPECT_GT(std::count(values.begin(), values.end(), 200.0f), 1000);   // the shell itself
}

TEST(Generators, RockFillsItsCylinder) {
    EXPECT_GT(nonZeroFraction(generateValues("rock", kOddDims)), 0.30);
    DenseVolume rock = generateDense(*makeGenerator("rock", kOddDims));
    for (int z = 0; z < kOddDims.z; ++z) EXPECT_EQ(rock.at(0, 0, z), 0.0f);  // outside it
}

TEST(Generators, RockIsAQuarterPoreWithDenseInclusions) {
    const int n = 64;
    DenseVolume rock = generateDense(*makeGenerator("rock", glm::ivec3(n)));
    size_t inside = 0, pore = 0;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                float dx = float(x) + 0.5f - 0.5f * n, dy = float(y) + 0.5f - 0.5f * n;
                if (std::hypot(dx, dy) > 0.8f * 0.45f * n) continue;
                ++inside;
                pore += rock.at(x, y, z) < 80.0f;  // a threshold segmentation's midpoint
            }
    double porosity = double(pore) / double(inside);
    EXPECT_GT(porosity, 0.15);
    EXPECT_LT(porosity, 0.35);
    const std::vector<float>& values = rock.values();
    EXPECT_GE(*std::max_element(values.begin(), values.end()), 240.0f);
}

TEST(Generators, VesselsAreSparse) {
    std::vector<float> values = generateValues("vessels", kOddDims);
    double fraction = nonZeroFraction(values);
    EXPECT_GT(fraction, 0.001);
    EXPECT_LT(fraction, 0.10);
    EXPECT_EQ(*std::max_element(values.begin(), values.end()), 220.0f);
}

TEST(Generators, SphereVolumeMatchesAnalytic) {
    const double radius = 0.35 * 29.0;
    const double ballVoxels = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    std::vector<float> values = generateValues("sphere", kOddDims);
    // The anti-aliased edge makes the summed coverage match the ball's volume closely.
    double coveredVoxels = 0.0;
    for (float v : values) coveredVoxels += v / 200.0;
    EXPECT_NEAR(coveredVoxels / ballVoxels, 1.0, 0.02);
    // Voxels touched extend half a voxel beyond the surface.
    double touched = nonZeroFraction(values) * double(values.size());
    EXPECT_GT(touched, ballVoxels);
    EXPECT_LT(touched, ballVoxels * std::pow((radius + 0.6) / radius, 3.0));
}

TEST(Generators, SphereFractionOfACube) {
    double expected = 4.0 / 3.0 * std::numbers::pi * std::pow(0.35, 3.0);
    EXPECT_NEAR(nonZeroFraction(generateValues("sphere", glm::ivec3(64))), expected,
                0.1 * expected);
}

TEST(Generators, SphereCentreIs200AndCornersAre0) {
    DenseVolume sphere = generateDense(*makeGenerator("sphere", kOddDims));
    EXPECT_EQ(sphere.at(22, 18, 14), 200.0f);
    EXPECT_EQ(sphere.at(0, 0, 0), 0.0f);
    EXPECT_EQ(sphere.at(44, 36, 28), 0.0f);
}

TEST(Generators, RampEqualsX) {
    DenseVolume ramp = generateDense(*makeGenerator("ramp", kOddDims));
    for (int z = 0; z < kOddDims.z; ++z)
        for (int y = 0; y < kOddDims.y; ++y)
            for (int x = 0; x < kOddDims.x; ++x) ASSERT_EQ(ramp.at(x, y, z), float(x));
}

TEST(Generators, RampClampsAt255) {
    DenseVolume ramp = generateDense(*makeGenerator("ramp", glm::ivec3(300, 2, 3)));
    for (int x = 0; x < 300; ++x) EXPECT_EQ(ramp.at(x, 1, 2), float(std::min(x, 255)));
}

TEST(Generators, SlabsInAnyOrderMatchWholeVolume) {
    const size_t planeVoxels = size_t(kOddDims.x) * size_t(kOddDims.y);
    for (const std::string& name : generatorNames()) {
        SCOPED_TRACE(name);
        auto generator = makeGenerator(name, kOddDims);
        std::vector<float> whole(planeVoxels * size_t(kOddDims.z));
        generator->fillSlab(0, kOddDims.z, whole.data());
        // Uneven slabs (sizes 1, 2, 3, ...), filled from the top down.
        std::vector<int> starts;
        for (int z0 = 0, size = 1; z0 < kOddDims.z; z0 += size++) starts.push_back(z0);
        std::vector<float> pieces(whole.size(), -1.0f);
        for (size_t i = starts.size(); i-- > 0;) {
            int end = i + 1 < starts.size() ? starts[i + 1] : kOddDims.z;
            generator->fillSlab(starts[i], end - starts[i], &pieces[starts[i] * planeVoxels]);
        }
        ASSERT_EQ(pieces, whole);
        EXPECT_EQ(whole, generateDense(*generator).values());
    }
}

TEST(Generators, FillSlabWritesOnlyItsSlab) {
    const size_t planeVoxels = size_t(kOddDims.x) * size_t(kOddDims.y);
    for (const std::string& name : generatorNames()) {
        SCOPED_TRACE(name);
        std::vector<float> buffer(planeVoxels * 5, -7.0f);
        makeGenerator(name, kOddDims)->fillSlab(10, 3, &buffer[planeVoxels]);
        for (size_t i = 0; i < planeVoxels; ++i) {
            ASSERT_EQ(buffer[i], -7.0f);
            ASSERT_EQ(buffer[4 * planeVoxels + i], -7.0f);
        }
    }
}

TEST(Generators, TwoGeneratorsGiveIdenticalOutput) {
    for (const std::string& name : generatorNames()) {
        SCOPED_TRACE(name);
        EXPECT_EQ(generateValues(name, kOddDims), generateValues(name, kOddDims));
    }
}

TEST(Generators, TinyVolumesWork) {
    for (const std::string& name : generatorNames()) {
        for (glm::ivec3 dims : {glm::ivec3(1), glm::ivec3(2, 1, 3), glm::ivec3(1, 7, 1)}) {
            SCOPED_TRACE(name + " " + std::to_string(dims.x) + "x" + std::to_string(dims.y));
            for (float v : generateValues(name, dims)) {
                EXPECT_GE(v, 0.0f);
                EXPECT_LE(v, 255.0f);
            }
        }
    }
}

TEST(Generators, SpecSizes) {
    EXPECT_EQ(makeGeneratorFromSpec("gen:shell")->desc().dims, glm::ivec3(256));
    EXPECT_EQ(makeGeneratorFromSpec("gen:rock:64")->desc().dims, glm::ivec3(64));
    auto vessels = makeGeneratorFromSpec("gen:vessels:10x20x30");
    EXPECT_EQ(vessels->desc().dims, glm::ivec3(10, 20, 30));
    EXPECT_EQ(vessels->desc().source, "gen:vessels:10x20x30");
    EXPECT_EQ(makeGeneratorFromSpec("gen:ramp:65536x1x1")->desc().dims, glm::ivec3(65536, 1, 1));
}

TEST(Generators, BadSpecsThrowInputError) {
    for (const char* spec : {"shell",
                             "gen",
                             "gen:",
                             "gen:foo",
                             "gen:Shell",
                             "rock:64",
                             "gen:shell:",
                             "gen:shell:0",
                             "gen:shell:-3",
                             "gen:shell:abc",
                             "gen:shell:+5",
                             "gen:shell:12.5",
                             "gen:shell:10x20",
                             "gen:shell:10x20x",
                             "gen:shell:1x2x3x4",
                             "gen:shell:10x0x10",
                             "gen:shell:65537",
                             "gen:shell:1x1x70000",
                             "gen:shell:99999999999999999999999",
                             "gen:shell:64:64"}) {
        SCOPED_TRACE(spec);
        EXPECT_THROW(makeGeneratorFromSpec(spec), InputError);
    }
}

TEST(Generators, SpecErrorNamesProblemAndGenerators) {
    try {
        makeGeneratorFromSpec("gen:cloud:64");
        FAIL() << "no error";
    } catch (const InputError& error) {
        std::string message = error.what();
        EXPECT_NE(message.find("'cloud'"), std::string::npos) << message;
        EXPECT_NE(message.find("shell, rock, vessels, sphere, ramp"), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

TEST(Generators, MakeGeneratorRejectsUnknownNameAndEmptyDims) {
    EXPECT_THROW(makeGenerator("cloud", glm::ivec3(8)), InputError);
    EXPECT_THROW(makeGenerator("sphere", glm::ivec3(8, 0, 8)), InputError);
    EXPECT_THROW(makeGenerator("sphere", glm::ivec3(-1)), InputError);
}

}  // namespace
}  // namespace brickray
