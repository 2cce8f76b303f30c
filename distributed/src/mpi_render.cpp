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
/// Exact compositing pipelines the chain of parts over bands of image rows: this many per rank,
/// so that the chain's fill and drain (one band per part) is a small share of the frame.
constexpr int kExactBandsPerRank = 4;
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
        // A chain in visibility order: each part continues the rays of the ones in front, band
        // of rows by band, so that while a part draws band b the part behind it draws b - 1.
        const int width = s.width, height = s.height;
        const int bands = std::min(height, kExactBandsPerRank * size_);
        const size_t pixels = size_t(width) * size_t(height);
        auto inFront = std::make_shared<PartFrame>();
        inFront->image = Image(width, height);
        inFront->depth.assign(pixels, std::numeric_limits<float>::infinity());
        result.image = Image(width, height);
        result.depth.assign(pixels, std::numeric_limits<float>::infinity());
        double renderMs = 0, waitMs = 0, compositeMs = 0;
        for (int band = 0; band < bands; ++band) {
            const int y0 = int(int64_t(height) * band / bands);
            const int y1 = int(int64_t(height) * (band + 1) / bands);
            auto waited = Clock::now();
            PartResult before;  // the chain's rows and sums so far
            if (pos > 0) {
                before =
                    unpackPart(receiveBytes(comm_, order[size_t(pos - 1)], mine.bytesReceived));
                PartResult frontRows;
                frontRows.image = std::move(before.image);
                frontRows.depth = std::move(before.depth);
                PartResult view;  // pasteRows wants a PartResult: the resume frame's two arrays
                view.image = std::move(inFront->image), view.depth = std::move(inFront->depth);
                pasteRows(view, frontRows, y0);
                inFront->image = std::move(view.image), inFront->depth = std::move(view.depth);
            }
            waitMs += msSince(waited);
            s.part->resume = pos > 0 ? inFront : nullptr;
            s.part->rowBegin = y0, s.part->rowEnd = y1;
            auto start = Clock::now();
            PartResult rows =
                cropRows(renderPart(volume_, *raycaster_, camera, s, maxFrames, &report), y0, y1);
            renderMs += msSince(start);
            mine.samples += rows.stats.samples;
            addPartStats(rows.stats, before.stats);
            rows.frames += before.frames;
            auto composite = Clock::now();
            if (pos + 1 < size_)
                sendBytes(comm_, order[size_t(pos + 1)], packPart(rows), mine.bytesSent);
            else if (rank_ != 0)
                sendBytes(comm_, 0, packPart(rows), mine.bytesSent);
            if (rank_ == 0) {
                if (order.back() != 0)
                    rows = unpackPart(receiveBytes(comm_, order.back(), mine.bytesReceived));
                pasteRows(result, rows, y0);
                result.stats.rays += rows.stats.rays;  // addPartStats counts a frame's rays once
                addPartStats(result.stats, rows.stats);
                result.frames += rows.frames;
            }
            compositeMs += msSince(composite);
        }
        mine.renderMs = renderMs, mine.waitMs = waitMs, mine.compositeMs = compositeMs;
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
