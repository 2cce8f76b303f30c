// The memory-budget tests: streamed frames under a GPU budget converge to the all-resident image,
// never exceed the budget, degrade to coarser levels (without thrashing) when the view does not
// fit, and survive bad bricks.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <br_shared.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>
#include <brickray/raycast/reference_renderer.h>
#include <brickray/raycast/streaming_render.h>
#include <brickray/residency/residency_manager.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

RenderSettings settings(Interpolation interp, int size = 64) {
    return test::rampSettings(interp, size);
}

uint64_t mib(double m) {
    return uint64_t(m * double(1 << 20));
}

class Residency : public test::GlTest {
  protected:
    void SetUp() override {
        test::GlTest::SetUp();
        path_ = test::brickedFile("gen:vessels:96", 16, "vessels96_b16");
        file_ = std::make_unique<BrkFile>(path_);
        raycasterPtr_ = std::make_unique<GpuRaycaster>();
    }
    /// A manager over the file with this budget (what the frame needs besides the pool too).
    std::unique_ptr<ResidencyManager> manager(uint64_t budget, const RenderSettings& s,
                                              double lodBias = 1.0,
                                              std::shared_ptr<const BrickReader> reader = nullptr) {
        ResidencyOptions o;
        o.gpuBudget = budget;
        o.otherGpuBytes = maps().bytes() + GpuRaycaster::frameBytes(s);
        o.linearFilter = usesHardwareFilter(s.interpolation);
        o.lodBias = lodBias;
        o.uploadBudget = mib(4);
        if (!reader) reader = std::make_shared<BrkFileReader>(*file_);
        return std::make_unique<ResidencyManager>(*file_, reader, o);
    }
    GpuSkipMaps& maps() {
        if (!maps_) maps_ = test::levelZeroSkipMaps(*file_);
        return *maps_;
    }
    /// Every brick of every level resident: the image streaming must converge to.
    Image allResident(const Camera& camera, const RenderSettings& s, double lodBias = 1.0) {
        GpuBrickedVolume all =
            uploadAllLevels(*file_, {usesHardwareFilter(s.interpolation), 0}, lodBias);
        all.feedback->resetCounters();
        return raycaster().render(all, &maps(), camera, s);
    }
    uint64_t dataBricks() const {
        uint64_t n = 0;
        for (const BrkLevelInfo& l : file_->metadata().levels) n += l.dataBricks;
        return n;
    }
    uint64_t slotBytes() const {
        return BrickPool::slotBytes(file_->layout(0).storedEdge(), file_->desc(0).type);
    }

    std::string path_;
    std::unique_ptr<BrkFile> file_;
    std::unique_ptr<GpuSkipMaps> maps_;
    std::unique_ptr<GpuRaycaster> raycasterPtr_;  // needs the context SetUp makes current
    GpuRaycaster& raycaster() { return *raycasterPtr_; }
};

TEST_F(Residency, LevelZeroThroughTheLodPathIsBitIdenticalToTheSingleLevelUpload) {
    // A bias this small asks every sample for level 0: the LOD variant must then draw exactly
    // what the tested single-level path draws.
    Camera camera = Camera::orbit(file_->desc(0), 30, 20, 2.2);
    for (Interpolation interp : {Interpolation::Nearest, Interpolation::LinearExact}) {
        RenderSettings s = settings(interp);
        GpuBrickedVolume single = uploadAll(file_->readBrickedVolume(0), {false, 0});
        Image expected = raycaster().render(single, &maps(), camera, s);
        Image lod = allResident(camera, s, 1e-6);
        test::ImageDiff diff = test::compareImages(expected, lod);
        EXPECT_EQ(diff.differing, 0u) << int(interp);
        EXPECT_GT(test::coverage(expected), 0.05) << "the test view must show the volume";
    }
}

