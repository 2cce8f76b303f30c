// The set-up the GPU render suites share: one ray caster per test process, generated volumes,
// a volume bricked, uploaded and given its skip maps (Scene), and the skip maps of a .brk
// file. Apart from test_util.h because it links the renderer, which CPU-only suites do not.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_format.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/gpu_skip_maps.h>

namespace brickray::test {

/// The process's ray caster, made on first use (inside a GlTest: it needs the context).
GpuRaycaster& raycaster();

/// The built-in generator `name` at `dims`, in memory.
DenseVolume generate(const std::string& name, glm::ivec3 dims);

/// A volume ready to render with every method: bricked with a one-voxel apron, every brick
/// uploaded, and its skip maps at `regionSize`.
struct Scene {
    DenseVolume volume;
    BrickedVolume bricked;
    GpuBrickedVolume gpu;
    std::unique_ptr<GpuSkipMaps> maps;

    Scene(DenseVolume v, int brickSize, int regionSize, bool linear = true);
    /// raycaster().render of the scene with its skip maps.
    Image render(const Camera& c, const RenderSettings& s, RenderStats* stats = nullptr,
                 std::vector<float>* depth = nullptr);
};

/// The .brk file of `spec` (a gen: volume or any file the readers know) at `brickSize`, lz4,
/// in the test output folder under `name`: bricked once per test run, then reused.
std::string brickedFile(const std::string& spec, int brickSize, const std::string& name,
                        brk::LodFilter filter = brk::LodFilter::Mean);

/// A `size` x `size` frame with the chebyshev method, step 0.5 and a ramp over [0.15, 0.8] of
/// the value range: the out-of-core suites' view.
RenderSettings rampSettings(Interpolation interp, int size);

/// The skip maps of level 0 of a .brk file (its stored region grid).
std::unique_ptr<GpuSkipMaps> levelZeroSkipMaps(const BrkFile& file);

}  // namespace brickray::test
