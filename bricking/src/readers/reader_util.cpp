/// @file reader_util.cpp
/// Dense voxel blocks (conversion of stored bytes to float) and header-parsing helpers.
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

/// Loads one stored value, swapping bytes when the file's order is not the machine's.
template <typename T>
T loadValue(const uint8_t* bytes, bool swap) {
    std::array<uint8_t, sizeof(T)> raw;
    std::memcpy(raw.data(), bytes, sizeof(T));
    if (swap) std::reverse(raw.begin(), raw.end());
    return std::bit_cast<T>(raw);
}

/// `count` voxels, of layout.channels interleaved values each, the layout's channel of each.
template <typename T>
void convertValues(const uint8_t* bytes, size_t count, bool swap, const DenseLayout& layout,
                   float* out) {
    const size_t stride = size_t(layout.channels) * sizeof(T);
    bytes += size_t(layout.channel) * sizeof(T);
    for (size_t i = 0; i < count; ++i) {
        T value = loadValue<T>(bytes + i * stride, swap);
        out[i] =
            layout.scaled ? float(double(value) * layout.slope + layout.intercept) : float(value);
    }
}

/// The whole of `text` (spaces trimmed) as a T; throws IoError naming the field otherwise.
template <typename T>
T parseNumber(const std::string& path, std::string_view field, std::string_view text) {
    text = trim(text);
    T value{};
    auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size() || text.empty())
        throw IoError(path, "bad " + std::string(field) + " value '" + printable(text) + "'");
    return value;
}

std::string dimsText(glm::ivec3 dims) {
    return std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z);
}

/// a + b; throws IoError naming `path` when the sum of a header's offset and size wraps.
uint64_t checkedSum(const std::string& path, uint64_t a, uint64_t b) {
    uint64_t sum = 0;
    if (__builtin_add_overflow(a, b, &sum))
        throw IoError(path, "the header's data offset " + std::to_string(a) + " plus " +
                                std::to_string(b) + " data bytes is more than 2^64 bytes");
    return sum;
}

}  // namespace

size_t storedTypeSize(StoredType type) {
    switch (type) {
        case StoredType::U8:
            return 1;
        case StoredType::U16:
        case StoredType::I16:
            return 2;
        case StoredType::F32:
            return 4;
        case StoredType::F64:
            return 8;
    }
    return 1;
}

VoxelType deliveredType(const DenseLayout& layout) {
    if (layout.scaled) return VoxelType::F32;
    switch (layout.type) {
        case StoredType::U8:
            return VoxelType::U8;
        case StoredType::U16:
            return VoxelType::U16;
        case StoredType::I16:
            return VoxelType::I16;
        case StoredType::F32:
        case StoredType::F64:
            return VoxelType::F32;
    }
    return VoxelType::F32;
}

void setNominalRange(VolumeDesc& desc, const DenseLayout& layout) {
    // The nominal range until the bricker measures the real one slab by slab; it is exact
    // for integer data that spans its whole type.
    double low = 0.0, high = 1.0;
    switch (layout.type) {
        case StoredType::U8:
            high = 255.0;
            break;
        case StoredType::U16:
            high = 65535.0;
            break;
        case StoredType::I16:
            low = -32768.0, high = 32767.0;
            break;
        case StoredType::F32:
        case StoredType::F64:
            break;
    }
    if (layout.scaled) {
        low = low * layout.slope + layout.intercept;
        high = high * layout.slope + layout.intercept;
        if (low > high) std::swap(low, high);
    }
    desc.valueMin = low;
    desc.valueMax = high;
}

DenseFileSource::DenseFileSource(VolumeDesc desc, DenseLayout layout,
                                 std::unique_ptr<ByteReader> reader)
    : desc_(std::move(desc)),
      layout_(layout),
      reader_(std::move(reader)),
      planeBytes_(size_t(desc_.dims.x) * size_t(desc_.dims.y) * storedTypeSize(layout.type) *
                  size_t(layout.channels)) {}