TEST_F(Residency, EachLevelThroughTheLodPathIsBitIdenticalToThatLevelUploadedAlone) {
    // A level shift of k draws every sample from level k: the same image as level k's own
    // volume rendered on the same world lattice (step scaled by 2^-k; MIP, so that no opacity
    // correction depends on the step; an explicit data range, since levels' ranges differ).
    Camera camera = Camera::orbit(file_->desc(0), 30, 20, 2.2);
    RenderSettings s = settings(Interpolation::Nearest);
    s.mode = RenderMode::Mip;
    s.method = SkipMethod::None;
    s.transferFunction = TransferFunction::parse("ramp:0.1:0.9@0,255");
    GpuBrickedVolume all = uploadAllLevels(*file_, {false, 0}, 1e-6);
    ASSERT_GE(file_->levelCount(), 3);
    RenderStats previous;
    for (int k = 0; k < file_->levelCount(); ++k) {
        all.lod.levelShift = k;
        all.feedback->resetCounters();
        RenderStats stats;
        Image lod = raycaster().render(all, nullptr, camera, s, &stats);
        RenderSettings sk = s;
        sk.stepVoxels = s.stepVoxels / double(1 << k);
        BrickedVolume level = file_->readBrickedVolume(k);
        GpuBrickedVolume alone = uploadAll(level, {false, 0});
        Image expected = raycaster().render(alone, camera, sk);
        EXPECT_EQ(test::compareImages(expected, lod).differing, 0u) << "level " << k;
        EXPECT_GT(test::coverage(expected), 0.05) << "level " << k;
        if (k > 0) {
            EXPECT_LT(stats.bricksEntered, previous.bricksEntered) << "level " << k;
        }
        previous = stats;
    }
}

TEST_F(Residency, EverySkippingMethodStreamsToTheImageOfMethodNone) {
    // Found through the distributed tests: voxel classification read a brick that was not yet
    // resident as "no data, never occupied", so a streamed view skipped the whole volume,
    // requested nothing and drew the background alone.
    Camera camera = Camera::orbit(file_->desc(0), 30, 20, 2.2);
    RenderSettings s = settings(Interpolation::Nearest);
    s.method = SkipMethod::None;
    std::unique_ptr<ResidencyManager> none = manager(mib(64), s);
    StreamedFrame expected = renderStreaming(*none, raycaster(), nullptr, camera, s, 50);
    ASSERT_TRUE(expected.final);
    ASSERT_GT(test::coverage(expected.image), 0.05) << "the test view must show the volume";
    for (SkipMethod method : {SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                              SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified}) {
        s.method = method;
        maps_.reset();  // each method builds its maps from a volume with nothing streamed in
        std::unique_ptr<ResidencyManager> m = manager(mib(64), s);
        StreamedFrame f = renderStreaming(*m, raycaster(), &maps(), camera, s, 50);
        EXPECT_TRUE(f.final) << skipMethodName(method);
        EXPECT_EQ(test::compareImages(expected.image, f.image).differing, 0u)
            << skipMethodName(method);
    }
}

TEST_F(Residency, FinalFrameEqualsTheAllResidentImage) {
    Camera camera = Camera::orbit(file_->desc(0), 40, 25, 2.0);
    for (Interpolation interp : {Interpolation::Nearest, Interpolation::Linear}) {
        RenderSettings s = settings(interp);
        std::unique_ptr<ResidencyManager> m = manager(mib(64), s);
        StreamedFrame f = renderStreaming(*m, raycaster(), &maps(), camera, s, 50);
        ASSERT_TRUE(f.final) << "frames " << f.frames;
        EXPECT_GT(f.frames, 1) << "the first frame cannot have had every brick resident";
        Image expected = allResident(camera, s);
        test::ImageDiff diff = test::compareImages(expected, f.image);
        if (interp == Interpolation::Nearest) {
            EXPECT_EQ(diff.differing, 0u);
        } else {
            EXPECT_LE(diff.maxAbs, 2.0);
        }
        if (diff.differing != 0 && interp == Interpolation::Nearest)
            test::writeComparison("residency_final", expected, f.image);
        EXPECT_LE(m->totals().gpuPeakBytes, mib(64));
        EXPECT_EQ(f.report.levelShift, 0);
    }
}

class BrickPoolGrowth : public test::GlTest {};

