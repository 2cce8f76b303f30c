// The soak of the out-of-core path (issue 15): frames of random camera, transfer function,
// skip method, mode, budget and level-of-detail changes over a streamed .brk, with faults
// injected in the same run (read errors, short reads, a reader stalled for over a second, the
// file truncated and replaced under the open session). Every frame the accounted GPU bytes are
// checked against the budget and an independent sum; every final frame of a fitting view whose
// manager has no bad brick must equal the all-resident image bit for bit (Nearest and
// LinearExact only: shader-exact interpolation); bad bricks are reported once and never read
// again; RSS stays flat. BRICKRAY_SOAK_FRAMES and BRICKRAY_SOAK_SEED set the length and the
// seed (printed, so that a failure can be replayed); docs/RELIABILITY.md "Soak" records a long run.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <string>

#include <brickray/core/error.h>
#include <brickray/residency/residency_manager.h>

#include "soak_reader.h"
#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

int envInt(const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::atoi(v) : fallback;
}

uint64_t rssKiB() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6));
    return 0;
}

constexpr SkipMethod kMethods[] = {SkipMethod::None,           SkipMethod::Bricks,
                                   SkipMethod::Occupancy,      SkipMethod::Chebyshev,
                                   SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified};
constexpr RenderMode kModes[] = {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip};

/// What one soak counted. The target is zero in every *Violations / wrong / leak field.
struct SoakResult {
    int frames = 0, managers = 0;
    uint64_t budgetViolations = 0, sumMismatches = 0, capacityViolations = 0;
    uint64_t oracleChecks = 0, oracleChecksVisible = 0, oracleChecksWithFaults = 0, wrongFrames = 0;
    uint64_t badReports = 0, duplicateReports = 0, unnamedReports = 0, readsAfterFailure = 0;
    uint64_t shiftedFrames = 0, framesDuringStall = 0, stalls = 0;
    uint64_t injectedErrors = 0, injectedShort = 0, realErrors = 0;
    uint64_t rssQuarterKiB = 0, rssEndKiB = 0;
    std::string firstFailure;  ///< the frame and check of the first failure
};

/// The random state of the view.
struct View {
    Camera camera;
    RenderSettings settings;
    double lodBias = 1.0;
    bool exact = true;  ///< a method the oracle compares (not the lossy VoxelClassified)
};

class Soak : public test::GlTest {
  protected:
    static constexpr int kSize = 32;
    static constexpr int kCycle = 100;
    static constexpr int kStallMs = 1500;  ///< frames of one fault schedule (see faultsAt)

    void SetUp() override {
        test::GlTest::SetUp();
        original_ = test::brickedFile("gen:vessels:64", 16, "vessels64_b16");
        other_ = test::brickedFile("gen:rock:64", 16, "rock64_b16");
        fs::create_directories(test::outputDir() + "/soak");
        // One scratch file per test: ctest runs this suite's tests side by side.
        scratch_ = test::outputDir() + "/soak/" +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".brk";
        restore();
        file_ = std::make_unique<BrkFile>(scratch_);
        maps_ = test::levelZeroSkipMaps(*file_);
        all_ = uploadAllLevels(*file_, {false, 0}, 1.0);
        view_.settings = test::rampSettings(Interpolation::Nearest, kSize);
        view_.settings.stepVoxels = 1.0;
        view_.camera = Camera::orbit(file_->desc(0), 40, 25, 2.0);
        planBudgets();
    }
    /// The scratch copy back to the original bytes (in place: the open descriptor sees them).
    void restore() { fs::copy_file(original_, scratch_, fs::copy_options::overwrite_existing); }

    void planBudgets() {
        ResidencyOptions o = options(~0ull >> 8);
        o.gpuBudget = 64ull << 20;
        ResidencyManager probe(*file_, std::make_shared<BrkFileReader>(*file_), o);
        uint64_t slot = BrickPool::slotBytes(file_->layout(0).storedEdge(), file_->desc(0).type);
        uint64_t fixed =
            probe.accountedBytes() - probe.volume().pool->bytes() - uint64_t(probe.capacity()) * 8;
        uint64_t pinned = uint64_t(probe.pinnedSlots()), data = 0;
        for (const BrkLevelInfo& l : file_->metadata().levels) data += l.dataBricks;
        // Too small for most views (coarser levels), about half, and everything.
        for (uint64_t slots : {pinned + 12, pinned + 60, data + 16})
            budgets_.push_back(fixed + slots * (slot + 8));
    }
    uint64_t mapsBound() const {
        int r = file_->metadata().regionSize;
        return GpuSkipMaps::maxBytes((file_->desc(0).dims + r - 1) / r,
                                     file_->layout(0).gridDims());
    }
    /// What the frame needs besides the manager: the skip maps at their most, the frame buffers.
    uint64_t reservedBytes() const {
        return mapsBound() + GpuRaycaster::frameBytes(view_.settings);
    }
    ResidencyOptions options(uint64_t budget) {
        ResidencyOptions o;
        o.gpuBudget = budget;
        o.otherGpuBytes = reservedBytes();
        o.linearFilter = false;  // Nearest and LinearExact only: the oracle is bit for bit
        o.lodBias = view_.lodBias;
        o.uploadBudget = 1ull << 20;
        return o;
    }

