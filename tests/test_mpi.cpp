// Distributed rendering over MPI (issue 17), run as `mpirun -np N test_mpi`: every rank renders
// its part of the k-d split and rank 0 checks the composited frame against one process's frame
// (bit for bit with exact compositing, and always for the isosurface and MIP) and against the
// same parts rendered in one process (renderInParts: bit for bit in both modes, since parallel
// compositing pairs the parts alike). Each rank streams under its own budget; a tight one
// streams over several frames to the same final image.
#include <cmath>
#include <cstring>
#include <memory>

#include <brickray/distributed/mpi_render.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

class MpiEnvironment : public ::testing::Environment {
  public:
    void SetUp() override {
        session_ = std::make_unique<MpiSession>();
        // One report, rank 0's: the others print nothing and fail through their exit code.
        if (MpiSession::rank() != 0) {
            auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
            delete listeners.Release(listeners.default_result_printer());
        }
    }
    void TearDown() override { session_.reset(); }

  private:
    std::unique_ptr<MpiSession> session_;
};
[[maybe_unused]] ::testing::Environment* const kMpi =
    ::testing::AddGlobalTestEnvironment(new MpiEnvironment);

class MpiRender : public test::GlTest {
  protected:
    static const BrkFile& file() {
        // Every rank bricks it (to a temporary of its own, renamed): the same bytes.
        static BrkFile f(test::brickedFile("gen:vessels:50x37x43", 8, "distributed_vessels"));
        return f;
    }
    static ResidencyOptions options(Interpolation interp, uint64_t budget = 64ull << 20) {
        ResidencyOptions o;
        o.gpuBudget = budget;
        o.linearFilter = usesHardwareFilter(interp);
        return o;
    }
    static RenderSettings settingsFor(RenderMode mode, SkipMethod method, Interpolation interp) {
        RenderSettings s = test::rampSettings(interp, 40);
        s.mode = mode, s.method = method;
        const VolumeDesc& d = file().desc(0);
        s.isoValue = d.valueMin + 0.45 * (d.valueMax - d.valueMin);
        return s;
    }
    /// One process's streamed frame (rank 0 only).
    static PartResult whole(const RenderSettings& settings, const Camera& camera,
                            const ResidencyOptions& o) {
        StreamingVolume v =
            openStreaming(file(), std::make_shared<BrkFileReader>(file()), settings, o);
        RenderSettings s = settings;
        s.regionSize = v.regionSize;
        StreamedFrame f =
            renderStreaming(*v.residency, test::raycaster(), v.maps.get(), camera, s, 100);
        EXPECT_TRUE(f.final);
        PartResult r;
        r.image = f.image, r.depth = f.depth;
        return r;
    }
    /// The frame over MPI; on rank 0 checked against one process and the in-process parts.
    void check(const RenderSettings& s, const Camera& camera, CompositeMode mode,
               const ResidencyOptions& o, const std::string& what) {
        DistributedRenderer renderer(MPI_COMM_WORLD, file(),
                                     std::make_shared<BrkFileReader>(file()), s, o, mode);
        PartResult frame = renderer.render(camera, 100);
        if (renderer.rank() != 0) return;
        for (const RankFrameStats& r : renderer.rankStats()) {
            EXPECT_TRUE(r.final) << what;
            EXPECT_LE(r.gpuPeakBytes, o.gpuBudget) << what;
        }
        PartResult one = whole(s, camera, o);
        ASSERT_GT(test::coverage(one.image), 0.05) << "a blank frame tests nothing";
        PartResult parts = renderInParts(file(), std::make_shared<BrkFileReader>(file()), camera, s,
                                         o, renderer.size(), mode, 100, &test::raycaster());
        auto sameBits = [&](const PartResult& a, const PartResult& b, const std::string& which) {
            ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size()) << which;
            EXPECT_EQ(std::memcmp(a.image.pixels.data(), b.image.pixels.data(),
                                  a.image.pixels.size() * sizeof(glm::vec4)),
                      0)
                << what << ": " << which;
            EXPECT_EQ(std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)),
                      0)
                << what << ": " << which << " depth";
        };
        sameBits(frame, parts, "the in-process parts");
        if (mode == CompositeMode::Exact || s.mode != RenderMode::Dvr) {
            sameBits(frame, one, "one process");
        } else {
            double worst = 0;
            for (size_t i = 0; i < one.image.pixels.size(); ++i)
                for (int c = 0; c < 4; ++c)
                    worst = std::max(
                        worst, double(std::abs(one.image.pixels[i][c] - frame.image.pixels[i][c])));
            EXPECT_LE(worst, 1e-5) << what;
        }
    }
};

TEST_F(MpiRender, EveryModeEqualsOneProcess) {
    const VolumeDesc& d = file().desc(0);
    const Camera views[] = {Camera::orbit(d, 30, 20, 2.2), Camera::orbit(d, 110, 60, 0.3)};
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip})
        for (Interpolation interp : {Interpolation::Nearest, Interpolation::LinearExact})
            for (SkipMethod method : {SkipMethod::None, SkipMethod::ChebyshevAniso})
                for (size_t c = 0; c < 2; ++c) {
                    if (test::quick() && (interp == Interpolation::Nearest) != (c == 1)) continue;
                    std::string what = "mode " + std::to_string(int(mode)) + " interp " +
                                       std::to_string(int(interp)) + " " +
                                       std::string(skipMethodName(method)) + " camera " +
                                       std::to_string(c);
                    RenderSettings s = settingsFor(mode, method, interp);
                    check(s, views[c], CompositeMode::Exact, options(interp), what + " exact");
                    if (mode == RenderMode::Dvr)
                        check(s, views[c], CompositeMode::Parallel, options(interp),
                              what + " parallel");
                }
}

TEST_F(MpiRender, EachRankStreamsUnderItsOwnBudgetToTheSameFinalFrame) {
    RenderSettings s =
        settingsFor(RenderMode::Dvr, SkipMethod::ChebyshevAniso, Interpolation::LinearExact);
    ResidencyOptions tight = options(Interpolation::LinearExact, 6ull << 20);
    tight.uploadBudget = 64 << 10;
    check(s, Camera::orbit(file().desc(0), 30, 20, 2.2), CompositeMode::Exact, tight, "tight");
}

}  // namespace
}  // namespace brickray