TEST_F(BrickPoolGrowth, GrowingKeepsEverySlotOnTheGpuCopyAndTheHostPath) {
    // 3x2 slots a layer, 8 layers, one allocated: slot s holds texels 1000 s + i.
    const int edge = 4;
    BrickPool pool(glm::ivec3(3, 2, 8), edge, VoxelType::U16, false, 1);
    ASSERT_EQ(pool.capacity(), 48);
    ASSERT_EQ(pool.allocatedSlots(), 6);
    const size_t texels = size_t(edge * edge * edge);
    auto payload = [&](int s) {
        std::vector<uint16_t> p(texels);
        for (size_t i = 0; i < texels; ++i) p[i] = uint16_t(1000 * s + int(i));
        return p;
    };
    int filled = 0;
    auto fill = [&](int upTo) {
        for (; filled < upTo; ++filled)
            pool.upload(filled, reinterpret_cast<const uint8_t*>(payload(filled).data()));
    };
    auto expectEveryFilledSlot = [&](const char* what) {
        glm::ivec3 size = pool.atlas().size();
        std::vector<uint16_t> atlas(size_t(size.x) * size_t(size.y) * size_t(size.z));
        pool.atlas().download(atlas.data(), atlas.size() * 2);
        for (int s = 0; s < filled; ++s) {
            glm::ivec3 o = pool.slotCoord(s) * edge;
            std::vector<uint16_t> want = payload(s);
            for (int z = 0; z < edge; ++z)
                for (int y = 0; y < edge; ++y)
                    for (int x = 0; x < edge; ++x) {
                        size_t at =
                            (size_t(o.z + z) * size_t(size.y) + size_t(o.y + y)) * size_t(size.x) +
                            size_t(o.x + x);
                        ASSERT_EQ(atlas[at], want[size_t((z * edge + y) * edge + x)])
                            << what << ": slot " << s;
                    }
        }
    };
    const uint64_t layerBytes = uint64_t(3 * 2) * BrickPool::slotBytes(edge, VoxelType::U16);
    fill(6);
    EXPECT_EQ(pool.reserve(5, 0), 0u) << "an allocated slot needs no growth";
    // Room for both atlases: copied on the GPU, and the peak is old + new.
    EXPECT_EQ(pool.reserve(6, uint64_t(1) << 30), 3 * layerBytes);
    EXPECT_EQ(pool.allocatedSlots(), 12);
    EXPECT_EQ(pool.bytes(), 2 * layerBytes);
    expectEveryFilledSlot("after the GPU copy");
    fill(12);
    // No room: through the host, the GPU holding only the new atlas; a slot three layers on
    // grows to what it needs when that is more than double.
    EXPECT_EQ(pool.reserve(40, 0), 7 * layerBytes);
    EXPECT_EQ(pool.allocatedSlots(), 42);
    expectEveryFilledSlot("after the host copy");
    fill(42);
    EXPECT_EQ(pool.reserve(47, 0), 8 * layerBytes) << "never past the arrangement";
    EXPECT_EQ(pool.allocatedSlots(), 48);
    fill(48);
    expectEveryFilledSlot("grown to the arrangement");
    pool.capAtAllocated();
    EXPECT_EQ(pool.capacity(), 48);
}

TEST_F(Residency, ThePoolGrowsWithTheBricksItHoldsAndDrawsTheAllResidentImage) {
    // The atlas starts with the pinned levels' layers and grows as bricks arrive, within the
    // budget at every frame (a roomy budget copies on the GPU, a tight one through the host).
    Camera camera = Camera::orbit(file_->desc(0), 40, 25, 2.0);
    RenderSettings s = settings(Interpolation::Nearest);
    Image expected = allResident(camera, s);
    std::unique_ptr<ResidencyManager> probe = manager(mib(64), s);
    uint64_t fixed =
        probe->accountedBytes() - probe->volume().pool->bytes() - uint64_t(probe->capacity()) * 8;
    probe.reset();
    for (uint64_t budget : {mib(64), fixed + (dataBricks() + 8) * (slotBytes() + 8)}) {
        std::unique_ptr<ResidencyManager> m = manager(budget, s);
        const BrickPool& pool = *m->volume().pool;
        int perLayer = pool.slotsPerAxis().x * pool.slotsPerAxis().y;
        EXPECT_LT(pool.allocatedSlots(), pool.capacity()) << budget;
        EXPECT_LT(pool.allocatedSlots(), m->pinnedSlots() + perLayer) << "only the pinned layers";
        int before = pool.allocatedSlots();
        StreamedFrame f = renderStreaming(
            *m, raycaster(), &maps(), camera, s, 50, [&](const Image&, const ResidencyReport& r) {
                EXPECT_LE(r.bricksResident, uint64_t(pool.allocatedSlots()));
                EXPECT_LE(m->accountedBytes(), budget);
                return true;
            });
        ASSERT_TRUE(f.final) << "frames " << f.frames;
        EXPECT_GT(pool.allocatedSlots(), before) << "the view needed more than the pinned levels";
        EXPECT_LT(uint64_t(pool.allocatedSlots()), 2 * f.report.bricksResident + uint64_t(perLayer))
            << "grown by doubling at most";
        EXPECT_LE(m->totals().gpuPeakBytes, budget);
        EXPECT_EQ(test::compareImages(expected, f.image).differing, 0u) << budget;
    }
}

