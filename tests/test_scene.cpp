#include "test_scene.h"

#include <brickray/bricking/generators.h>
#include <brickray/bricking/region_minmax.h>

namespace brickray::test {

GpuRaycaster& raycaster() {
    static GpuRaycaster r;
    return r;
}

DenseVolume generate(const std::string& name, glm::ivec3 dims) {
    return generateDense(*makeGenerator(name, dims));
}

Scene::Scene(DenseVolume v, int brickSize, int regionSize, bool linear)
    : volume(std::move(v)),
      bricked(brickVolume(volume, brickSize, 1)),
      gpu(uploadAll(bricked, {linear, 0})) {
    maps = std::make_unique<GpuSkipMaps>(ShaderLibrary(), computeRegionMinMax(bricked, regionSize),
                                         bricked.layout.gridDims(), brickSize);
}

Image Scene::render(const Camera& c, const RenderSettings& s, RenderStats* stats,
                    std::vector<float>* depth) {
    return raycaster().render(gpu, maps.get(), c, s, stats, depth);
}

std::unique_ptr<GpuSkipMaps> levelZeroSkipMaps(const BrkFile& file) {
    return std::make_unique<GpuSkipMaps>(ShaderLibrary(), file.regionGrid(0),
                                         file.layout(0).gridDims(), file.layout(0).brickSize);
}

}  // namespace brickray::test
