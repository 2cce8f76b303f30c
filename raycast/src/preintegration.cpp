// The pre-integration oracle: the model of br_shared.h ("Pre-integrated classification") in
// double, integrated in closed form at any pair of coordinates. A segment's integral is taken
// from the prefix sums only over whole entries between its ends; the partial entries at the
// ends are integrated directly, so that two nearby values do not lose their digits to a
// difference of two large sums.
#include <brickray/raycast/preintegration.h>

#include <algorithm>
#include <cmath>

#include <br_shared.h>
#include <brickray/core/error.h>

namespace brickray {

double preintExtinction(double alphaPerVoxel, double stepVoxels) {
    const double cap = shared::BR_PREINT_MAX_EXTINCTION;
    double perVoxel = alphaPerVoxel >= 1.0 ? cap : std::min(-std::log1p(-alphaPerVoxel), cap);
    return stepVoxels * perVoxel;
}

PreintegratedTransfer::PreintegratedTransfer(const std::vector<glm::vec4>& table,
                                             double stepVoxels) {
    BR_CHECK(table.size() >= 2);
    for (glm::vec4 e : table) {
        double s = preintExtinction(double(e.a), stepVoxels);
        sigma_.push_back({s, s * glm::dvec3(e.r, e.g, e.b)});
    }
    prefix_.assign(1, glm::dvec4(0.0));
    for (size_t k = 1; k < sigma_.size(); ++k)
        prefix_.push_back(prefix_.back() + 0.5 * (sigma_[k - 1] + sigma_[k]));
}

glm::dvec4 PreintegratedTransfer::integral(double x0, double x1) const {
    int last = size() - 2;
    // sigma_ is linear over entry k: its integral over [k + f0, k + f1] is the length times
    // the value at the midpoint.
    auto partial = [&](int k, double f0, double f1) {
        const glm::dvec4 &a = sigma_[size_t(k)], &b = sigma_[size_t(k) + 1];
        return (f1 - f0) * (a + (b - a) * (0.5 * (f0 + f1)));
    };
    int k0 = std::min(int(std::floor(x0)), last), k1 = std::min(int(std::floor(x1)), last);
    if (k0 == k1) return partial(k0, x0 - k0, x1 - k0);
    return partial(k0, x0 - k0, 1.0) + (prefix_[size_t(k1)] - prefix_[size_t(k0) + 1]) +
           partial(k1, 0.0, x1 - k1);
}

glm::dvec4 PreintegratedTransfer::fromMean(glm::dvec4 mean) {
    double alpha = -std::expm1(-mean.x);
    glm::dvec3 colour =
        mean.x > 0.0 ? glm::dvec3(mean.y, mean.z, mean.w) / mean.x : glm::dvec3(0.0);
    return {colour, alpha};
}

glm::dvec4 PreintegratedTransfer::segment(double front, double back) const {
    double last = double(size() - 1);
    double x0 = std::clamp(front, 0.0, 1.0) * last, x1 = std::clamp(back, 0.0, 1.0) * last;
    if (x0 > x1) std::swap(x0, x1);
    if (x0 == x1) {
        int k = std::min(int(std::floor(x0)), size() - 2);
        double f = x0 - k;
        return fromMean(sigma_[size_t(k)] * (1.0 - f) + sigma_[size_t(k) + 1] * f);
    }
    return fromMean(integral(x0, x1) / (x1 - x0));
}

glm::dvec4 PreintegratedTransfer::entry(int front, int back) const {
    glm::dvec4 mean = front == back
                          ? sigma_[size_t(front)]
                          : (prefix_[size_t(back)] - prefix_[size_t(front)]) / double(back - front);
    glm::dvec4 s = fromMean(mean);
    return {glm::dvec3(s) * s.a, s.a};
}

}  // namespace brickray
