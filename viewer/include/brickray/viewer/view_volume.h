/// @file view_volume.h
/// The one place the viewer's volume comes from. The viewer asks a ViewVolume, every frame, for
/// the GPU volume and skip maps to ray cast and for residency numbers to show; it never uploads
/// bricks itself. Today's implementation (makeResidentVolume) has every brick of level 0
/// resident; the streaming one (a residency manager under a GPU budget) replaces it behind this
/// interface, using update() to request the bricks a view needs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/camera.h>
#include <brickray/raycast/gpu_skip_maps.h>
#include <brickray/residency/gpu_volume.h>
#include <brickray/viewer/viewer_settings.h>

#include <string>

namespace brickray::viewer {

/// What residency looks like this frame (the HUD shows it).
struct ResidencyStatus {
    size_t residentBricks = 0;       ///< bricks holding a pool slot
    size_t dataBricks = 0;           ///< bricks of the level with data (constant/empty need none)
    size_t residentBytes = 0;        ///< GPU bytes of the pool, page table and constants
    size_t outstandingRequests = 0;  ///< bricks requested and not yet resident
    /// Nothing more will load for this view: final, or drawn coarser for good (coarserReason).
    bool converged = false;
    /// Why the view is drawn coarser than it asks, once nothing more will load for it (empty
    /// when it is not): the budget (the working set does not fit: N levels coarser) or read
    /// errors (bad bricks drawn from a coarser level).
    std::string coarserReason;
};

/// Value and (value x gradient magnitude) histograms of a volume, for the transfer-function
/// editors. Values are binned over [desc.valueMin, desc.valueMax].
struct VolumeHistograms {
    static constexpr int kValueBins = 256;
    static constexpr int kGradientBins = 64;
    std::vector<uint64_t> values;  ///< kValueBins counts
    /// kValueBins x kGradientBins counts, index g * kValueBins + v; gradient magnitude (data
    /// units per voxel, central differences) over [0, gradientMax], larger ones in the last row.
    std::vector<uint64_t> valueGradient;
    double gradientMax = 1.0;
};

/// A volume the viewer renders.
class ViewVolume {
  public:
    virtual ~ViewVolume() = default;
    virtual const VolumeDesc& desc() const = 0;
    /// Called once per frame before rendering, with the camera and settings about to be drawn.
    /// A streaming volume requests bricks here and uploads what has arrived. Returns true when
    /// the volume on the GPU changed (the viewer then renders the view again).
    virtual bool update(const Camera& camera, const ViewerSettings& settings) = 0;
    /// The volume to ray cast this frame.
    virtual const GpuBrickedVolume& gpu() const = 0;
    /// Called after each frame rendered from gpu(): a streaming volume reads what the frame
    /// found missing and used.
    virtual void afterRender() {}
    /// Skip maps at `regionSize` (4, 8 or 16, dividing the brick size), built on first use.
    virtual GpuSkipMaps& skipMaps(int regionSize) = 0;
    virtual ResidencyStatus status() const = 0;
    virtual const VolumeHistograms& histograms() const = 0;
};

/// Every brick of level 0 uploaded at once (residency's uploadAll). `regions` are the volume's
/// region min/max at some region size (reused when asked for that size; other sizes are computed
/// from the bricks). Needs a current GL context.
std::unique_ptr<ViewVolume> makeResidentVolume(BrickedVolume bricked, RegionGrid regions);

/// A .brk file streamed under ViewerSettings::gpuBudgetBytes by the residency manager, at the
/// level of detail each pixel needs (ViewerSettings::lodBias levels coarser); a budget or bias
/// change starts a new manager. Needs a current GL context.
std::unique_ptr<ViewVolume> makeStreamingVolume(const std::string& brkPath, glm::ivec2 windowSize);

/// The histograms of a bricked volume (interior voxels, Empty and Constant bricks at their value;
/// subsampled for large volumes).
VolumeHistograms computeHistograms(const BrickedVolume& volume);

}  // namespace brickray::viewer
