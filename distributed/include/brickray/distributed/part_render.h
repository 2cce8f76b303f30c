/// @file part_render.h
/// Rendering one part of a distributed frame, and the whole frame as its parts in one process
/// (the oracle the MPI path is tested against, and a way to check a split on one machine).
#pragma once

#include <memory>

#include <brickray/distributed/composite.h>
#include <brickray/distributed/kd_split.h>
#include <brickray/raycast/streaming_render.h>

namespace brickray {

/// Settings for a part of a frame: `settings` with `part` (and, for an exact DVR part, a
/// stand-in resume frame, so that the frame buffers a budget counts include it).
RenderSettings partSettings(const RenderSettings& settings, const RenderPart& part,
                            CompositeMode mode);

/// Whether a frame of these settings resumes each part from the parts in front (exact DVR).
bool resumesParts(const RenderSettings& settings, CompositeMode mode);

/// Renders one part (settings.part set) streamed until final or `maxFrames`: its image, depth,
/// MIP maxima and stats. `report` (optional) receives the last frame's residency report.
PartResult renderPart(StreamingVolume& volume, GpuRaycaster& raycaster, const Camera& camera,
                      const RenderSettings& settings, int maxFrames,
                      ResidencyReport* report = nullptr);

/// The frame as `parts` processes render it (splitBrkFile), in this process: each part streamed
/// through its own residency manager under `options`, one after another, composited as `mode`
/// says (compositeTree, or each DVR part resuming from the ones in front). Needs a GL context;
/// renders with `raycaster` (one of its own when null).
PartResult renderInParts(const BrkFile& file, const std::shared_ptr<const BrickReader>& reader,
                         const Camera& camera, const RenderSettings& settings,
                         const ResidencyOptions& options, int parts, CompositeMode mode,
                         int maxFrames, GpuRaycaster* raycaster = nullptr);

}  // namespace brickray
