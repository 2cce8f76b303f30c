// The all-resident volume: uploadAll once, skip maps per region size on demand. The streaming
// volume that replaces it keeps the same interface (view_volume.h).
#include <brickray/viewer/view_volume.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <brickray/core/shader.h>

namespace brickray::viewer {
namespace {

class ResidentVolume final : public ViewVolume {
  public:
    ResidentVolume(BrickedVolume bricked, RegionGrid regions)
        : bricked_(std::move(bricked)),
          gpu_(uploadAll(bricked_, {true, 0})),
          histograms_(computeHistograms(bricked_)) {
        regionGrids_.emplace(regions.regionSize, std::move(regions));
    }

    const VolumeDesc& desc() const override { return bricked_.desc; }
    // Everything is resident: nothing to request, the budget and LOD bias do not apply yet.
    bool update(const Camera&, const ViewerSettings&) override { return false; }
    const GpuBrickedVolume& gpu() const override { return gpu_; }

    GpuSkipMaps& skipMaps(int regionSize) override {
        auto it = maps_.find(regionSize);
        if (it != maps_.end()) return it->second;
        auto grid = regionGrids_.find(regionSize);
        if (grid == regionGrids_.end())
            grid =
                regionGrids_.emplace(regionSize, computeRegionMinMax(bricked_, regionSize)).first;
        return maps_
            .emplace(std::piecewise_construct, std::forward_as_tuple(regionSize),
                     std::forward_as_tuple(ShaderLibrary(), grid->second,
                                           bricked_.layout.gridDims(), bricked_.layout.brickSize))
            .first->second;
    }

    ResidencyStatus status() const override {
        ResidencyStatus s;
        s.residentBricks = size_t(gpu_.residentBricks);
        s.dataBricks = size_t(gpu_.residentBricks);
        s.residentBytes = gpu_.gpuBytes();
        s.converged = true;  // every brick resident from the start
        return s;
    }
    const VolumeHistograms& histograms() const override { return histograms_; }

  private:
    BrickedVolume bricked_;
    GpuBrickedVolume gpu_;
    VolumeHistograms histograms_;
    std::map<int, RegionGrid> regionGrids_;
    std::map<int, GpuSkipMaps> maps_;
};

/// Adds voxels to the histograms; values are binned over [lo, lo + 1 / valueScale).
struct HistogramBuilder {
    VolumeHistograms& h;
    double lo, valueScale, gradientScale;

    void add(double value, double gradient, uint64_t count) {
        int v = std::clamp(int((value - lo) * valueScale), 0, VolumeHistograms::kValueBins - 1);
        int g = std::clamp(int(gradient * gradientScale), 0, VolumeHistograms::kGradientBins - 1);
        h.values[size_t(v)] += count;
        h.valueGradient[size_t(g) * VolumeHistograms::kValueBins + size_t(v)] += count;
    }
};

/// Interior voxels of one Data brick, every `stride`-th per axis; gradient by central differences
/// (the apron holds the neighbours).
void addDataBrick(HistogramBuilder& b, const BrickedVolume& volume, const Brick& brick,
                  glm::ivec3 coord, int stride) {
    const BrickLayout& layout = volume.layout;
    int a = layout.apron;
    glm::ivec3 n = layout.interiorSize(coord);
    auto at = [&](int x, int y, int z) {
        return double(
            decodeVoxel(volume.desc.type, brick.payload.data(), layout.storedIndex({x, y, z})));
    };
    for (int z = a; z < a + n.z; z += stride)
        for (int y = a; y < a + n.y; y += stride)
            for (int x = a; x < a + n.x; x += stride) {
                double value = at(x, y, z), gradient = 0.0;
                if (a >= 1) {
                    glm::dvec3 g(at(x + 1, y, z) - at(x - 1, y, z),
                                 at(x, y + 1, z) - at(x, y - 1, z),
                                 at(x, y, z + 1) - at(x, y, z - 1));
                    gradient = 0.5 * glm::length(g);
                }
                if (std::isfinite(value)) b.add(value, gradient, 1);
            }
}

}  // namespace

VolumeHistograms computeHistograms(const BrickedVolume& volume) {
    VolumeHistograms h;
    h.values.assign(VolumeHistograms::kValueBins, 0);
    h.valueGradient.assign(size_t(VolumeHistograms::kValueBins) * VolumeHistograms::kGradientBins,
                           0);
    double lo = volume.desc.valueMin, spread = volume.desc.valueMax - lo;
    if (!(spread > 0.0)) spread = 1.0;
    // The 2D function's default gradient axis ends at the value spread (a full-range step per
    // voxel); real edges are far below that, so the histogram shows the lower quarter.
    h.gradientMax = 0.25 * spread;
    HistogramBuilder b{h, lo, VolumeHistograms::kValueBins / spread,
                       VolumeHistograms::kGradientBins / h.gradientMax};
    // About 4M samples at most: a histogram for the eye, not for statistics.
    double voxels = double(volume.desc.voxelCount());
    int stride = std::max(1, int(std::ceil(std::cbrt(voxels / 4.0e6))));
    const BrickLayout& layout = volume.layout;
    for (size_t i = 0; i < volume.bricks.size(); ++i) {
        const Brick& brick = volume.bricks[i];
        glm::ivec3 coord = layout.brickCoord(i);
        if (brick.kind == BrickKind::Data) {
            addDataBrick(b, volume, brick, coord, stride);
        } else {  // Constant, or Empty: the background it stands for
            glm::ivec3 n = layout.interiorSize(coord);
            glm::ivec3 sampled = (n + stride - 1) / stride;
            b.add(brick.constant, 0.0,
                  uint64_t(sampled.x) * uint64_t(sampled.y) * uint64_t(sampled.z));
        }
    }
    return h;
}

std::unique_ptr<ViewVolume> makeResidentVolume(BrickedVolume bricked, RegionGrid regions) {
    return std::make_unique<ResidentVolume>(std::move(bricked), std::move(regions));
}

}  // namespace brickray::viewer
