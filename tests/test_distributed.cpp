// Distributed rendering in one process (issue 17): the k-d split tiles the brick grid and
// balances its Data bricks; the visibility order is the order along every ray; and a frame
// rendered as 2, 3 and 4 parts, each streamed through its own residency manager, equals the
// single-process frame bit for bit (exact compositing, and the isosurface and MIP always) in
// DVR, iso (with depth) and MIP, for every skipping method, with nearest and linear-exact
// interpolation; parallel DVR compositing stays within float rounding of it.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include <brickray/core/error.h>
#include <brickray/distributed/part_render.h>

#include "distributed_test_util.h"

namespace brickray {
namespace {

/// The leaf of `tree` whose box holds the point `p` (box coordinates), by partBox.
int partAt(const KdTree& tree, glm::dvec3 p) {
    int found = -1;
    for (int part = 0; part < tree.parts; ++part) {
        RenderPart box = partBox(tree, part);
        if (glm::all(glm::greaterThanEqual(p, box.lo)) && glm::all(glm::lessThan(p, box.hi))) {
            EXPECT_EQ(found, -1) << "two parts hold one point";
            found = part;
        }
    }
    return found;
}

TEST(KdSplit, PartsTileSpaceAndBalanceTheWeights) {
    const glm::ivec3 grid(7, 5, 6);
    const int B = 8;
    std::mt19937 rng(7);
    std::vector<uint64_t> weights(size_t(grid.x * grid.y * grid.z));
    for (uint64_t& w : weights) w = rng() % 3 == 0 ? 1 : 0;
    uint64_t total = 0;
    for (uint64_t w : weights) total += w;
    for (int parts = 1; parts <= 9; ++parts) {
        SCOPED_TRACE(parts);
        KdTree tree = splitBrickGrid(grid, B, weights, parts);
        std::vector<uint64_t> partWeight(size_t(parts), 0);
        for (int z = 0; z < grid.z; ++z)
            for (int y = 0; y < grid.y; ++y)
                for (int x = 0; x < grid.x; ++x) {
                    // Every brick's centre, and its low corner, in exactly one part.
                    glm::dvec3 corner = glm::dvec3(x, y, z) * double(B);
                    int part = partAt(tree, corner + 0.5 * B);
                    ASSERT_GE(part, 0);
                    EXPECT_EQ(partAt(tree, corner), part);
                    partWeight[size_t(part)] += weights[size_t((z * grid.y + y) * grid.x + x)];
                }
        // Points outside the volume belong to a part too (the outer faces are open).
        EXPECT_GE(partAt(tree, glm::dvec3(-100.0, 3.0, 1e6)), 0);
        // Balanced: no part more than its share plus the heaviest slab a plane can move.
        uint64_t heaviest = *std::max_element(partWeight.begin(), partWeight.end());
        EXPECT_LE(double(heaviest), double(total) / parts + double(grid.x * grid.y * 2))
            << "parts " << parts;
        if (parts == 2) {
            uint64_t lighter = std::min(partWeight[0], partWeight[1]);
            EXPECT_GE(double(lighter), 0.35 * double(total));
        }
    }
}

TEST(KdSplit, MorePartsThanBricksLeavesSomeEmptyAndStillTiles) {
    KdTree tree = splitBrickGrid({1, 1, 2}, 16, std::vector<uint64_t>{1, 1}, 4);
    for (double z : {-5.0, 0.0, 8.0, 15.99, 16.0, 31.0, 40.0})
        EXPECT_GE(partAt(tree, {8.0, 8.0, z}), 0) << z;
    EXPECT_THROW(splitBrickGrid({1, 1, 2}, 16, std::vector<uint64_t>{1}, 2), InputError);
    EXPECT_THROW(splitBrickGrid({1, 1, 2}, 16, std::vector<uint64_t>{1, 1}, 0), InputError);
}

TEST(KdSplit, VisibilityOrderIsTheOrderAlongEveryRay) {
    const glm::ivec3 grid(6, 7, 5);
    const int B = 4;
    std::vector<uint64_t> weights(size_t(grid.x * grid.y * grid.z), 1);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int parts : {2, 3, 5, 8}) {
        KdTree tree = splitBrickGrid(grid, B, weights, parts);
        glm::dvec3 dims = glm::dvec3(grid * B);
        for (int trial = 0; trial < 200; ++trial) {
            // Eyes inside and around the volume; rays in every direction.
            glm::dvec3 eye = dims * (0.5 + 0.9 * glm::dvec3(u(rng), u(rng), u(rng)));
            glm::dvec3 dir = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) + 1e-9);
            std::vector<int> order = visibilityOrder(tree, eye);
            ASSERT_EQ(order.size(), size_t(parts));
            std::vector<int> position(static_cast<size_t>(parts));
            for (size_t i = 0; i < order.size(); ++i) position[size_t(order[i])] = int(i);
            int last = -1;
            for (double t = 0.0; t < 3.0 * glm::length(dims); t += 0.05) {
                int part = partAt(tree, eye + t * dir);
                ASSERT_GE(part, 0);
                ASSERT_GE(position[size_t(part)], last) << "parts " << parts << " trial " << trial;
                last = position[size_t(part)];
            }
        }
    }
}

