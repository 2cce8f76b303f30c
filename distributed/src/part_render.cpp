#include <brickray/distributed/part_render.h>

#include <limits>

#include <brickray/core/error.h>

namespace brickray {

bool resumesParts(const RenderSettings& settings, CompositeMode mode) {
    return mode == CompositeMode::Exact && settings.mode == RenderMode::Dvr;
}

RenderSettings partSettings(const RenderSettings& settings, const RenderPart& part,
                            CompositeMode mode) {
    RenderSettings s = settings;
    s.part = part;
    if (resumesParts(settings, mode) && !s.part->resume) {
        auto standIn = std::make_shared<PartFrame>();
        standIn->image = Image(s.width, s.height);
        standIn->depth.assign(size_t(s.width) * size_t(s.height),
                              std::numeric_limits<float>::infinity());
        s.part->resume = standIn;
    }
    return s;
}

PartResult renderPart(StreamingVolume& volume, GpuRaycaster& raycaster, const Camera& camera,
                      const RenderSettings& settings, int maxFrames, ResidencyReport* report) {
    if (!settings.part) throw InputError("renderPart needs settings with a part");
    volume.residency->resetLevelShift();
    StreamedFrame frame = renderStreaming(*volume.residency, raycaster, volume.maps.get(), camera,
                                          settings, maxFrames);
    if (report) *report = frame.report;
    PartResult result;
    result.image = std::move(frame.image);
    result.depth = std::move(frame.depth);
    result.values = raycaster.lastPartValues();
    result.stats = frame.stats;
    result.frames = frame.frames;
    return result;
}

PartResult renderInParts(const BrkFile& file, const std::shared_ptr<const BrickReader>& reader,
                         const Camera& camera, const RenderSettings& settings,
                         const ResidencyOptions& options, int parts, CompositeMode mode,
                         int maxFrames, GpuRaycaster* raycaster) {
    const KdTree tree = splitBrkFile(file, parts);
    const std::vector<int> order = visibilityOrder(tree, file.desc(0).toBox(camera.eye));
    const bool resume = resumesParts(settings, mode);
    std::vector<PartResult> results;
    std::shared_ptr<const PartFrame> inFront;
    std::unique_ptr<GpuRaycaster> own;
    if (!raycaster) raycaster = (own = std::make_unique<GpuRaycaster>()).get();
    for (int p : order) {
        RenderSettings s = partSettings(settings, partBox(tree, p), mode);
        StreamingVolume volume = openStreaming(file, reader, s, options);
        s.regionSize = volume.regionSize;
        if (resume && inFront) s.part->resume = inFront;
        if (resume && !inFront) s.part->resume.reset();
        PartResult r = renderPart(volume, *raycaster, camera, s, maxFrames);
        if (resume) {
            auto next = std::make_shared<PartFrame>();
            next->image = r.image, next->depth = r.depth;
            inFront = next;
            // The last part's frame is the whole; the stats add up along the chain.
            if (!results.empty()) {
                addPartStats(results.back().stats, r.stats);
                r.stats = results.back().stats;
                r.frames += results.back().frames;
                results.clear();
            }
        }
        results.push_back(std::move(r));
    }
    if (resume) return std::move(results.back());
    return compositeTree(settings.mode, std::move(results));
}

}  // namespace brickray