void DenseFileSource::readSlab(int z0, int count, float* values, uint8_t* /*active*/) {
    BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
    plane_.resize(planeBytes_);
    const size_t planeVoxels = size_t(desc_.dims.x) * size_t(desc_.dims.y);
    for (int i = 0; i < count; ++i) {
        uint64_t offset = layout_.dataOffset + uint64_t(z0 + i) * planeBytes_;
        reader_->read(offset, plane_.data(), planeBytes_);
        convertPlane(values + size_t(i) * planeVoxels);
    }
}

bool DenseFileSource::readStoredSlab(int z0, int count, void* voxels) {
    return readStoredRows(z0, count, 0, desc_.dims.y, voxels);
}

bool DenseFileSource::readStoredRows(int z0, int count, int y0, int y1, void* voxels) {
    BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
    BR_CHECK(y0 >= 0 && y0 <= y1 && y1 <= desc_.dims.y);
    // Stored as delivered: the same type (not f64, not scaled), so that readSlab() would
    // give exactly these values as floats.
    if (layout_.scaled || layout_.type == StoredType::F64 || layout_.channels > 1) return false;
    const size_t size = storedTypeSize(layout_.type);
    const size_t rowBytes = size_t(desc_.dims.x) * size;
    const size_t bandBytes = size_t(y1 - y0) * rowBytes;
    auto* out = static_cast<uint8_t*>(voxels);
    const uint64_t first = layout_.dataOffset + uint64_t(z0) * planeBytes_;
    if (bandBytes == planeBytes_)  // whole planes: one read
        reader_->read(first, out, size_t(count) * planeBytes_);
    else
        for (int i = 0; i < count; ++i)
            reader_->read(first + uint64_t(i) * planeBytes_ + uint64_t(y0) * rowBytes,
                          out + size_t(i) * bandBytes, bandBytes);
    const size_t bytes = size_t(count) * bandBytes;
    if (layout_.bigEndian != (std::endian::native == std::endian::big) && size > 1)
        for (size_t i = 0; i < bytes; i += size) std::reverse(out + i, out + i + size);
    return true;
}

void DenseFileSource::convertPlane(float* values) const {
    const bool swap = layout_.bigEndian != (std::endian::native == std::endian::big);
    const size_t n = size_t(desc_.dims.x) * size_t(desc_.dims.y);
    const uint8_t* bytes = plane_.data();
    switch (layout_.type) {
        case StoredType::U8:
            return convertValues<uint8_t>(bytes, n, false, layout_, values);
        case StoredType::U16:
            return convertValues<uint16_t>(bytes, n, swap, layout_, values);
        case StoredType::I16:
            return convertValues<int16_t>(bytes, n, swap, layout_, values);
        case StoredType::F32:
            return convertValues<float>(bytes, n, swap, layout_, values);
        case StoredType::F64:
            return convertValues<double>(bytes, n, swap, layout_, values);
    }
}

uint64_t voxelBytes(const std::string& path, const VolumeDesc& desc, StoredType type,
                    int channels) {
    uint64_t bytes = 0;
    const uint64_t each = storedTypeSize(type) * uint64_t(channels);
    if (__builtin_mul_overflow(uint64_t(desc.voxelCount()), each, &bytes))
        throw IoError(path, "the header declares " + dimsText(desc.dims) + " voxels of " +
                                std::to_string(each) + " bytes: more than 2^64 bytes");
    return bytes;
}

void requireDataBytes(const std::string& path, uint64_t offset, const VolumeDesc& desc,
                      StoredType type, int channels) {
    const uint64_t expected = checkedSum(path, offset, voxelBytes(path, desc, type, channels));
    const uint64_t actual = fileSize(path);
    if (actual < expected)
        throw IoError(path, "file is too short: expected " + std::to_string(expected) + " bytes (" +
                                std::to_string(offset) + " header + " + dimsText(desc.dims) +
                                " voxels of " + std::to_string(storedTypeSize(type) * channels) +
                                " bytes), got " + std::to_string(actual));
}