TEST_F(Residency, AccountedMemoryNeverExceedsTheBudgetOnARandomPath) {
    RenderSettings s = settings(Interpolation::Linear, 48);
    uint64_t fixedGuess = mib(1.5);
    std::vector<uint64_t> budgets = {fixedGuess + 24 * slotBytes(), fixedGuess + 200 * slotBytes(),
                                     fixedGuess + (dataBricks() + 16) * slotBytes()};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> az(0, 360), el(-60, 60), dist(0.6, 2.5);
    for (uint64_t budget : budgets) {
        std::unique_ptr<ResidencyManager> m;
        try {
            m = manager(budget, s);
        } catch (const InputError& e) {
            ADD_FAILURE() << "budget " << budget << ": " << e.what();
            continue;
        }
        for (int frame = 0; frame < (test::quick() ? 50 : 200); ++frame) {
            // A new view every 5 frames, so that some views converge and some are cut short.
            static Camera camera;
            if (frame % 5 == 0) {
                camera = Camera::orbit(file_->desc(0), az(rng), el(rng), dist(rng));
                m->resetLevelShift();
            }
            m->beginFrame();
            raycaster().render(m->volume(), &maps(), camera, s);
            ResidencyReport r = m->endFrame(frame % 2 == 0);
            // Independently of the manager's own sum: every GPU object the frame holds.
            const GpuBrickedVolume& v = m->volume();
            uint64_t held = v.pool->bytes() + v.pageTable->bytes() + v.constants.bytes() +
                            v.feedback->bytes() + maps().bytes() + GpuRaycaster::frameBytes(s);
            ASSERT_LE(held, budget) << "frame " << frame;
            ASSERT_EQ(held, m->accountedBytes());
            ASSERT_LE(r.bricksResident, uint64_t(m->capacity()));
        }
        EXPECT_LE(m->totals().gpuPeakBytes, budget);
        EXPECT_GT(m->totals().bricksLoaded, 0u);
    }
}

TEST_F(Residency, TooSmallABudgetDrawsCoarserLevelsWithoutThrashing) {
    Camera camera = Camera::orbit(file_->desc(0), 40, 25, 1.6);
    RenderSettings s = settings(Interpolation::Linear);
    Image full = allResident(camera, s);
    // Room for the pinned coarse levels and a handful of bricks only.
    std::unique_ptr<ResidencyManager> probe = manager(mib(64), s);
    uint64_t fixed = probe->accountedBytes() - probe->volume().pool->bytes();
    uint64_t budget = fixed + uint64_t(probe->pinnedSlots() + 12) * (slotBytes() + 8);
    probe.reset();
    std::unique_ptr<ResidencyManager> m = manager(budget, s);
    std::vector<uint64_t> readPerFrame;
    StreamedFrame f = renderStreaming(*m, raycaster(), &maps(), camera, s, 40,
                                      [&](const Image&, const ResidencyReport& r) {
                                          readPerFrame.push_back(r.bytesRead);
                                          return true;
                                      });
    EXPECT_FALSE(f.final);
    EXPECT_TRUE(f.report.converged)
        << "frames " << f.frames << ": the view must settle, not thrash";
    EXPECT_LT(f.frames, 40);
    EXPECT_GT(f.report.levelShift, 0) << "the report says coarser levels were drawn";
    for (uint64_t bytes : readPerFrame) EXPECT_LE(bytes, uint64_t(m->capacity()) * slotBytes());
    EXPECT_LE(m->totals().gpuPeakBytes, budget);
    // What it converged to is exactly the all-resident view one shift coarser...
    GpuBrickedVolume all = uploadAllLevels(*file_, {true, 0}, 1.0);
    all.lod.levelShift = f.report.levelShift;
    Image coarser = raycaster().render(all, &maps(), camera, s);
    EXPECT_LE(test::compareImages(coarser, f.image).maxAbs, 2.0);
    // ...which for thin vessels averaged over 2^3 voxels is a dimmer picture of the full view.
    test::ImageDiff diff = test::compareImages(full, f.image);
    EXPECT_GT(diff.psnr, 12.0) << "level shift " << f.report.levelShift;
    if (diff.psnr <= 12.0) test::writeComparison("residency_too_small", full, f.image);
    EXPECT_GT(test::coverage(f.image), 0.05);
}