class Distributed : public test::GlTest {
  protected:
    static const BrkFile& file() { return test::distributedFile(); }
    static ResidencyOptions options(Interpolation interp, uint64_t budget = 64ull << 20) {
        return test::distributedOptions(interp, budget);
    }
    static PartResult whole(const RenderSettings& s, const Camera& camera,
                            const ResidencyOptions& o) {
        return test::wholeFrame(s, camera, o);
    }
    static PartResult inParts(const RenderSettings& s, const Camera& camera,
                              const ResidencyOptions& o, int parts, CompositeMode mode) {
        return test::framePartsInProcess(s, camera, o, parts, mode);
    }
    static RenderSettings settingsFor(RenderMode mode, SkipMethod method, Interpolation interp) {
        return test::distributedSettings(mode, method, interp);
    }
    void expectPartsEqualOneProcess(RenderMode mode);
    static std::vector<Camera> cameras() {
        const VolumeDesc& d = file().desc(0);
        // Outside, at two sides, and with the eye inside the volume (inside a part).
        return {Camera::orbit(d, 30, 20, 2.2), Camera::orbit(d, 200, -35, 1.6),
                Camera::orbit(d, 110, 60, 0.3)};
    }
};

using test::expectSameBits;

/// Every skipping method, nearest and linear-exact, the views of cameras(): the frame in 2, 3
/// and 4 parts equals one process's bit for bit (and the rays hit are counted once).
void Distributed::expectPartsEqualOneProcess(RenderMode mode) {
    std::vector<SkipMethod> methods = {SkipMethod::None,           SkipMethod::Bricks,
                                       SkipMethod::Occupancy,      SkipMethod::Chebyshev,
                                       SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified};
    std::vector<Camera> views = cameras();
    if (test::quick()) views = {views[0], views[2]};  // outside, and inside a part
    for (Interpolation interp : {Interpolation::Nearest, Interpolation::LinearExact})
        for (SkipMethod method : methods)
            for (size_t c = 0; c < views.size(); ++c) {
                // CI-sized: four of the twelve pairs, both interpolations, methods that skip by
                // bricks, regions and distance, and none.
                bool quickPair = interp == Interpolation::Nearest
                                     ? method == SkipMethod::Occupancy
                                     : method == SkipMethod::None ||
                                           method == SkipMethod::ChebyshevAniso ||
                                           method == SkipMethod::VoxelClassified;
                if (test::quick() && !quickPair) continue;
                RenderSettings s = settingsFor(mode, method, interp);
                ResidencyOptions o = options(interp);
                PartResult one = whole(s, views[c], o);
                ASSERT_GT(test::coverage(one.image), 0.05) << "a blank frame tests nothing";
                for (int parts : {2, 3, 4}) {
                    std::string what = std::string(skipMethodName(method)) + " interp " +
                                       std::to_string(int(interp)) + " camera " +
                                       std::to_string(c) + " parts " + std::to_string(parts);
                    // Iso and MIP composite by selection, the same in both modes.
                    PartResult split = inParts(s, views[c], o, parts, CompositeMode::Exact);
                    expectSameBits(one, split, what);
                    EXPECT_EQ(split.stats.raysHit, one.stats.raysHit) << what;
                }
            }
}