    void randomView(std::mt19937& rng) {
        auto pick = [&](int n) { return int(std::uniform_int_distribution<int>(0, n - 1)(rng)); };
        auto uniform = [&](double a, double b) {
            return std::uniform_real_distribution<double>(a, b)(rng);
        };
        RenderSettings& s = view_.settings;
        switch (pick(5)) {
            case 0:
                view_.camera = Camera::orbit(file_->desc(0), uniform(0, 360), uniform(-70, 70),
                                             uniform(0.7, 2.6));
                break;
            case 1: {
                const char* tfs[] = {"ramp:0.15:0.8", "ramp:0.3:0.9", "band:0.4:0.7", "bone",
                                     "vessels"};
                s.transferFunction = TransferFunction::parse(tfs[pick(5)]);
                break;
            }
            case 2: {
                s.method = kMethods[pick(6)];
                view_.exact = s.method != SkipMethod::VoxelClassified;
                break;
            }
            case 3: {
                s.mode = kModes[pick(3)];
                const VolumeDesc& d = file_->desc(0);
                s.isoValue = d.valueMin + uniform(0.3, 0.6) * (d.valueMax - d.valueMin);
                s.interpolation = pick(2) ? Interpolation::Nearest : Interpolation::LinearExact;
                break;
            }
            default: {
                double biases[] = {0.3, 0.6, 1.0, 2.0};
                view_.lodBias = biases[pick(4)];
                break;
            }
        }
    }

    /// The fault schedule, per cycle of kCycle frames: clean, random read errors and short
    /// reads with a stall, the file truncated, the file replaced by another .brk, clean again
    /// from a fresh manager (the bad set cleared) with the original bytes back.
    void faultsAt(int frame, std::mt19937& rng, SoakResult& out) {
        int t = frame % kCycle;
        std::uniform_real_distribution<double> rate(0.02, 0.2);
        if (t == 40) {
            errorRate_ = rate(rng);
            shortRate_ = rate(rng);
            reader_->setRates(errorRate_, shortRate_);
            if (stallPending_) reader_->armStall(kStallMs);  // one not yet taken: try again
        }
        if (t == 45) {
            // A fresh manager over a close view: its first frames read, and the first read
            // sleeps while the frames go on.
            stallPending_ = true;
            view_.camera = Camera::orbit(file_->desc(0), 120, -20, 1.2);
            view_.lodBias = 0.3;
            newManager(rng, out, budgets_.back());
        }
        if (t == 65) {
            reader_->setRates(errorRate_ = 0, shortRate_ = 0);
            fs::resize_file(scratch_, fs::file_size(scratch_) * 3 / 5);
        }
        if (t == 75) fs::copy_file(other_, scratch_, fs::copy_options::overwrite_existing);
        if (t == 85) {
            closeManager(out);  // its loaders may be reading the file being restored
            restore();
            newManager(rng, out);
        }
    }
    bool faultsActive(int frame) const {
        int t = frame % kCycle;
        return t >= 40 && t < 85;
    }

    /// A manager at `budget`, or (0) at a random one of budgets_.
    void newManager(std::mt19937& rng, SoakResult& out, uint64_t budget = 0) {
        closeManager(out);
        // The fitting budget twice as often: the image oracle needs views that fit.
        size_t pick = std::min<size_t>(std::uniform_int_distribution<size_t>(0, 3)(rng), 2);
        if (budget == 0) budget = budgets_[pick];
        reader_ = std::make_shared<test::FaultInjectingReader>(*file_, uint32_t(rng()));
        reader_->swapPayloads(swap_);
        reader_->setRates(errorRate_, shortRate_);
        manager_ = std::make_unique<ResidencyManager>(*file_, reader_, options(budget));
        budget_ = budget;
        if (stallPending_) reader_->armStall(kStallMs);  // after the pinned loads: a frame's read
        ++out.managers;
    }
    /// Bad bricks reported once each, naming the file; none read again after it failed.
    void closeManager(SoakResult& out) {
        if (!manager_) return;
        const ResidencyTotals& t = manager_->totals();
        std::set<std::string> lines(t.errors.begin(), t.errors.end());
        out.badReports += t.errors.size();
        out.duplicateReports += t.errors.size() - lines.size() + (t.errors.size() != t.badBricks);
        for (const std::string& e : t.errors) out.unnamedReports += e.find(scratch_) != 0;
        manager_.reset();  // joins the loaders: the reader's books are final
        stallPending_ = stallPending_ && reader_->stalls() == 0;
        out.readsAfterFailure += reader_->readsAfterFailure();
        out.stalls += reader_->stalls();
        out.injectedErrors += reader_->injectedErrors();
        out.injectedShort += reader_->injectedShortReads();
        out.realErrors += reader_->realErrors();
    }