TEST_F(Residency, TheHostCacheServesBricksTheGpuEvicted) {
    // Two close views of opposite corners, a pool that holds one view's bricks but not both:
    // going back to the first view reloads its bricks, from the host cache when it has one.
    RenderSettings s = settings(Interpolation::Nearest, 48);
    auto corner = [&](glm::dvec3 at, glm::dvec3 from) {
        Camera c;
        c.center = file_->desc(0).origin + at;
        c.eye = c.center + from;
        c.up = {0, 1, 0};
        c.fovDegrees = 25;
        return c;
    };
    Camera a = corner({20, 20, 20}, {-40, -30, -50}), b = corner({76, 76, 76}, {40, 30, 50});
    WorkingSet wa = measureWorkingSet(*file_, raycaster(), &maps(), a, s, 1e-6);
    WorkingSet wb = measureWorkingSet(*file_, raycaster(), &maps(), b, s, 1e-6);
    ASSERT_GT(wa.levels[0].bricks, 4u);
    ASSERT_GT(wb.levels[0].bricks, 4u);
    std::unique_ptr<ResidencyManager> probe = manager(mib(64), s, 1e-6);
    uint64_t fixed =
        probe->accountedBytes() - probe->volume().pool->bytes() - uint64_t(probe->capacity()) * 8;
    uint64_t pinned = uint64_t(probe->pinnedSlots());
    probe.reset();
    uint64_t slots = pinned + std::max(wa.total.bricks, wb.total.bricks) + 2;
    ASSERT_LT(slots, pinned + wa.total.bricks + wb.total.bricks)
        << "the views must not fit together";
    uint64_t reread[2];
    for (int cached = 0; cached < 2; ++cached) {
        ResidencyOptions o;
        o.gpuBudget = fixed + slots * (slotBytes() + 8);
        o.otherGpuBytes = maps().bytes() + GpuRaycaster::frameBytes(s);
        o.linearFilter = false;
        o.lodBias = 1e-6;
        o.hostBudget = cached ? mib(32) : 0;
        ResidencyManager m(*file_, std::make_shared<BrkFileReader>(*file_), o);
        ASSERT_TRUE(renderStreaming(m, raycaster(), &maps(), a, s, 30).final);
        ASSERT_TRUE(renderStreaming(m, raycaster(), &maps(), b, s, 30).final);
        uint64_t before = m.totals().bytesRead;
        StreamedFrame back = renderStreaming(m, raycaster(), &maps(), a, s, 30);
        ASSERT_TRUE(back.final);
        reread[cached] = m.totals().bytesRead - before;
        EXPECT_GT(m.totals().evictions, 0u);
    }
    EXPECT_GT(reread[0], 0u) << "without a cache the first view's evicted bricks are read again";
    EXPECT_EQ(reread[1], 0u) << "with one they come from host memory";
}

TEST_F(Residency, ABudgetBelowTheFixedPartsIsAClearError) {
    RenderSettings s = settings(Interpolation::Linear);
    try {
        manager(mib(0.1), s);
        FAIL() << "a 0.1 MiB budget was accepted";
    } catch (const InputError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(path_), std::string::npos) << what;
        EXPECT_NE(what.find("needs at least"), std::string::npos) << what;
    }
}

/// The real reader, failing on purpose at chosen bricks.
class FaultyReader : public BrickReader {
  public:
    FaultyReader(const BrkFile& file, std::vector<std::pair<int, size_t>> failRead,
                 std::vector<std::pair<int, size_t>> shortRead)
        : real_(file), failRead_(std::move(failRead)), shortRead_(std::move(shortRead)) {}
    Brick read(int level, size_t index) const override {
        std::pair<int, size_t> key(level, index);
        if (std::find(failRead_.begin(), failRead_.end(), key) != failRead_.end())
            throw IoError("faulty.brk", "read failed (EIO) at level " + std::to_string(level));
        Brick b = real_.read(level, index);
        if (std::find(shortRead_.begin(), shortRead_.end(), key) != shortRead_.end())
            throw IoError("faulty.brk", "short read: " + std::to_string(b.payload.size() / 2) +
                                            " of " + std::to_string(b.payload.size()) + " bytes");
        return b;
    }

