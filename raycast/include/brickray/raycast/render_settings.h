/// @file render_settings.h
/// What a frame is asked to be, and what it cost. Shared by the GPU ray caster and the CPU
/// reference renderer, which take the same sample lattice and transfer-function lookup.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/core/camera.h>
#include <brickray/core/image.h>
#include <brickray/core/transfer_function.h>
#include <brickray/core/volume.h>
#include <brickray/raycast/skip_maps.h>
#include <brickray/raycast/transfer_function_2d.h>

namespace brickray {

/// How a sample's value is reconstructed from voxels.
enum class Interpolation {
    Linear,   ///< trilinear (hardware filtering on the GPU: about 8 fractional weight bits)
    Nearest,  ///< the voxel containing the sample (label volumes)
    /// trilinear computed in the shader from 8 texel fetches with float weights: exact to float
    /// precision and independent of where a brick lands, but slower
    LinearExact,
};
/// Parses "linear", "linear-exact" or "nearest"; throws InputError.
Interpolation parseInterpolation(std::string_view name);
/// True when the sampler must filter (only Linear uses hardware filtering).
inline bool usesHardwareFilter(Interpolation i) {
    return i == Interpolation::Linear;
}

/// What a ray computes.
enum class RenderMode {
    Dvr,  ///< direct volume rendering with the 1D transfer function
    Iso,  ///< the first crossing of isoValue, refined, shaded (Blinn-Phong), with depth
    Mip,  ///< maximum intensity projection, coloured by the transfer function at the maximum
};
RenderMode parseRenderMode(std::string_view name);  ///< "dvr", "iso", "mip"; throws InputError

/// What the parts of a distributed frame in front of a part drew: premultiplied RGBA and, per
/// pixel, the depth as the ray caster writes it (infinity where nothing was visible yet).
struct PartFrame {
    Image image;
    std::vector<float> depth;
};

/// One process's part of a frame that several render (distributed/): only the lattice samples
/// inside the half-open box [lo, hi) in box coordinates (voxel centres at i + 0.5) are taken.
/// Parts that tile space, with infinite bounds on the volume's outer faces, take every sample
/// of the frame exactly once.
struct RenderPart {
    glm::dvec3 lo{-std::numeric_limits<double>::infinity()};
    glm::dvec3 hi{std::numeric_limits<double>::infinity()};
    /// DVR, exact compositing: every ray continues from this frame (the parts in front of this
    /// one, composited), so that the sum is taken in the single-process order, bit for bit.
    std::shared_ptr<const PartFrame> resume;
    /// The rows drawn, [rowBegin, rowEnd) (rowEnd 0: every row): the rest of the image is left
    /// undefined, and the stats count the band's rays.
    int rowBegin = 0, rowEnd = 0;
};

/// One frame's parameters.
struct RenderSettings {
    int width = 512, height = 512;
    double stepVoxels = 0.5;  ///< lattice spacing in units of the smallest voxel spacing
    Interpolation interpolation = Interpolation::Linear;
    TransferFunction transferFunction;
    /// When set (DVR only), classification is by (value, gradient magnitude) with this table
    /// instead of transferFunction (which iso and MIP would use).
    std::optional<TransferFunction2D> transferFunction2D;
    /// Early ray termination at this accumulated opacity; >= 1 turns it off (exact images).
    double earlyTermination = 1.0;
    RenderMode mode = RenderMode::Dvr;
    double isoValue = 0.0;  ///< data units (Iso)
    SkipMethod method = SkipMethod::None;
    /// Voxels per region edge, a power of two: it divides the brick size or is a multiple of it.
    int regionSize = 8;
    bool countEmptySamples = false;  ///< fill RenderStats::samplesEmpty (one more fetch per sample)
    /// Fill RenderStats::phaseTicks from the shader's clock (ARB_shader_clock; bricked volumes):
    /// where a frame's time goes. The clock reads cost time of their own.
    bool profile = false;
    /// DVR only: every visible sample lit by the headlight (Blinn-Phong, as the isosurface is,
    /// with the normal from the tetrahedron gradient), its transfer-function colour as albedo and
    /// its opacity unchanged. Iso is always shaded; MIP never is.
    bool shade = false;
    /// Each ray's first sample a fraction of a step later, from a hash of its pixel and `frame`
    /// (br_jitter in br_shared.h): the rings of a regular lattice become per-pixel noise, the
    /// same in every run. The CPU reference jitters identically.
    bool jitter = false;
    uint32_t frame = 0;  ///< what the jitter hash takes besides the pixel (frames of a sequence)
    /// DVR with the 1D function: each segment between two lattice samples is classified by the
    /// transfer function integrated over the values it runs through (preintegration.h), not by
    /// its back sample alone. Ignored by iso and MIP; a 2D function refuses it (validate()).
    bool preintegrated = false;
    /// DVR with the 1D function, bricked volumes (--adaptive-step E; 0: off): where a skip-map
    /// region's values map to opacity so low that 2^s steps of it hold at most E (s <= 4), only
    /// lattice samples i that are multiples of 2^s are taken there, their opacity corrected to
    /// 2^s steps (adaptive_step.h). Pre-integration and 2D functions refuse it (validate()).
    double adaptiveStep = 0.0;
    /// Set: this frame is one part of a distributed frame (bricked volumes only).
    std::optional<RenderPart> part;
};

/// True when a frame of `s` composites pre-integrated segments (DVR, 1D function).
inline bool usesPreintegration(const RenderSettings& s) {
    return s.preintegrated && s.mode == RenderMode::Dvr && !s.transferFunction2D;
}

/// True when a frame of `s` takes long steps where opacity is low (RenderSettings::adaptiveStep).
inline bool usesAdaptiveStep(const RenderSettings& s) {
    return s.adaptiveStep > 0.0 && s.mode == RenderMode::Dvr;
}

/// Cost of one frame.
struct RenderStats {
    double frameMs = 0.0;        ///< wall time of the frame (dispatch to finished), ms
    uint64_t rays = 0;           ///< rays cast (pixels)
    uint64_t raysHit = 0;        ///< rays that met the volume's box
    uint64_t samples = 0;        ///< lattice samples taken
    uint64_t bricksEntered = 0;  ///< page-table translations (one per brick a ray enters)
    uint64_t samplesEmpty = 0;   ///< samples taken in regions the occupancy calls empty
    uint64_t mapReads = 0;       ///< skip-map reads (distance map, occupancy, region max)
    uint64_t leaps = 0;          ///< skips taken
    uint64_t bricksCoarser = 0;  ///< bricks entered that were drawn from a coarser level (missing)
    /// RenderSettings::profile: shader clock ticks summed over invocations per phase: ray set-up,
    /// skip tests, samples (page table and fetches), classification and compositing, ray end.
    std::array<double, 5> phaseTicks{};
    double skipmapMs = 0.0;  ///< skip-map rebuild time of this frame (0 when reused)
    double preintMs = 0.0;   ///< pre-integration table build of this frame (0 when reused)
};

/// The data range that transfer-function coordinates 0 and 1 map to: the function's own range
/// when it has one, else the volume's value range (widened when the volume is constant).
glm::dvec2 transferRange(const TransferFunction& tf, const VolumeDesc& volume);

/// Validates settings (image size, step) and throws InputError naming the problem.
void validate(const RenderSettings& settings);

/// A flat JSON object of the stats ("frame_ms", "rays", "samples", ...).
std::string statsJson(const RenderStats& stats);

}  // namespace brickray