    /// Every shader variant and skip map the run can ask for, built once before RSS is read.
    void warmUp() {
        View saved = view_;
        for (RenderMode mode : kModes)
            for (SkipMethod method : kMethods)
                for (Interpolation interp : {Interpolation::Nearest, Interpolation::LinearExact}) {
                    view_.settings.mode = mode;
                    view_.settings.method = method;
                    view_.settings.interpolation = interp;
                    allResident();
                }
        view_ = saved;
    }
    Image allResident() {
        all_.lod.bias = view_.lodBias;
        all_.lod.levelShift = 0;
        all_.feedback->resetCounters();
        return test::raycaster().render(all_, maps_.get(), view_.camera, view_.settings);
    }
    /// Counts a failed check; the first one is kept with its frame.
    static void check(bool failed, uint64_t& counter, SoakResult& out, int frame,
                      const std::string& what) {
        if (!failed) return;
        ++counter;
        if (out.firstFailure.empty())
            out.firstFailure = "frame " + std::to_string(frame) + ": " + what;
    }

    /// One frame and its checks.
    void frame(int frame, bool& checked, SoakResult& out) {
        ResidencyManager& m = *manager_;
        m.volume().lod.bias = view_.lodBias;
        bool stalledBefore = reader_->stalling() > 0;
        m.beginFrame();
        Image image =
            test::raycaster().render(m.volume(), maps_.get(), view_.camera, view_.settings);
        ResidencyReport r = m.endFrame(false);  // an interactive viewer never waits for reads
        out.framesDuringStall += stalledBefore && reader_->stalling() > 0;
        // Independently of the manager's own sum: every GPU object the frame holds. The skip
        // maps grow when a method first needs the octant maps: the manager reserved their most,
        // as the viewer does.
        const GpuBrickedVolume& v = m.volume();
        uint64_t residency =
            v.pool->bytes() + v.pageTable->bytes() + v.constants.bytes() + v.feedback->bytes();
        uint64_t held = residency + maps_->bytes() + GpuRaycaster::frameBytes(view_.settings);
        check(held > budget_ || m.accountedBytes() > budget_ || m.budget() != budget_,
              out.budgetViolations, out, frame, "over the budget");
        check(residency + reservedBytes() != m.accountedBytes() || maps_->bytes() > mapsBound(),
              out.sumMismatches, out, frame, "sums differ");
        check(r.bricksResident > uint64_t(m.capacity()), out.capacityViolations, out, frame,
              "more bricks than slots");
        out.shiftedFrames += r.levelShift > 0;
        // The image oracle: a final frame of a fitting view with no bad brick is the
        // all-resident image of the same view, bit for bit.
        if (!r.final || r.levelShift != 0 || checked || !view_.exact || m.totals().badBricks > 0 ||
            !reader_->failed().empty())
            return;
        checked = true;
        ++out.oracleChecks;
        out.oracleChecksVisible += test::coverage(image) > 0.05;
        out.oracleChecksWithFaults += faultsActive(frame);
        check(test::compareImages(allResident(), image).differing != 0, out.wrongFrames, out, frame,
              "differs from the all-resident image");
    }

    SoakResult run(int frames, uint32_t seed) {
        std::mt19937 rng(seed);
        SoakResult out;
        out.frames = frames;
        warmUp();
        newManager(rng, out);
        bool checked = false;
        int nextChange = 0;
        for (int f = 0; f < frames; ++f) {
            faultsAt(f, rng, out);
            if (f % 40 == 39) newManager(rng, out);  // a new budget and bias
            if (f == nextChange) {
                randomView(rng);
                manager_->resetLevelShift();
                checked = false;
                nextChange = f + std::uniform_int_distribution<int>(3, 12)(rng);
            }
            frame(f, checked, out);
            if (f == frames / 4) out.rssQuarterKiB = rssKiB();
        }
        closeManager(out);
        out.rssEndKiB = rssKiB();
        return out;
    }