  private:
    BrkFileReader real_;
    std::vector<std::pair<int, size_t>> failRead_, shortRead_;
};

TEST_F(Residency, BadBricksAreReportedOnceAndDrawnCoarser) {
    Camera camera = Camera::orbit(file_->desc(0), 40, 25, 2.0);
    RenderSettings s = settings(Interpolation::Nearest);
    // Random Data bricks of level 0: some fail to read, some read short.
    std::vector<size_t> data;
    for (size_t i = 0; i < file_->layout(0).brickCount(); ++i)
        if (BrickKind(file_->record(0, i).kind) == BrickKind::Data) data.push_back(i);
    std::mt19937 rng(3);
    std::shuffle(data.begin(), data.end(), rng);
    ASSERT_GT(data.size(), 20u);
    std::vector<std::pair<int, size_t>> failRead, shortRead;
    for (size_t k = 0; k < 6; ++k) failRead.emplace_back(0, data[k]);
    for (size_t k = 6; k < 12; ++k) shortRead.emplace_back(0, data[k]);
    auto reader = std::make_shared<FaultyReader>(*file_, failRead, shortRead);
    std::unique_ptr<ResidencyManager> m = manager(mib(64), s, 1e-6, reader);
    StreamedFrame f = renderStreaming(*m, raycaster(), &maps(), camera, s, 50);
    EXPECT_TRUE(f.final) << "bad bricks must not keep the view from finishing";
    EXPECT_GT(m->totals().badBricks, 0u);
    EXPECT_EQ(m->totals().errors.size(), m->totals().badBricks)
        << "each bad brick is reported once";
    for (const std::string& e : m->totals().errors) {
        EXPECT_NE(e.find(path_), std::string::npos) << e;
        EXPECT_NE(e.find("brick ("), std::string::npos) << e;
    }
    EXPECT_GT(f.stats.bricksCoarser, 0u) << "bad bricks are drawn from a coarser level";
    EXPECT_GT(test::coverage(f.image), 0.05);
}

TEST_F(Residency, FlippedBitsOnDiskAreCaughtByTheChecksum) {
    // A copy of the file with a bit flipped in the payload of several Data bricks.
    std::string copy = (fs::path(path_).parent_path() / "flipped.brk").string();
    fs::copy_file(path_, copy, fs::copy_options::overwrite_existing);
    std::vector<size_t> data;
    for (size_t i = 0; i < file_->layout(0).brickCount(); ++i)
        if (BrickKind(file_->record(0, i).kind) == BrickKind::Data) data.push_back(i);
    {
        std::fstream io(copy, std::ios::in | std::ios::out | std::ios::binary);
        for (size_t k = 0; k < data.size(); k += 5) {
            const brk::BrickRecord& r = file_->record(0, data[k]);
            uint64_t at = r.payloadOffset + r.storedSize / 2;
            io.seekg(std::streamoff(at));
            char c = 0;
            io.read(&c, 1);
            c = char(c ^ 0x10);
            io.seekp(std::streamoff(at));
            io.write(&c, 1);
        }
    }
    BrkFile flipped(copy);
    RenderSettings s = settings(Interpolation::Nearest);
    ResidencyOptions o;
    o.gpuBudget = mib(64);
    o.otherGpuBytes = maps().bytes() + GpuRaycaster::frameBytes(s);
    o.linearFilter = false;
    o.lodBias = 1e-6;
    ResidencyManager m(flipped, std::make_shared<BrkFileReader>(flipped), o);
    StreamedFrame f = renderStreaming(m, raycaster(), &maps(),
                                      Camera::orbit(flipped.desc(0), 40, 25, 2.0), s, 50);
    EXPECT_TRUE(f.final);
    EXPECT_GT(m.totals().badBricks, 0u);
    ASSERT_FALSE(m.totals().errors.empty());
    EXPECT_NE(m.totals().errors[0].find("checksum"), std::string::npos) << m.totals().errors[0];
}

