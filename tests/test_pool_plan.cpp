// How the residency manager spends a GPU budget (pool_plan.h), without GL: the pool gets what
// the fixed parts leave, one texture's limit caps it and says so, the coarsest levels are
// pinned while they take at most a quarter of the slots, a budget too small names what it
// needs, and a refused pool shrinks by quarters until the coarsest level no longer fits.
#include <brickray/core/error.h>
#include <brickray/residency/brick_pool.h>
#include <brickray/residency/pool_plan.h>
#include <brickray/residency/residency_manager.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

class PoolPlanTest : public ::testing::Test {
  protected:
    void SetUp() override {
        path_ = test::brickedFile("gen:vessels:64", 16, "vessels64_b16");
        file_ = std::make_unique<BrkFile>(path_);
        slotBytes_ = BrickPool::slotBytes(file_->layout(0).storedEdge(), file_->desc(0).type);
    }
    /// The fixed parts by hand: tables, other bytes, request list and counters, stamps.
    uint64_t fixedBytes(const ResidencyOptions& o) const {
        uint64_t ids = 0;
        for (int k = 0; k < file_->levelCount(); ++k) ids += file_->layout(k).brickCount();
        return kTable + o.otherGpuBytes + (2 + uint64_t(o.requestCapacity)) * 4 + ids * 4;
    }
    ResidencyOptions budgetFor(uint64_t slots) const {
        ResidencyOptions o;
        o.otherGpuBytes = 12345;
        o.gpuBudget = fixedBytes(o) + slots * (slotBytes_ + 8);
        return o;
    }
    uint64_t dataBricks(int level) const {
        return file_->metadata().levels[size_t(level)].dataBricks;
    }
    /// The pinned levels obey the rule: from the coarsest, a quarter of the slots, never level 0.
    void expectPinnedRule(const PoolPlan& plan) const {
        int levels = file_->levelCount();
        ASSERT_GE(plan.pinnedLevels, 1);
        uint64_t bricks = 0;
        for (int k = levels - 1; k >= levels - plan.pinnedLevels; --k) bricks += dataBricks(k);
        EXPECT_EQ(plan.pinnedBricks, bricks);
        if (plan.pinnedLevels > 1) {
            EXPECT_LE(plan.pinnedBricks * 4, plan.slots());
        }
        int next = levels - plan.pinnedLevels - 1;  // the next finer level did not fit, or is 0
        if (next > 0) {
            EXPECT_GT((plan.pinnedBricks + dataBricks(next)) * 4, plan.slots());
        }
        EXPECT_LT(plan.pinnedLevels, levels) << "level 0 always streams";
    }

    static constexpr uint64_t kTable = 4096;
    static constexpr PoolLimits kLarge{uint64_t(1) << 40, 16384};
    std::string path_;
    std::unique_ptr<BrkFile> file_;
    uint64_t slotBytes_ = 0;
};

TEST_F(PoolPlanTest, ThePoolGetsWhatTheFixedPartsLeave) {
    ASSERT_GE(file_->levelCount(), 3);
    for (uint64_t slots : {64u, 100u, 1000u}) {
        ResidencyOptions o = budgetFor(slots);
        PoolPlan plan = planPool(*file_, o, kTable, kLarge);
        EXPECT_EQ(plan.fixedBytes, fixedBytes(o));
        EXPECT_EQ(plan.slotsWanted, slots);
        EXPECT_LE(plan.slots(), slots);
        EXPECT_GE(plan.slots() * 10, slots * 9) << "a near-cubic pool wastes under a tenth";
        EXPECT_LE(plan.fixedBytes + plan.slots() * (plan.slotBytes + 8), o.gpuBudget);
        EXPECT_FALSE(plan.limited);
        EXPECT_EQ(plan.note(), "");
        expectPinnedRule(plan);
    }
    EXPECT_EQ(planPool(*file_, budgetFor(64), kTable, kLarge).slots(), 64u) << "4 x 4 x 4";
}

TEST_F(PoolPlanTest, OneTextureCapsThePoolAndTheNoteSaysSo) {
    PoolLimits small{20 * slotBytes_, 16384};
    PoolPlan plan = planPool(*file_, budgetFor(500), kTable, small);
    EXPECT_EQ(plan.slotsWanted, 500u);
    EXPECT_LE(plan.slots(), 20u);
    EXPECT_TRUE(plan.limited);
    EXPECT_NE(plan.note().find("one texture holds " + std::to_string(plan.slots())),
              std::string::npos)
        << plan.note();
    expectPinnedRule(plan);
    // Slots per axis are capped by the 3D texture size too.
    int edge = file_->layout(0).storedEdge();
    PoolPlan narrow = planPool(*file_, budgetFor(500), kTable, {uint64_t(1) << 40, 2 * edge});
    EXPECT_EQ(narrow.arrangement, glm::ivec3(2));
}

TEST_F(PoolPlanTest, TooSmallABudgetNamesTheFileAndWhatItNeeds) {
    int levels = file_->levelCount();
    ResidencyOptions o = budgetFor(dataBricks(levels - 1));  // one slot short of the coarsest + 1
    try {
        planPool(*file_, o, kTable, kLarge);
        FAIL() << "a budget without room for the coarsest level was accepted";
    } catch (const InputError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(path_), std::string::npos) << what;
        EXPECT_NE(what.find("needs at least"), std::string::npos) << what;
    }
    // The budget it names is enough.
    o.gpuBudget = fixedBytes(o) + (dataBricks(levels - 1) + 1) * (slotBytes_ + 8);
    o.gpuBudget = (o.gpuBudget + (1 << 20) - 1) / (1 << 20) * (1 << 20);
    EXPECT_NO_THROW(planPool(*file_, o, kTable, kLarge));
}

TEST_F(PoolPlanTest, ARefusedPoolShrinksByQuartersUntilTheCoarsestLevelNoLongerFits) {
    PoolPlan plan = planPool(*file_, budgetFor(1000), kTable, kLarge);
    int shrinks = 0;
    try {
        for (;;) {
            uint64_t before = plan.slots();
            plan = shrinkPool(*file_, plan, kLarge, "refused");
            ++shrinks;
            EXPECT_LE(plan.slots(), before * 3 / 4);
            EXPECT_TRUE(plan.limited);
            expectPinnedRule(plan);
            ASSERT_LT(shrinks, 100);
        }
    } catch (const GlError& e) {
        EXPECT_NE(std::string(e.what()).find("no brick pool the GPU accepts"), std::string::npos);
        EXPECT_LT(plan.slots() * 3 / 4, plan.pinnedBricks + 2) << "gave up while it still fit";
    }
    EXPECT_GE(shrinks, 3);
}

}  // namespace
}  // namespace brickray
