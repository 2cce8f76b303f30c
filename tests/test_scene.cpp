#include "test_scene.h"

#include <filesystem>

#include <unistd.h>

#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/generators.h>
#include <brickray/bricking/readers.h>
#include <brickray/bricking/region_minmax.h>

#include "test_util.h"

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

std::string brickedFile(const std::string& spec, int brickSize, const std::string& name,
                        brk::LodFilter filter) {
    namespace fs = std::filesystem;
    // The format version in the folder: a file cached by a build of another version is not
    // reused (it would be refused).
    std::string dir = outputDir() + "/residency-v" + std::to_string(brk::kVersion);
    fs::create_directories(dir);
    std::string path = dir + "/" + name + ".brk";
    if (fs::exists(path)) return path;
    std::unique_ptr<VolumeSource> source = openVolumeSource(spec);
    BrickingOptions o;
    o.brickSize = brickSize;
    o.codec = brk::Codec::Lz4;
    o.lodFilter = filter;
    o.syncToDisk = false;
    o.overwrite = true;
    // Suites run as parallel processes: each writes its own temporary, the rename is atomic.
    std::string tmp = path + ".building." + std::to_string(::getpid());
    brickVolumeToFile(*source, tmp, o);
    fs::rename(tmp, path);
    return path;
}

RenderSettings rampSettings(Interpolation interp, int size) {
    RenderSettings s;
    s.width = s.height = size;
    s.interpolation = interp;
    s.stepVoxels = 0.5;
    s.method = SkipMethod::Chebyshev;
    s.transferFunction = TransferFunction::parse("ramp:0.15:0.8");
    return s;
}

std::unique_ptr<GpuSkipMaps> levelZeroSkipMaps(const BrkFile& file) {
    return std::make_unique<GpuSkipMaps>(ShaderLibrary(),
                                         file.regionGrid(0, file.metadata().regionSize),
                                         file.layout(0).gridDims(), file.layout(0).brickSize);
}

}  // namespace brickray::test