/// The real reader, slow on every other brick: reads finish in another order than they
/// were queued whenever more than one loader thread runs.
class UnevenReader : public BrickReader {
  public:
    explicit UnevenReader(const BrkFile& file) : real_(file) {}
    Brick read(int level, size_t index) const override {
        if (index % 2 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
        return real_.read(level, index);
    }

  private:
    BrkFileReader real_;
};

TEST_F(Residency, WhereBricksLandDoesNotDependOnTheLoaderThreads) {
    // Hardware filtering rounds its weights by texel position, so a streamed image is
    // reproducible only if every brick lands in the same slot: uploads follow the bricks'
    // order (coarser first, then by id), not the order the threads finish reads in.
    RenderSettings s = settings(Interpolation::Linear);
    Camera camera = Camera::orbit(file_->desc(0), 40, 25, 2.0);
    std::vector<uint32_t> tables[2];
    Image images[2];
    for (int run = 0; run < 2; ++run) {
        ResidencyOptions o;
        o.gpuBudget = mib(64);
        o.otherGpuBytes = maps().bytes() + GpuRaycaster::frameBytes(s);
        o.lodBias = 1e-6;
        o.uploadBudget = mib(0.1);  // several frames, several batches of reads
        o.loaderThreads = run == 0 ? 1 : 4;
        ResidencyManager m(*file_, std::make_shared<UnevenReader>(*file_), o);
        StreamedFrame f = renderStreaming(m, raycaster(), &maps(), camera, s, 200);
        ASSERT_TRUE(f.final) << "run " << run;
        ASSERT_GT(f.frames, 2);
        const PageTable& table = *m.volume().pageTable;
        glm::ivec3 d = table.gridDims();
        for (int z = 0; z < d.z; ++z)
            for (int y = 0; y < d.y; ++y)
                for (int x = 0; x < d.x; ++x) tables[run].push_back(table.get({x, y, z}));
        images[run] = f.image;
    }
    EXPECT_TRUE(tables[0] == tables[1]) << "the page tables differ";
    EXPECT_EQ(test::compareImages(images[0], images[1]).differing, 0u);
}

TEST(ResidencyLarge, SixteenTimesMoreBricksThanSlotsRendersTheFittingView) {
    test::context();
    // 4096 level-0 bricks of 8^3; a pool of a sixteenth of them; a close view of one corner.
    std::string path = test::brickedFile("gen:rock:128", 8, "rock128_b8");
    BrkFile file(path);
    uint64_t bricks = file.layout(0).brickCount();
    RenderSettings s = settings(Interpolation::Nearest, 48);
    s.transferFunction = TransferFunction::parse("ramp:0.3:0.9");
    GpuSkipMaps maps(ShaderLibrary(), file.regionGrid(0, file.metadata().regionSize),
                     file.layout(0).gridDims(), file.layout(0).brickSize);
    ResidencyOptions o;
    uint64_t slot = BrickPool::slotBytes(file.layout(0).storedEdge(), file.desc(0).type) + 8;
    o.otherGpuBytes = maps.bytes() + GpuRaycaster::frameBytes(s);
    o.linearFilter = false;
    o.lodBias = 1.0;
    // Measure the fixed parts with a generous budget, then size the pool to bricks / 16.
    o.gpuBudget = mib(256);
    uint64_t fixed;
    {
        ResidencyManager probe(file, std::make_shared<BrkFileReader>(file), o);
        fixed = probe.accountedBytes() - probe.volume().pool->bytes() -
                uint64_t(probe.capacity()) * 8;  // the per-slot feedback words
    }
    o.gpuBudget = fixed + (bricks / 16) * slot;
    ResidencyManager m(file, std::make_shared<BrkFileReader>(file), o);
    EXPECT_LE(uint64_t(m.capacity()) * 16, bricks);
    GpuRaycaster raycaster;
    // Opaque enough that rays terminate early: the view needs the bricks near one corner.
    s.earlyTermination = 0.9;
    Camera camera;
    camera.eye = file.desc(0).origin + glm::dvec3(-10, -12, -15);
    camera.center = file.desc(0).center();
    camera.up = {0, 1, 0};
    camera.fovDegrees = 20;
    StreamedFrame f = renderStreaming(m, raycaster, &maps, camera, s, 60);
    ASSERT_TRUE(f.final) << "frames " << f.frames << " shift " << f.report.levelShift;
    GpuBrickedVolume all = uploadAllLevels(file, {false, 0}, 1.0);
    Image expected = raycaster.render(all, &maps, camera, s);
    EXPECT_EQ(test::compareImages(expected, f.image).differing, 0u);
    EXPECT_GT(test::coverage(expected), 0.05);
    EXPECT_LE(m.totals().gpuPeakBytes, o.gpuBudget);
}

}  // namespace
}  // namespace brickray