TEST_F(Distributed, DvrPartsEqualOneProcessBitForBit) {
    expectPartsEqualOneProcess(RenderMode::Dvr);
}
TEST_F(Distributed, IsoPartsAndDepthEqualOneProcessBitForBit) {
    expectPartsEqualOneProcess(RenderMode::Iso);
}
TEST_F(Distributed, MipPartsEqualOneProcessBitForBit) {
    expectPartsEqualOneProcess(RenderMode::Mip);
}

TEST_F(Distributed, EveryDvrOptionEqualsOneProcessBitForBit) {
    // Exact compositing continues each ray where the parts in front left it, so what a ray
    // carries along (the opacity early termination tests, the jittered start, the segment's
    // front value, the gradient's neighbours across a plane) must come out as in one process.
    std::string tf2d = test::outputDir() + "/distributed_tf2d.json";
    {
        std::ofstream(tf2d) << R"({"widgets":[{"value":[0.15,0.6],"color":[0.2,0.4,1],)"
                               R"("opacity":0.08},{"value":[0.4,1],"gradient":[0.02,1e9],)"
                               R"("color":[1,0.3,0.2],"opacity":0.7}]})";
    }
    struct Option {
        const char* name;
        std::function<void(RenderSettings&)> set;
    };
    const std::vector<Option> options = {
        {"early termination 0.9", [](RenderSettings& s) { s.earlyTermination = 0.9; }},
        {"jitter", [](RenderSettings& s) { s.jitter = true, s.frame = 3; }},
        {"pre-integrated", [](RenderSettings& s) { s.preintegrated = true; }},
        {"shaded", [](RenderSettings& s) { s.shade = true; }},
        // Long steps where opacity is low: which samples a part takes is a function of the
        // lattice index alone.
        {"adaptive step 0.05",
         [](RenderSettings& s) {
             s.transferFunction = TransferFunction::parse("points:0,0;0.1,0;1,0.1");
             s.adaptiveStep = 0.05;
         }},
        {"2D transfer function",
         [&](RenderSettings& s) { s.transferFunction2D = TransferFunction2D::readJson(tf2d); }},
    };
    const Camera camera = cameras()[0];
    for (const Option& option : options) {
        RenderSettings s =
            settingsFor(RenderMode::Dvr, SkipMethod::ChebyshevAniso, Interpolation::LinearExact);
        option.set(s);
        ResidencyOptions o = this->options(Interpolation::LinearExact);
        PartResult one = whole(s, camera, o);
        ASSERT_GT(test::coverage(one.image), 0.05) << option.name << ": a blank frame";
        if (s.adaptiveStep > 0) {
            RenderSettings fine = s;
            fine.adaptiveStep = 0;
            EXPECT_LT(one.stats.samples, whole(fine, camera, o).stats.samples)
                << "no long steps were taken";
        }
        for (int parts : {2, 3})
            expectSameBits(one, inParts(s, camera, o, parts, CompositeMode::Exact),
                           std::string(option.name) + " parts " + std::to_string(parts));
    }
}

