/// @file gpu_raycaster.h
/// The product: a GLSL compute ray caster. One invocation per pixel marches the global sample
/// lattice t_i = i * dt front to back; in a bricked volume it translates through the page table
/// once per brick entered (empty: skip the brick; constant: no texture fetch; resident: sample
/// the atlas slot).
#pragma once

#include <map>
#include <memory>

#include <brickray/core/gl.h>
#include <brickray/core/image.h>
#include <brickray/core/shader.h>
#include <brickray/raycast/render_settings.h>
#include <brickray/residency/gpu_volume.h>

namespace brickray {

/// Renders GPU volumes; needs a current GL context for its whole life.
class GpuRaycaster {
  public:
    /// Compiles the ray-casting programs from `shaders` (throws ShaderError).
    explicit GpuRaycaster(const ShaderLibrary& shaders = ShaderLibrary());

    /// Renders a bricked volume.
    Image render(const GpuBrickedVolume& volume, const Camera& camera,
                 const RenderSettings& settings, RenderStats* stats = nullptr);
    /// Renders a dense-texture volume: the same lattice and shading without bricks.
    Image render(const GpuDenseVolume& volume, const Camera& camera, const RenderSettings& settings,
                 RenderStats* stats = nullptr);

  private:
    struct Frame;
    Image run(const gl::ComputeProgram& program, const Frame& frame, RenderStats* stats);

    gl::ComputeProgram bricked_, dense_;
    gl::Buffer params_, stats_;
};

}  // namespace brickray