std::string chooseChannel(const std::string& path, int64_t channels, int wanted,
                          DenseLayout& layout) {
    constexpr int64_t kMaxChannels = 64;
    if (channels < 1 || channels > kMaxChannels)
        throw IoError(path, std::to_string(channels) + " channels: not supported (1 to " +
                                std::to_string(kMaxChannels) + ")");
    if (channels == 1) {
        if (wanted > 0)
            throw IoError(path, "has one channel: --channel " + std::to_string(wanted) +
                                    " does not exist (0 is the only one)");
        return "";
    }
    if (wanted < 0 || wanted >= channels)
        throw IoError(path, "has " + std::to_string(channels) +
                                " channels: choose one with --channel 0.." +
                                std::to_string(channels - 1) +
                                (wanted < 0 ? "" : " (not " + std::to_string(wanted) + ")"));
    layout.channels = int(channels), layout.channel = wanted;
    return "channel " + std::to_string(wanted) + " of " + std::to_string(channels);
}

void requireInflatable(const std::string& path, uint64_t start, uint64_t offset,
                       const VolumeDesc& desc, StoredType type, std::string_view stream,
                       int channels) {
    const uint64_t needed = checkedSum(path, offset, voxelBytes(path, desc, type, channels));
    const uint64_t size = fileSize(path);
    const uint64_t compressed = size > start ? size - start : 0;
    // Deflate codes at most 258 bytes with two bits (a one-bit length and a one-bit distance
    // code), so no stream inflates beyond 1032 times its size (zlib's technical notes): a
    // header that needs more is wrong, whatever the stream holds.
    constexpr uint64_t kDeflateMaxRatio = 1032;
    if (compressed < needed / kDeflateMaxRatio + (needed % kDeflateMaxRatio != 0))
        throw IoError(path, "the header declares " + std::to_string(needed) + " bytes (" +
                                std::to_string(offset) + " skipped + " + dimsText(desc.dims) +
                                " voxels of " + std::to_string(storedTypeSize(type)) +
                                " bytes), more than the " + std::to_string(compressed) + "-byte " +
                                std::string(stream) +
                                " stream can inflate to (deflate expands at most 1032:1)");
}

glm::dvec3 cornerFromFirstCentre(glm::dvec3 firstCentre, glm::dvec3 spacing,
                                 const glm::dmat3& direction) {
    return firstCentre -
           (direction == glm::dmat3(1.0) ? 0.5 * spacing : direction * (0.5 * spacing));
}

bool setAxes(const glm::dmat3& axes, VolumeDesc& desc) {
    glm::dmat3 unit(1.0);
    bool usable = true;
    for (int a = 0; a < 3; ++a) {
        double length = glm::length(axes[a]);
        if (length > 0.0 && std::isfinite(length)) {
            desc.spacing[a] = length;
            unit[a] = axes[a] / length;
        } else {
            usable = false;
        }
    }
    for (int a = 0; a < 3 && usable; ++a)
        for (int b = a + 1; b < 3; ++b)
            usable = usable && std::abs(glm::dot(unit[a], unit[b])) < 1e-3;
    if (!usable) return false;
    // Gram-Schmidt in axis order (x kept, y made normal to it, z to both with its own sign), so
    // that rounding in the header does not skew the camera.
    glm::dmat3 d;
    d[0] = unit[0];
    d[1] = glm::normalize(unit[1] - glm::dot(unit[1], d[0]) * d[0]);
    glm::dvec3 z = glm::cross(d[0], d[1]);
    d[2] = glm::dot(z, unit[2]) < 0.0 ? -z : z;
    desc.direction = d;
    return true;
}

std::string describeSource(std::string_view format, const std::string& path, const VolumeDesc& desc,
                           std::string_view extra) {
    std::ostringstream os;
    os << format << ':' << path << " (" << desc.dims.x << 'x' << desc.dims.y << 'x' << desc.dims.z
       << ' ' << voxelTypeName(desc.type) << ')';
    if (!extra.empty()) os << ' ' << extra;
    return os.str();
}