TEST_F(Distributed, BandsOfRowsPasteIntoTheWholeFrame) {
    // Exact compositing over MPI draws each part band by band (mpi_render.cpp): a part drawn in
    // bands of rows, each resuming from the frame in front, pastes into the frame drawn whole.
    const Camera camera = cameras()[0];
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip}) {
        RenderSettings s = settingsFor(mode, SkipMethod::ChebyshevAniso, Interpolation::Nearest);
        ResidencyOptions o = options(Interpolation::Nearest);
        PartResult one = whole(s, camera, o);
        const KdTree tree = splitBrkFile(file(), 2);
        const std::vector<int> order = visibilityOrder(tree, file().desc(0).toBox(camera.eye));
        // The front part whole, then the back part in 3 uneven bands resuming from it.
        RenderSettings front = partSettings(s, partBox(tree, order[0]), CompositeMode::Exact);
        StreamingVolume v0 =
            openStreaming(file(), std::make_shared<BrkFileReader>(file()), front, o);
        front.regionSize = v0.regionSize;
        front.part->resume.reset();
        PartResult first = renderPart(v0, test::raycaster(), camera, front, 100);
        RenderSettings back = partSettings(s, partBox(tree, order[1]), CompositeMode::Exact);
        StreamingVolume v1 =
            openStreaming(file(), std::make_shared<BrkFileReader>(file()), back, o);
        back.regionSize = v1.regionSize;
        if (mode == RenderMode::Dvr) {
            auto inFront = std::make_shared<PartFrame>();
            inFront->image = first.image, inFront->depth = first.depth;
            back.part->resume = inFront;
        }
        PartResult banded;
        banded.image = Image(s.width, s.height);
        banded.depth.assign(size_t(s.width) * size_t(s.height), 0.0f);
        banded.values.assign(banded.depth.size(), 0.0f);
        const int cuts[] = {0, 7, 8, 31, s.height};
        for (int b = 0; b + 1 < 5; ++b) {
            back.part->rowBegin = cuts[b], back.part->rowEnd = cuts[b + 1];
            PartResult part = renderPart(v1, test::raycaster(), camera, back, 100);
            EXPECT_EQ(part.stats.rays, uint64_t(s.width) * uint64_t(cuts[b + 1] - cuts[b]));
            pasteRows(banded, cropRows(part, cuts[b], cuts[b + 1]), cuts[b]);
        }
        if (mode == RenderMode::Mip) compositeBehind(mode, first, banded), banded = first;
        expectSameBits(one, banded, mode == RenderMode::Dvr ? "dvr" : "mip");
    }
}

TEST_F(Distributed, ParallelDvrIsWithinFloatRounding) {
    // Linear-exact: the "over" of partial sums rounds differently from one running sum, within
    // 1e-5. Hardware linear: each pool places bricks elsewhere, and the filter's 8-bit weights
    // follow the texel coordinates, so parts differ as a streamed frame does from an
    // all-resident one (test_residency.cpp): within 2/255.
    for (Interpolation interp : {Interpolation::LinearExact, Interpolation::Linear}) {
        RenderSettings s = settingsFor(RenderMode::Dvr, SkipMethod::ChebyshevAniso, interp);
        ResidencyOptions o = options(interp);
        std::vector<Camera> views = cameras();
        if (test::quick()) views = {views[0], views[2]};  // outside, and inside a part
        for (const Camera& camera : views) {
            PartResult one = whole(s, camera, o);
            for (int parts : {2, 3, 4})
                for (CompositeMode mode : {CompositeMode::Parallel, CompositeMode::Exact}) {
                    if (mode == CompositeMode::Exact && interp != Interpolation::Linear) continue;
                    PartResult split = inParts(s, camera, o, parts, mode);
                    double worst = test::largestDifference(one.image, split.image);
                    std::string what = "parts " + std::to_string(parts) + " interp " +
                                       std::to_string(int(interp)) + " " + compositeModeName(mode);
                    EXPECT_LE(worst, interp == Interpolation::Linear ? 2.0 / 255.0 : 1e-5) << what;
                    if (interp == Interpolation::LinearExact) {
                        EXPECT_EQ(std::memcmp(one.depth.data(), split.depth.data(),
                                              one.depth.size() * sizeof(float)),
                                  0)
                            << what;
                    }
                }
        }
    }
}

