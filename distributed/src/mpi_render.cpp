#include <brickray/distributed/mpi_render.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <brickray/core/error.h>

namespace brickray {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// Launched by mpirun: OpenMPI's or PMIx's variables are set.
bool launchedByMpirun() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
        if (const char* v = std::getenv(name); v && *v) return true;
    return false;
}

constexpr int kTagSize = 17, kTagBytes = 18;
constexpr size_t kChunk = size_t(1) << 30;  // MPI counts are ints

void check(int code, const char* what) {
    if (code != MPI_SUCCESS) throw Error(std::string("MPI: ") + what + " failed");
}

void sendBytes(MPI_Comm comm, int to, const std::vector<uint8_t>& bytes, uint64_t& sent) {
    uint64_t size = bytes.size();
    check(MPI_Send(&size, 1, MPI_UINT64_T, to, kTagSize, comm), "MPI_Send");
    for (size_t at = 0; at < bytes.size(); at += kChunk) {
        int count = int(std::min(kChunk, bytes.size() - at));
        check(MPI_Send(bytes.data() + at, count, MPI_BYTE, to, kTagBytes, comm), "MPI_Send");
    }
    sent += sizeof size + size;
}

std::vector<uint8_t> receiveBytes(MPI_Comm comm, int from, uint64_t& received) {
    uint64_t size = 0;
    check(MPI_Recv(&size, 1, MPI_UINT64_T, from, kTagSize, comm, MPI_STATUS_IGNORE), "MPI_Recv");
    std::vector<uint8_t> bytes(size);
    for (size_t at = 0; at < bytes.size(); at += kChunk) {
        int count = int(std::min(kChunk, bytes.size() - at));
        check(
            MPI_Recv(bytes.data() + at, count, MPI_BYTE, from, kTagBytes, comm, MPI_STATUS_IGNORE),
            "MPI_Recv");
    }
    received += sizeof size + size;
    return bytes;
}

uint64_t peakRssKiB() {
    struct rusage usage {};
    ::getrusage(RUSAGE_SELF, &usage);
    return uint64_t(usage.ru_maxrss);
}

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
    if (!launchedByMpirun()) return;
    int provided = 0;
    // Only the main thread calls MPI; the loader threads never do.
    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
        std::fprintf(stderr, "brickray: error: MPI_Init failed\n");
        std::exit(1);
    }
    started_ = true;
}

MpiSession::MpiSession() {
    int provided = 0;
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw Error("MPI_Init failed");
    started_ = true;
}

MpiSession::~MpiSession() {
    if (started_) MPI_Finalize();
}

bool MpiSession::active() {
    int initialized = 0, finalized = 0;
    MPI_Initialized(&initialized);
    MPI_Finalized(&finalized);
    return initialized && !finalized;
}

int MpiSession::rank() {
    int r = 0;
    if (active()) MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int MpiSession::size() {
    int s = 1;
    if (active()) MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
}

void MpiSession::abort(int code) {
    if (active()) MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);
}

DistributedRenderer::DistributedRenderer(MPI_Comm comm, const BrkFile& file,
                                         const std::shared_ptr<const BrickReader>& reader,
                                         const RenderSettings& settings,
                                         const ResidencyOptions& options, CompositeMode mode)
    : comm_(comm), file_(file), mode_(mode) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    tree_ = splitBrkFile(file, size_);
    settings_ = partSettings(settings, partBox(tree_, rank_), mode);
    volume_ = openStreaming(file, reader, settings_, options);
    settings_.regionSize = volume_.regionSize;
    if (resumesParts(settings_, mode_)) settings_.part->resume.reset();
    raycaster_ = std::make_unique<GpuRaycaster>();
}

