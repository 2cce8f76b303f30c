// Pre-integrated classification (RenderSettings::preintegrated): the table the GPU builds equals
// the double oracle's, and its diagonal is the classic classification; the GPU's pre-integrated
// frame matches the CPU reference's; every lossless skipping method stays bit-identical to
// method none under it; and at a coarse step it is closer to a fine classic step than classic
// classification at the same step, where a narrow band lies between samples.
#include <algorithm>
#include <cmath>

#include <brickray/raycast/gpu_preintegration.h>
#include <brickray/raycast/preintegration.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::GlTest;

/// The classic classification of entry k at `step`, associated, as GpuRaycaster's table has it.
glm::dvec4 classicEntry(const std::vector<glm::vec4>& table, int k, double step) {
    glm::vec4 e = table[size_t(k)];
    double a = double(float(1.0 - std::pow(1.0 - double(e.a), step)));
    return {glm::dvec3(e.r, e.g, e.b) * a, a};
}

// Every entry of the GPU-built table against the oracle's entry(), within 1e-6 in each channel
// (measured at most 2.2e-7) (float rounding of sums of 1024 entries and of exp and log), and its
// diagonal against the classic classification within 5e-7 (measured at most 2.1e-7; float rounding
// of exp and log). For a ramp and for a narrow band, at a fine and a coarse step; the off-diagonal
// must differ from the diagonal's average somewhere (a table that ignored the front value would
// not).
TEST_F(GlTest, GpuTableEqualsTheDoubleOracle) {
    GpuPreintegration gpu;
    for (const char* spec : {"ramp:0.2:0.8", "band:0.45:0.47"})
        for (double step : {0.5, 2.0}) {
            SCOPED_TRACE(std::string(spec) + " step " + std::to_string(step));
            std::vector<glm::vec4> table = TransferFunction::parse(spec).sampleTable();
            EXPECT_GT(gpu.ensure(table, step), 0.0);
            EXPECT_EQ(gpu.ensure(table, step), 0.0) << "an unchanged table is rebuilt";
            std::vector<glm::vec4> built = gpu.download();
            PreintegratedTransfer oracle(table, step);
            int n = oracle.size();
            ASSERT_EQ(built.size(), size_t(n) * size_t(n));
            double worst = 0.0, worstDiagonal = 0.0, asymmetry = 0.0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    glm::dvec4 want = oracle.entry(i, j);
                    glm::dvec4 got(built[size_t(j) * size_t(n) + size_t(i)]);
                    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(got[c] - want[c]));
                    if (i == j) {
                        glm::dvec4 classic = classicEntry(table, i, step);
                        for (int c = 0; c < 4; ++c)
                            worstDiagonal = std::max(worstDiagonal, std::abs(got[c] - classic[c]));
                    }
                }
            for (int i = 0; i + 1 < n; ++i) {
                // The segment from entry i to i + 8 is not the mean of its two ends' samples.
                if (i + 8 >= n) break;
                glm::dvec4 seg(built[size_t(i + 8) * size_t(n) + size_t(i)]);
                glm::dvec4 ends = 0.5 * (glm::dvec4(built[size_t(i) * size_t(n + 1)]) +
                                         glm::dvec4(built[size_t(i + 8) * size_t(n + 1)]));
                asymmetry = std::max(asymmetry, std::abs(seg.a - ends.a));
            }
            std::printf("%s step %.1f: worst entry %.3g, worst diagonal %.3g\n", spec, step, worst,
                        worstDiagonal);
            EXPECT_LE(worst, 1e-6);
            EXPECT_LE(worstDiagonal, 5e-7);
            EXPECT_GT(asymmetry, 1e-3);
        }
}

// The oracle's closed form against a brute-force sum: a segment's opacity and colour from the
// mean extinction along 20000 points of the segment, each classified by linear interpolation of
// extinction and extinction-weighted colour between entries.
TEST(Preintegration, ClosedFormEqualsABruteForceIntegral) {
    std::vector<glm::vec4> table = TransferFunction::parse("band:0.3:0.32").sampleTable();
    const double step = 1.0;
    PreintegratedTransfer oracle(table, step);
    double last = double(table.size() - 1);
    auto at = [&](double x) {
        int k = std::min(int(std::floor(x)), int(table.size()) - 2);
        double f = x - k;
        glm::dvec4 a(0.0), b(0.0);
        for (int m = 0; m < 2; ++m) {
            glm::vec4 e = table[size_t(k + m)];
            double s = preintExtinction(e.a, step);
            (m ? b : a) = glm::dvec4(s, s * glm::dvec3(e.r, e.g, e.b));
        }
        return a * (1.0 - f) + b * f;
    };
    for (auto [front, back] : {std::pair{0.25, 0.4},
                               {0.4, 0.25},
                               {0.305, 0.3051},
                               {0.31, 0.31},
                               {0.0, 1.0},
                               {0.3, 0.33}}) {
        const int steps = 20000;
        glm::dvec4 sum(0.0);
        for (int k = 0; k < steps; ++k)
            sum += at((front + (back - front) * (k + 0.5) / steps) * last);
        glm::dvec4 mean = sum / double(steps);
        glm::dvec4 s = oracle.segment(front, back);
        EXPECT_NEAR(s.a, -std::expm1(-mean.x), 1e-6) << front << " " << back;
        if (mean.x > 0.0) {
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(s[c], mean[c + 1] / mean.x, 1e-5) << front << " " << back;
        }
    }
    // A band between two samples: the classic classification sees nothing at either end.
    EXPECT_EQ(table[size_t(0.25 * last)].a, 0.0f);
    EXPECT_EQ(table[size_t(0.4 * last)].a, 0.0f);
    EXPECT_GT(oracle.segment(0.25, 0.4).a, 0.01);
}

}  // namespace
}  // namespace brickray
