/// @file gpu_raycaster.h
/// The product: a GLSL compute ray caster. One invocation per pixel marches the global sample
/// lattice t_i = i * dt front to back; in a bricked volume it translates through the page table
/// once per brick entered (empty: skip the brick; constant: no texture fetch; resident: sample
/// the atlas slot) and leaps through empty space with the skip maps.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <brickray/core/gl.h>
#include <brickray/core/image.h>
#include <brickray/core/shader.h>
#include <brickray/raycast/gpu_preintegration.h>
#include <brickray/raycast/gpu_skip_maps.h>
#include <brickray/raycast/render_settings.h>
#include <brickray/residency/gpu_volume.h>

namespace brickray {

/// Renders GPU volumes; needs a current GL context for its whole life.
class GpuRaycaster {
  public:
    /// Compiles the default ray-casting programs from `shaders` (throws ShaderError); other
    /// variants (interpolation x mode x method) are compiled on first use and kept.
    explicit GpuRaycaster(const ShaderLibrary& shaders = ShaderLibrary());

    /// The preprocessor defines of the program variant a frame uses.
    /// `lod`: a volume with levels of detail and residency feedback (GpuBrickedVolume::levels).
    static std::map<std::string, std::string> variantDefines(bool dense,
                                                             const RenderSettings& settings,
                                                             bool lod = false);

    /// GPU bytes a frame of these settings allocates (output and depth images, tables, stats):
    /// what a memory budget must leave for frame buffers.
    static size_t frameBytes(const RenderSettings& settings);

    /// Renders a bricked volume. `maps` (the skip maps of this volume, or null for method none)
    /// are rebuilt here when the transfer function, mode or method changed since their last
    /// build; stats->skipmapMs says how long that took (stats->preintMs: the pre-integrated
    /// table, rebuilt when the transfer function or the step changed). `depth` (optional) receives
    /// per pixel the world distance of the first hit (infinity where none).
    Image render(const GpuBrickedVolume& volume, GpuSkipMaps* maps, const Camera& camera,
                 const RenderSettings& settings, RenderStats* stats = nullptr,
                 std::vector<float>* depth = nullptr);
    /// Method none only (throws InputError otherwise).
    Image render(const GpuBrickedVolume& volume, const Camera& camera,
                 const RenderSettings& settings, RenderStats* stats = nullptr);
    /// Renders a dense-texture volume: the same lattice and shading, no bricks, no skipping.
    Image render(const GpuDenseVolume& volume, const Camera& camera, const RenderSettings& settings,
                 RenderStats* stats = nullptr, std::vector<float>* depth = nullptr);

    /// The skip-map request that matches what render() classifies with.
    static SkipMapRequest skipRequest(const VolumeDesc& desc, const RenderSettings& settings);

    /// After a MIP frame of a part (RenderSettings::part): each ray's maximum over the part's
    /// samples, normalised as the shader holds it (-infinity where it took none), by which the
    /// compositor picks the part whose colour a pixel shows. Empty after any other frame.
    const std::vector<float>& lastPartValues() const { return partValues_; }

  private:
    struct Frame;
    Image run(const gl::ComputeProgram& program, const Frame& frame, RenderStats* stats,
              std::vector<float>* depth);
    static void attachTable2D(Frame& frame, const VolumeDesc& desc, const RenderSettings& settings);
    /// Builds the pre-integrated table when the frame uses one and it changed; returns the ms.
    double attachPreintegration(Frame& frame, const RenderSettings& settings);
    void bindSkipTextures(const GpuSkipMaps* maps, bool levelMaps = false) const;
    const gl::ComputeProgram& program(bool dense, const RenderSettings& settings, bool lod = false);

    ShaderLibrary shaders_;
    std::map<std::string, gl::ComputeProgram> programs_;  ///< by variant
    std::unique_ptr<GpuPreintegration> preint_;           ///< made by the first such frame
    gl::Buffer params_, stats_;
    gl::Texture dummyMinMax_, dummyMap_;  ///< bound to the skip units when there are no maps
    std::vector<float> partValues_;       ///< lastPartValues()
};

}  // namespace brickray