TEST_F(Distributed, AStreamedPartUnderATightBudgetGivesTheSameFinalFrame) {
    RenderSettings s =
        settingsFor(RenderMode::Dvr, SkipMethod::ChebyshevAniso, Interpolation::LinearExact);
    Camera camera = cameras()[0];
    PartResult one = whole(s, camera, options(Interpolation::LinearExact));
    // A budget that holds a fraction of the bricks at once: parts stream over several frames.
    ResidencyOptions tight = options(Interpolation::LinearExact, 6ull << 20);
    tight.uploadBudget = 64 << 10;
    PartResult split = inParts(s, camera, tight, 3, CompositeMode::Exact);
    expectSameBits(one, split, "tight budget");
    EXPECT_GT(split.frames, 3) << "each part must have streamed over more than one frame";
}

TEST(Composite, PackedPartsRoundTripAndBadMessagesAreRefused) {
    PartResult p;
    p.image = Image(3, 2);
    p.image.pixels[4] = glm::vec4(0.25f, 0.5f, 0.125f, 0.75f);
    p.depth = {1, 2, 3, 4, 5, std::numeric_limits<float>::infinity()};
    p.values = {0, 1, 2, 3, 4, -std::numeric_limits<float>::infinity()};
    p.stats.samples = 77;
    std::vector<uint8_t> bytes = packPart(p);
    PartResult q = unpackPart(bytes);
    EXPECT_EQ(q.image.pixels, p.image.pixels);
    EXPECT_EQ(q.depth, p.depth);
    EXPECT_EQ(q.values, p.values);
    EXPECT_EQ(q.stats.samples, 77u);
    bytes.pop_back();
    EXPECT_THROW(unpackPart(bytes), Error);
    bytes.push_back(0), bytes.push_back(0);
    EXPECT_THROW(unpackPart(bytes), Error);
    EXPECT_THROW(compositeBehind(RenderMode::Dvr, p, PartResult{}), InputError);
}

TEST(Composite, OverSelectionAndMaximumFollowTheirRules) {
    const float inf = std::numeric_limits<float>::infinity();
    auto part = [&](glm::vec4 c, float depth, float value) {
        PartResult p;
        p.image = Image(1, 1);
        p.image.pixels[0] = c;
        p.depth = {depth};
        p.values = {value};
        return p;
    };
    PartResult front = part({0.2f, 0.0f, 0.0f, 0.5f}, inf, 3.0f);
    compositeBehind(RenderMode::Dvr, front, part({0.0f, 0.4f, 0.0f, 0.8f}, 7.0f, 0.0f));
    EXPECT_EQ(front.image.pixels[0], glm::vec4(0.2f, 0.2f, 0.0f, 0.9f));
    EXPECT_EQ(front.depth[0], 7.0f);
    PartResult iso = part({0, 0, 0, 0}, inf, 0);
    compositeBehind(RenderMode::Iso, iso, part({1, 1, 1, 1}, 5.0f, 0));
    compositeBehind(RenderMode::Iso, iso, part({0.5f, 0, 0, 1}, 9.0f, 0));
    EXPECT_EQ(iso.image.pixels[0], glm::vec4(1.0f));
    EXPECT_EQ(iso.depth[0], 5.0f);
    PartResult mip = part({0.1f, 0, 0, 0.1f}, 2.0f, 0.5f);
    compositeBehind(RenderMode::Mip, mip, part({0.3f, 0, 0, 0.3f}, 4.0f, 0.5f));  // a tie
    EXPECT_EQ(mip.depth[0], 2.0f);
    compositeBehind(RenderMode::Mip, mip, part({0.3f, 0, 0, 0.3f}, 6.0f, 0.75f));
    EXPECT_EQ(mip.depth[0], 6.0f);
    EXPECT_EQ(mip.values[0], 0.75f);
}

}  // namespace
}  // namespace brickray