    std::string original_, other_, scratch_;
    std::unique_ptr<BrkFile> file_;
    std::unique_ptr<GpuSkipMaps> maps_;
    GpuBrickedVolume all_;
    std::vector<uint64_t> budgets_;
    uint64_t budget_ = 0;  ///< what the soak gave the current manager
    View view_;
    bool swap_ = false;
    double errorRate_ = 0, shortRate_ = 0;
    bool stallPending_ = false;
    std::shared_ptr<test::FaultInjectingReader> reader_;
    std::unique_ptr<ResidencyManager> manager_;
};

void print(const SoakResult& r, uint32_t seed, double seconds) {
    std::printf("soak: %d frames, seed %u, %.1f s\n", r.frames, seed, seconds);
    std::pair<const char*, uint64_t> fields[] = {
        {"managers", uint64_t(r.managers)},
        {"rss_kib_at_quarter", r.rssQuarterKiB},
        {"rss_kib_at_end", r.rssEndKiB},
        {"budget_violations", r.budgetViolations},
        {"sum_mismatches", r.sumMismatches},
        {"capacity_violations", r.capacityViolations},
        {"oracle_checks", r.oracleChecks},
        {"oracle_checks_showing_the_volume", r.oracleChecksVisible},
        {"oracle_checks_with_faults_active", r.oracleChecksWithFaults},
        {"wrong_frames", r.wrongFrames},
        {"bad_brick_reports", r.badReports},
        {"duplicate_reports", r.duplicateReports},
        {"reports_not_naming_the_file", r.unnamedReports},
        {"reads_after_failure", r.readsAfterFailure},
        {"injected_eio", r.injectedErrors},
        {"injected_short_reads", r.injectedShort},
        {"real_errors_truncated_or_replaced", r.realErrors},
        {"stalls", r.stalls},
        {"frames_drawn_during_a_stall", r.framesDuringStall},
        {"frames_at_a_shifted_level", r.shiftedFrames}};
    for (const auto& [name, value] : fields)
        std::printf("  %s %llu\n", name, (unsigned long long)value);
    if (!r.firstFailure.empty()) std::printf("  first failure: %s\n", r.firstFailure.c_str());
}

TEST_F(Soak, RandomChangesAndFaultsKeepBudgetImagesAndReports) {
    // 300 frames (three rounds of the fault schedule); CI-sized (test::quick()) two rounds.
    int frames = envInt("BRICKRAY_SOAK_FRAMES", test::quick() ? 200 : 300);
    uint32_t seed = uint32_t(envInt("BRICKRAY_SOAK_SEED", 1));
    auto start = std::chrono::steady_clock::now();
    SoakResult r = run(frames, seed);
    print(r, seed, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    SCOPED_TRACE("replay: BRICKRAY_SOAK_SEED=" + std::to_string(seed) +
                 " BRICKRAY_SOAK_FRAMES=" + std::to_string(frames));
    EXPECT_EQ(r.firstFailure, "");
    EXPECT_EQ(r.budgetViolations + r.sumMismatches + r.capacityViolations, 0u);
    EXPECT_EQ(r.wrongFrames, 0u);
    EXPECT_EQ(r.duplicateReports + r.unnamedReports + r.readsAfterFailure, 0u);
    // The run exercised what it claims: clean and faulted final frames compared, bad bricks
    // from every fault kind, stalls with frames drawn meanwhile, coarser levels.
    EXPECT_GT(r.oracleChecksVisible, uint64_t(frames / 50));
    EXPECT_GT(r.badReports, 0u);
    if (frames >= kCycle) {
        EXPECT_GT(r.injectedErrors, 0u);
        EXPECT_GT(r.injectedShort, 0u);
        EXPECT_GT(r.realErrors, 0u) << "reads of the truncated or replaced file";
        EXPECT_GT(r.stalls, 0u);
        EXPECT_GT(r.framesDuringStall, 0u) << "a stalled reader must not stop the frames";
        EXPECT_GT(r.shiftedFrames, 0u);
    }
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && !defined(BRICKRAY_SANITIZED)
    // Host memory after the first quarter (shaders compiled, caches warm) may grow by little:
    // every manager's pool, page table, feedback and error lines are freed with it, so a leak of
    // one manager per 40 frames would show as tens of MiB over a long run.
    EXPECT_LT(r.rssEndKiB, r.rssQuarterKiB + 16 * 1024) << "RSS grew";
#endif
}

TEST_F(Soak, TheOracleCatchesAReaderThatReturnsAnotherBricksPayload) {
    // The check that must fire: the wrong brick's payload in a slot.
    swap_ = true;
    SoakResult r = run(40, 5);
    print(r, 5, 0.0);
    EXPECT_GT(r.oracleChecksVisible, 0u);
    EXPECT_GT(r.wrongFrames, 0u) << "the image oracle cannot see a wrong brick";
}

}  // namespace
}  // namespace brickray
