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

#include "distributed_test_util.h"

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
    static const BrkFile& file() { return test::distributedFile(); }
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
        PartResult one = test::wholeFrame(s, camera, o);
        ASSERT_GT(test::coverage(one.image), 0.05) << "a blank frame tests nothing";
        test::expectSameBits(frame, test::framePartsInProcess(s, camera, o, renderer.size(), mode),
                             what + ": the in-process parts");
        if (mode == CompositeMode::Exact || s.mode != RenderMode::Dvr)
            test::expectSameBits(frame, one, what + ": one process");
        else
            EXPECT_LE(test::largestDifference(one.image, frame.image), 1e-5) << what;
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
                    RenderSettings s = test::distributedSettings(mode, method, interp);
                    check(s, views[c], CompositeMode::Exact, test::distributedOptions(interp),
                          what + " exact");
                    if (mode == RenderMode::Dvr)
                        check(s, views[c], CompositeMode::Parallel,
                              test::distributedOptions(interp), what + " parallel");
                }
}

TEST_F(MpiRender, EachRankStreamsUnderItsOwnBudgetToTheSameFinalFrame) {
    RenderSettings s = test::distributedSettings(RenderMode::Dvr, SkipMethod::ChebyshevAniso,
                                                 Interpolation::LinearExact);
    ResidencyOptions tight = test::distributedOptions(Interpolation::LinearExact, 6ull << 20);
    tight.uploadBudget = 64 << 10;
    check(s, Camera::orbit(file().desc(0), 30, 20, 2.2), CompositeMode::Exact, tight, "tight");
}

}  // namespace
}  // namespace brickray
