#include <brickray/distributed/composite.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include <brickray/core/error.h>

namespace brickray {

CompositeMode parseCompositeMode(std::string_view name) {
    if (name == "exact") return CompositeMode::Exact;
    if (name == "parallel") return CompositeMode::Parallel;
    throw InputError("unknown compositing '" + std::string(name) + "' (exact, parallel)");
}

const char* compositeModeName(CompositeMode mode) {
    return mode == CompositeMode::Exact ? "exact" : "parallel";
}

void compositeBehind(RenderMode mode, PartResult& front, const PartResult& back) {
    const size_t pixels = front.image.pixels.size();
    if (back.image.width != front.image.width || back.image.height != front.image.height ||
        front.depth.size() != pixels || back.depth.size() != pixels)
        throw InputError("parts of a frame must be the same size to composite");
    if (mode == RenderMode::Mip && (front.values.size() != pixels || back.values.size() != pixels))
        throw InputError("MIP parts need their maxima to composite");
    for (size_t i = 0; i < pixels; ++i) {
        glm::vec4& f = front.image.pixels[i];
        const glm::vec4& b = back.image.pixels[i];
        switch (mode) {
            case RenderMode::Dvr: {
                // br_composite's "over" with the back part's premultiplied sum.
                float w = 1.0f - f.a;
                f = glm::vec4(glm::vec3(f) + w * glm::vec3(b), f.a + w * b.a);
                if (front.depth[i] == std::numeric_limits<float>::infinity())
                    front.depth[i] = back.depth[i];
                break;
            }
            case RenderMode::Iso:
                if (front.depth[i] == std::numeric_limits<float>::infinity())
                    f = b, front.depth[i] = back.depth[i];
                break;
            case RenderMode::Mip:
                // The ray's first maximum wins, as a single ray's strict comparison keeps it.
                if (back.values[i] > front.values[i])
                    f = b, front.depth[i] = back.depth[i], front.values[i] = back.values[i];
                break;
        }
    }
    addPartStats(front.stats, back.stats);
    front.frames += back.frames;
}

void addPartStats(RenderStats& s, const RenderStats& t) {
    s.frameMs += t.frameMs, s.raysHit += t.raysHit, s.samples += t.samples;
    s.bricksEntered += t.bricksEntered, s.samplesEmpty += t.samplesEmpty;
    s.mapReads += t.mapReads, s.leaps += t.leaps, s.bricksCoarser += t.bricksCoarser;
    s.skipmapMs += t.skipmapMs, s.preintMs += t.preintMs;
}

PartResult compositeTree(RenderMode mode, std::vector<PartResult> parts) {
    if (parts.empty()) throw InputError("no parts to composite");
    for (size_t stride = 1; stride < parts.size(); stride *= 2)
        for (size_t i = 0; i + stride < parts.size(); i += 2 * stride)
            compositeBehind(mode, parts[i], parts[i + stride]);
    return std::move(parts[0]);
}

PartResult cropRows(const PartResult& part, int begin, int end) {
    const int w = part.image.width;
    if (begin < 0 || end > part.image.height || begin >= end)
        throw InputError("rows to crop must lie inside the image");
    const size_t from = size_t(begin) * size_t(w), count = size_t(end - begin) * size_t(w);
    PartResult rows;
    rows.image = Image(w, end - begin);
    std::copy_n(part.image.pixels.begin() + ptrdiff_t(from), count, rows.image.pixels.begin());
    rows.depth.assign(part.depth.begin() + ptrdiff_t(from),
                      part.depth.begin() + ptrdiff_t(from + count));
    if (!part.values.empty())
        rows.values.assign(part.values.begin() + ptrdiff_t(from),
                           part.values.begin() + ptrdiff_t(from + count));
    rows.stats = part.stats, rows.frames = part.frames;
    return rows;
}

void pasteRows(PartResult& into, const PartResult& rows, int begin) {
    const int w = into.image.width;
    if (rows.image.width != w || begin < 0 || begin + rows.image.height > into.image.height)
        throw InputError("rows to paste must fit the image");
    const size_t at = size_t(begin) * size_t(w);
    std::copy(rows.image.pixels.begin(), rows.image.pixels.end(),
              into.image.pixels.begin() + ptrdiff_t(at));
    std::copy(rows.depth.begin(), rows.depth.end(), into.depth.begin() + ptrdiff_t(at));
    if (!rows.values.empty())
        std::copy(rows.values.begin(), rows.values.end(), into.values.begin() + ptrdiff_t(at));
}

namespace {

template <typename T>
void put(std::vector<uint8_t>& out, const T* data, size_t count) {
    size_t at = out.size();
    out.resize(at + count * sizeof(T));
    if (count) std::memcpy(out.data() + at, data, count * sizeof(T));
}

template <typename T>
void take(const std::vector<uint8_t>& in, size_t& at, T* data, size_t count) {
    if (in.size() - at < count * sizeof(T)) throw Error("a part's message is truncated");
    if (count) std::memcpy(data, in.data() + at, count * sizeof(T));
    at += count * sizeof(T);
}

}  // namespace

std::vector<uint8_t> packPart(const PartResult& part) {
    std::vector<uint8_t> out;
    int64_t header[4] = {part.image.width, part.image.height, int64_t(part.values.size()),
                         part.frames};
    put(out, header, 4);
    put(out, part.image.pixels.data(), part.image.pixels.size());
    put(out, part.depth.data(), part.depth.size());
    put(out, part.values.data(), part.values.size());
    put(out, &part.stats, 1);
    return out;
}

PartResult unpackPart(const std::vector<uint8_t>& bytes) {
    size_t at = 0;
    int64_t header[4];
    take(bytes, at, header, 4);
    const int64_t pixels = header[0] * header[1];
    if (header[0] < 0 || header[1] < 0 || header[0] > 65536 || header[1] > 65536 ||
        (header[2] != 0 && header[2] != pixels) || header[3] < 0 || header[3] > (1 << 30))
        throw Error("a part's message has a bad header");
    PartResult part;
    part.frames = int(header[3]);
    part.image = Image(int(header[0]), int(header[1]));
    part.depth.resize(size_t(pixels));
    part.values.resize(size_t(header[2]));
    take(bytes, at, part.image.pixels.data(), part.image.pixels.size());
    take(bytes, at, part.depth.data(), part.depth.size());
    take(bytes, at, part.values.data(), part.values.size());
    take(bytes, at, &part.stats, 1);
    if (at != bytes.size()) throw Error("a part's message is longer than its header says");
    return part;
}

}  // namespace brickray