PartResult DistributedRenderer::render(const Camera& camera, int maxFrames) {
    const std::vector<int> order = visibilityOrder(tree_, file_.desc(0).toBox(camera.eye));
    const int pos = int(std::find(order.begin(), order.end(), rank_) - order.begin());
    RankFrameStats mine;
    RenderSettings s = settings_;
    PartResult result;
    auto rendered = [&](PartResult r, Clock::time_point start) {
        mine.renderMs = msSince(start);
        mine.samples = r.stats.samples;
        return r;
    };
    ResidencyReport report;
    if (resumesParts(s, mode_)) {
        // A chain in visibility order: each part continues the rays of the ones in front.
        auto waited = Clock::now();
        if (pos > 0) {
            PartResult inFront =
                unpackPart(receiveBytes(comm_, order[size_t(pos - 1)], mine.bytesReceived));
            auto frame = std::make_shared<PartFrame>();
            frame->image = std::move(inFront.image);
            frame->depth = std::move(inFront.depth);
            s.part->resume = frame;
            result.stats = inFront.stats;  // the chain's sums so far
            result.frames = inFront.frames;
        }
        mine.waitMs = msSince(waited);
        RenderStats before = result.stats;
        int framesBefore = result.frames;
        auto start = Clock::now();
        result = rendered(renderPart(volume_, *raycaster_, camera, s, maxFrames, &report), start);
        addPartStats(result.stats, before);
        result.frames += framesBefore;
        auto composite = Clock::now();
        if (pos + 1 < size_)
            sendBytes(comm_, order[size_t(pos + 1)], packPart(result), mine.bytesSent);
        else if (rank_ != 0)
            sendBytes(comm_, 0, packPart(result), mine.bytesSent);
        if (rank_ == 0 && order.back() != 0)
            result = unpackPart(receiveBytes(comm_, order.back(), mine.bytesReceived));
        mine.compositeMs = msSince(composite);
    } else {
        auto start = Clock::now();
        result = rendered(renderPart(volume_, *raycaster_, camera, s, maxFrames, &report), start);
        // Every part drawn first, so that compositeMs is the compositing alone and waitMs the
        // spread of the parts' render times (the tree would wait for the slowest anyway).
        auto waited = Clock::now();
        check(MPI_Barrier(comm_), "MPI_Barrier");
        mine.waitMs = msSince(waited);
        // A binary tree along the visibility order, compositeTree's pairs: at stride k the run
        // of positions [a, a + k) goes over the run [a + k, a + 2k) behind it. A run is held by
        // rank 0's position when it lies in the run, else by its first position, so that the
        // frame ends on rank 0 with no last transfer; which rank of a pair computes the "over"
        // does not change its bits.
        const int root = int(std::find(order.begin(), order.end(), 0) - order.begin());
        auto holder = [&](int first, int length) {
            return root >= first && root < first + length ? root : first;
        };
        auto composite = Clock::now();
        for (int stride = 1; stride < size_; stride *= 2) {
            const int a = pos / (2 * stride) * (2 * stride), b = a + stride;
            const bool front = pos < b;
            if (pos != holder(front ? a : b, stride)) break;  // sent at a finer stride
            if (b >= size_) continue;                         // no run behind: pass it up
            const int partner = front ? holder(b, stride) : holder(a, stride);
            if (pos != holder(a, 2 * stride)) {
                sendBytes(comm_, order[size_t(partner)], packPart(result), mine.bytesSent);
                break;
            }
            PartResult other =
                unpackPart(receiveBytes(comm_, order[size_t(partner)], mine.bytesReceived));
            if (front) {
                compositeBehind(s.mode, result, other);
            } else {
                compositeBehind(s.mode, other, result);
                result = std::move(other);
            }
        }
        mine.compositeMs = msSince(composite);
    }
    const ResidencyTotals& totals = volume_.residency->totals();
    mine.gpuPeakBytes = totals.gpuPeakBytes;
    mine.gpuBudgetBytes = volume_.residency->budget();
    mine.bytesRead = totals.bytesRead;
    mine.bricksResident = report.bricksResident;
    mine.frames = int(totals.frames);
    mine.final = report.final ? 1 : 0;
    mine.peakRssKiB = peakRssKiB();
    rankStats_.assign(rank_ == 0 ? size_t(size_) : 0, RankFrameStats{});
    check(MPI_Gather(&mine, int(sizeof mine), MPI_BYTE, rankStats_.data(), int(sizeof mine),
                     MPI_BYTE, 0, comm_),
          "MPI_Gather");
    if (rank_ != 0) return PartResult{};
    return result;
}

std::string distributedStatsJson(const PartResult& frame, const DistributedRenderer& renderer) {
    std::string json = statsJson(frame.stats);
    json.pop_back();  // the closing brace
    std::ostringstream out;
    // Iso and MIP pick one part's pixel either way; the mode matters to DVR only.
    const char* compositing =
        renderer.settings().mode == RenderMode::Dvr ? compositeModeName(renderer.mode()) : "select";
    out << json << ", \"ranks\": " << renderer.size() << ", \"compositing\": \"" << compositing
        << "\", \"per_rank\": [";
    const std::vector<RankFrameStats>& ranks = renderer.rankStats();
    for (size_t r = 0; r < ranks.size(); ++r) {
        const RankFrameStats& s = ranks[r];
        RenderPart box = partBox(renderer.tree(), int(r));
        out << (r ? ", " : "") << "{\"rank\": " << r << ", \"render_ms\": " << s.renderMs
            << ", \"wait_ms\": " << s.waitMs << ", \"composite_ms\": " << s.compositeMs
            << ", \"bytes_sent\": " << s.bytesSent << ", \"bytes_received\": " << s.bytesReceived
            << ", \"gpu_peak_bytes\": " << s.gpuPeakBytes
            << ", \"gpu_budget_bytes\": " << s.gpuBudgetBytes << ", \"bytes_read\": " << s.bytesRead
            << ", \"bricks_resident\": " << s.bricksResident << ", \"samples\": " << s.samples
            << ", \"peak_rss_kib\": " << s.peakRssKiB << ", \"frames\": " << s.frames
            << ", \"final\": " << (s.final ? "true" : "false") << ", \"box\": [";
        for (int a = 0; a < 3; ++a) {
            auto coord = [](double v) {
                return std::isinf(v) ? std::string(v < 0 ? "\"-inf\"" : "\"inf\"")
                                     : std::to_string(int64_t(v));
            };
            out << (a ? ", " : "") << "[" << coord(box.lo[a]) << ", " << coord(box.hi[a]) << "]";
        }
        out << "]}";
    }
    out << "]}";
    return out.str();
}

}  // namespace brickray
