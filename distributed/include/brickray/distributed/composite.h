/// @file composite.h
/// Sort-last compositing of the parts of a distributed frame, front to back in visibility
/// order: "over" for DVR (the parts' premultiplied RGBA), the nearest part with a hit for the
/// isosurface, and the part with the largest maximum (the nearest among equals) for MIP. The
/// isosurface and MIP pick one part's pixel, so they equal a single process's image bit for bit;
/// DVR's "over" of partial sums rounds differently from one running sum (within float precision),
/// which is why DVR has exact compositing too: each part resumes from the ones in front.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include <brickray/core/image.h>
#include <brickray/raycast/render_settings.h>

namespace brickray {

/// What one part (or a run of neighbouring parts, composited) drew.
struct PartResult {
    Image image;                ///< premultiplied RGBA
    std::vector<float> depth;   ///< as the ray caster writes it: infinity where nothing was hit
    std::vector<float> values;  ///< MIP only: each ray's maximum (normalised; -infinity: none)
    RenderStats stats;          ///< the part's (summed over parts when composited)
    int frames = 0;             ///< frames streamed (summed over parts when composited)
};

/// How the parts of a DVR frame are put together.
enum class CompositeMode {
    /// Each part continues every ray from the parts in front of it (RenderPart::resume), one
    /// after another: the single-process image bit for bit, and no parallel rendering.
    Exact,
    /// Parts render at once, then are composited over in a binary tree along the visibility
    /// order (at most log2(parts) images received per process): within float rounding of the
    /// single-process image.
    Parallel,
};
CompositeMode parseCompositeMode(std::string_view name);  ///< "exact", "parallel"; InputError
const char* compositeModeName(CompositeMode mode);

/// Adds a part's counts and times to `sum`.
void addPartStats(RenderStats& sum, const RenderStats& part);

/// Composites `back` behind `front` into `front` (the same size; InputError otherwise). Stats
/// are summed, frame times too.
void compositeBehind(RenderMode mode, PartResult& front, const PartResult& back);

/// The parts, given front to back, composited in the binary tree a distributed frame uses:
/// at stride 1, 2, 4, ... the part at position i (a multiple of twice the stride) takes in the
/// one at i + stride behind it. The same pairs in the same order as over MPI, so that both
/// give the same bits. Returns the whole (parts[0], composited into).
PartResult compositeTree(RenderMode mode, std::vector<PartResult> parts);

/// Rows [begin, end) of a part's result (image, depth, MIP maxima; stats and frames as they are).
PartResult cropRows(const PartResult& part, int begin, int end);
/// Writes `rows` (as cropRows gave them) into `into` from row `begin` on.
void pasteRows(PartResult& into, const PartResult& rows, int begin);

/// A part's result as bytes for sending, and back.
std::vector<uint8_t> packPart(const PartResult& part);
PartResult unpackPart(const std::vector<uint8_t>& bytes);

}  // namespace brickray
