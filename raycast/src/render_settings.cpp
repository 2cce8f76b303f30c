#include <brickray/raycast/render_settings.h>

#include <cmath>
#include <sstream>

#include <brickray/core/error.h>

namespace brickray {

Interpolation parseInterpolation(std::string_view name) {
    if (name == "linear") return Interpolation::Linear;
    if (name == "nearest") return Interpolation::Nearest;
    if (name == "linear-exact") return Interpolation::LinearExact;
    throw InputError("unknown interpolation '" + std::string(name) +
                     "' (expected linear, linear-exact or nearest)");
}

RenderMode parseRenderMode(std::string_view name) {
    if (name == "dvr") return RenderMode::Dvr;
    if (name == "iso") return RenderMode::Iso;
    if (name == "mip") return RenderMode::Mip;
    throw InputError("unknown mode '" + std::string(name) + "' (expected dvr, iso or mip)");
}

glm::dvec2 transferRange(const TransferFunction& tf, const VolumeDesc& volume) {
    if (tf.hasRange()) return {tf.rangeLo, tf.rangeHi};
    double lo = volume.valueMin, hi = volume.valueMax;
    if (!(hi > lo)) return {lo - 0.5, lo + 0.5};
    return {lo, hi};
}

void validate(const RenderSettings& s) {
    if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
        throw InputError("image size must be between 1x1 and 16384x16384");
    if (!(s.stepVoxels > 0.0) || !std::isfinite(s.stepVoxels) || s.stepVoxels > 1000.0)
        throw InputError("step must be a positive number of voxels (at most 1000)");
    if (!(s.earlyTermination > 0.0)) throw InputError("early-termination opacity must be positive");
    // Up to 32 from the command line (render_inputs.cpp); openStreaming may go coarser.
    if (s.regionSize < 4 || s.regionSize > (1 << 16) || (s.regionSize & (s.regionSize - 1)) != 0)
        throw InputError("region size must be a power of two from 4 to 65536");
    if (!std::isfinite(s.isoValue)) throw InputError("iso value must be a finite number");
    if (s.transferFunction2D && s.mode != RenderMode::Dvr)
        throw InputError("a 2D transfer function needs mode dvr");
    if (s.transferFunction2D && s.preintegrated)
        throw InputError("pre-integration needs the 1D transfer function, not a 2D one");
    if (!(s.adaptiveStep >= 0.0 && s.adaptiveStep < 0.5))
        throw InputError("--adaptive-step must be an opacity bound in [0, 0.5)");
    if (s.adaptiveStep > 0.0 && (s.transferFunction2D || s.preintegrated))
        throw InputError(
            "--adaptive-step needs the classic 1D transfer function (not "
            "pre-integration or a 2D function)");
    // The per-voxel classification reads the 1D table; it has no 2D counterpart.
    if (s.transferFunction2D && s.method == SkipMethod::VoxelClassified)
        throw InputError("method voxel-classified does not support a 2D transfer function");
}

std::string statsJson(const RenderStats& s) {
    std::ostringstream os;
    os << "{\"frame_ms\": " << s.frameMs << ", \"rays\": " << s.rays
       << ", \"rays_hit\": " << s.raysHit << ", \"samples\": " << s.samples
       << ", \"samples_per_ray\": " << (s.rays ? double(s.samples) / double(s.rays) : 0.0)
       << ", \"bricks_entered\": " << s.bricksEntered << ", \"samples_empty\": " << s.samplesEmpty
       << ", \"map_reads\": " << s.mapReads << ", \"leaps\": " << s.leaps
       << ", \"preint_ms\": " << s.preintMs << ", \"skipmap_ms\": " << s.skipmapMs;
    double ticks = 0;
    for (double t : s.phaseTicks) ticks += t;
    if (ticks > 0) {
        // Shares of the frame's clock ticks (RenderSettings::profile).
        const char* names[] = {"setup", "skip", "sample", "classify", "end"};
        os << ", \"profile\": {";
        for (size_t k = 0; k < s.phaseTicks.size(); ++k)
            os << (k ? ", " : "") << "\"" << names[k] << "\": " << s.phaseTicks[k] / ticks;
        os << ", \"ticks\": " << ticks << "}";
    }
    os << "}";
    return os.str();
}

}  // namespace brickray