void requireValidDims(const std::string& path, glm::i64vec3 dims, std::string_view what) {
    constexpr int64_t kMaxAxis = std::numeric_limits<int>::max();
    for (int axis = 0; axis < 3; ++axis) {
        if (dims[axis] < 1 || dims[axis] >= kMaxAxis)
            throw IoError(path, "bad " + std::string(what) + ": " + std::to_string(dims.x) + "x" +
                                    std::to_string(dims.y) + "x" + std::to_string(dims.z) +
                                    " (every size must be at least 1)");
    }
    // A plane is one read: keep it addressable.
    if (double(dims.x) * double(dims.y) * double(dims.z) > 9.0e18)
        throw IoError(path, "bad " + std::string(what) + ": volume too large");
}

TextHeader readTextHeader(const std::string& path, bool (*isLast)(std::string_view line),
                          size_t maxBytes) {
    // Only the first maxBytes bytes are read: a file without newlines is not one huge line.
    const std::string text = readHead(path, maxBytes, false);
    const bool wholeFile = fileSize(path) <= text.size();
    TextHeader header;
    for (size_t begin = 0; begin < text.size();) {
        size_t newline = text.find('\n', begin);
        // A line without its newline is the end of the file, or runs past the limit.
        if (newline == std::string::npos && !wholeFile)
            throw IoError(path, "header longer than " + std::to_string(maxBytes) +
                                    " bytes: not a text header");
        size_t end = newline == std::string::npos ? text.size() : newline;
        header.endOffset = newline == std::string::npos ? text.size() : newline + 1;
        std::string line = text.substr(begin, end - begin);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        header.lines.push_back(line);
        begin = header.endOffset;
        if (isLast(line)) {
            header.complete = true;
            break;
        }
    }
    return header;
}

std::string_view trim(std::string_view text) {
    const char* space = " \t\r\n";
    size_t begin = text.find_first_not_of(space);
    if (begin == std::string_view::npos) return {};
    size_t end = text.find_last_not_of(space);
    return text.substr(begin, end - begin + 1);
}

std::string toLower(std::string_view text) {
    std::string lower(text);
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    return lower;
}

std::vector<std::string> splitWords(std::string_view text) {
    std::vector<std::string> words;
    std::istringstream is{std::string(text)};
    for (std::string word; is >> word;) words.push_back(word);
    return words;
}

int64_t parseInteger(const std::string& path, std::string_view field, std::string_view text) {
    return parseNumber<int64_t>(path, field, text);
}

double parseReal(const std::string& path, std::string_view field, std::string_view text) {
    return parseNumber<double>(path, field, text);
}

std::string parentFolder(const std::string& path) {
    std::filesystem::path parent = std::filesystem::path(path).parent_path();
    return parent.empty() ? std::string(".") : parent.string();
}

std::string resolveRelative(const std::string& folder, const std::string& name) {
    std::filesystem::path file(name);
    return file.is_absolute() ? name : (std::filesystem::path(folder) / file).string();
}

bool naturalLess(const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        bool digitA = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
        bool digitB = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
        if (digitA && digitB) {
            // Compare the runs of digits as numbers: without leading zeros, longer is larger.
            size_t endA = i, endB = j;
            while (endA < a.size() && std::isdigit(static_cast<unsigned char>(a[endA]))) ++endA;
            while (endB < b.size() && std::isdigit(static_cast<unsigned char>(b[endB]))) ++endB;
            std::string_view runA = std::string_view(a).substr(i, endA - i);
            std::string_view runB = std::string_view(b).substr(j, endB - j);
            runA.remove_prefix(std::min(runA.find_first_not_of('0'), runA.size()));
            runB.remove_prefix(std::min(runB.find_first_not_of('0'), runB.size()));
            if (runA.size() != runB.size()) return runA.size() < runB.size();
            if (runA != runB) return runA < runB;
            i = endA, j = endB;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i, ++j;
        }
    }
    if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
    return a < b;  // equal numerically ("01" vs "1"): any fixed order
}

}  // namespace brickray::readers
