/// @file mpi_render.h
/// Distributed rendering over MPI (sort-last): every process opens the same .brk file, takes
/// one part of the k-d split (splitBrkFile) and streams only the bricks its rays ask for under
/// its own GPU budget; the parts are composited front to back in the visibility order of the
/// camera, and rank 0 gets the frame. Built with BRICKRAY_MPI.
#pragma once

#include <mpi.h>

#include <memory>
#include <string>
#include <vector>

#include <brickray/distributed/part_render.h>

namespace brickray {

/// MPI for the life of the process when it was launched by mpirun (OpenMPI's or PMIx's
/// environment), nothing otherwise: a plain `brickray` never starts MPI.
class MpiSession {
  public:
    MpiSession(int& argc, char**& argv);
    /// Starts MPI whether or not mpirun launched the process (test programs under mpirun).
    MpiSession();
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;
    /// MPI was started (the process was launched by mpirun).
    static bool active();
    /// This process's rank and the number of processes (0 and 1 when not active).
    static int rank();
    static int size();
    /// Ends every process of the job with `code` (after an error on one rank, so that the
    /// others do not wait for it forever).
    [[noreturn]] static void abort(int code);

  private:
    bool started_ = false;
};

/// What one process did for a frame.
struct RankFrameStats {
    double renderMs = 0;  ///< rendering its part, streaming included (wall)
    /// exact: waiting for the parts in front; parallel: for every part to be drawn (the spread
    /// of their render times)
    double waitMs = 0;
    double compositeMs = 0;  ///< receiving and compositing (wall)
    uint64_t bytesSent = 0, bytesReceived = 0;
    uint64_t gpuPeakBytes = 0;  ///< its residency manager's peak, over its life
    uint64_t gpuBudgetBytes = 0;
    uint64_t bytesRead = 0;  ///< of the file, over its life
    uint64_t bricksResident = 0;
    uint64_t samples = 0;
    uint64_t peakRssKiB = 0;  ///< the process's peak resident memory so far
    int frames = 0;           ///< streamed frames of the part
    int final = 0;            ///< its last frame was final
};

/// The parts of a .brk file's frames over the processes of `comm`: one per process.
class DistributedRenderer {
  public:
    /// Splits the file (every process computes the same split) and opens this process's
    /// part for streaming under `options`. Needs a current GL context.
    DistributedRenderer(MPI_Comm comm, const BrkFile& file,
                        const std::shared_ptr<const BrickReader>& reader,
                        const RenderSettings& settings, const ResidencyOptions& options,
                        CompositeMode mode);
    /// Renders one frame, every process together; rank 0 gets the whole frame (its stats
    /// summed over the parts), the others an empty result.
    PartResult render(const Camera& camera, int maxFrames);
    /// Every process's stats of the last frame, on rank 0 (empty elsewhere).
    const std::vector<RankFrameStats>& rankStats() const { return rankStats_; }
    const KdTree& tree() const { return tree_; }
    /// The settings frames are rendered with (the part's, with the maps' region size).
    const RenderSettings& settings() const { return settings_; }
    const StreamingVolume& volume() const { return volume_; }
    CompositeMode mode() const { return mode_; }
    int rank() const { return rank_; }
    int size() const { return size_; }

  private:
    MPI_Comm comm_;
    int rank_ = 0, size_ = 1;
    const BrkFile& file_;
    CompositeMode mode_;
    KdTree tree_;
    RenderSettings settings_;
    StreamingVolume volume_;
    std::unique_ptr<GpuRaycaster> raycaster_;
    std::vector<RankFrameStats> rankStats_;
};

/// The stats of a distributed frame as JSON: the frame's (summed over the parts), the
/// compositing mode, the split, and per rank the RankFrameStats.
std::string distributedStatsJson(const PartResult& frame, const DistributedRenderer& renderer);

}  // namespace brickray
