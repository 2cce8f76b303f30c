/// @file nrrd.cpp
/// NRRD (teem's "nearly raw raster data"): a text header, then raw or gzip voxels, either in
/// the same file (.nrrd, after the blank line that ends the header) or in a detached data file
/// (.nhdr with "data file:", relative to the header's folder).
///
/// Per the NRRD specification, "line skip" counts lines of the data file before any
/// decompression, while "byte skip" counts bytes of the decoded stream (for raw encoding, of
/// the file; -1 there means "the data is the last bytes of the file").
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>

#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

enum class Encoding { Raw, Gzip };

struct NrrdHeader {
    std::map<std::string, std::string> fields;  ///< lower-case field name -> value
    uint64_t headerEnd = 0;                     ///< where attached data starts
};

bool isBlank(std::string_view line) {
    return trim(line).empty();
}

NrrdHeader parseHeader(const std::string& path) {
    TextHeader text = readTextHeader(path, isBlank);
    if (text.lines.empty() || !text.lines[0].starts_with("NRRD000"))
        throw IoError(path, "not a NRRD file (no NRRD000x magic on the first line)");
    NrrdHeader header;
    header.headerEnd = text.endOffset;
    for (size_t i = 1; i < text.lines.size(); ++i) {
        std::string_view line = text.lines[i];
        if (line.starts_with('#') || isBlank(line)) continue;
        if (line.find(":=") != std::string_view::npos) continue;  // key/value pairs: metadata
        size_t colon = line.find(": ");
        if (colon == std::string_view::npos)
            throw IoError(path, "bad NRRD header line " + std::to_string(i + 1) + ": '" +
                                    printable(line) + "'");
        header.fields[toLower(trim(line.substr(0, colon)))] =
            std::string(trim(line.substr(colon + 2)));
    }
    return header;
}

/// A field under any of its spellings (the specification allows "data file" and "datafile").
const std::string* field(const NrrdHeader& header, std::initializer_list<const char*> names) {
    for (const char* name : names) {
        auto it = header.fields.find(name);
        if (it != header.fields.end()) return &it->second;
    }
    return nullptr;
}

StoredType parseType(const std::string& path, const NrrdHeader& header) {
    const std::string* type = field(header, {"type"});
    if (!type) throw IoError(path, "NRRD header has no 'type' field");
    std::string name = toLower(*type);
    if (name == "uchar" || name == "unsigned char" || name == "uint8" || name == "uint8_t")
        return StoredType::U8;
    if (name == "short" || name == "short int" || name == "signed short" ||
        name == "signed short int" || name == "int16" || name == "int16_t")
        return StoredType::I16;
    if (name == "ushort" || name == "unsigned short" || name == "unsigned short int" ||
        name == "uint16" || name == "uint16_t")
        return StoredType::U16;
    if (name == "float") return StoredType::F32;
    if (name == "double") return StoredType::F64;
    throw IoError(path, "unsupported type " + printable(*type) +
                            " (supported: uchar, short, ushort, float, "
                            "double)");
}

Encoding parseEncoding(const std::string& path, const NrrdHeader& header) {
    const std::string* encoding = field(header, {"encoding"});
    if (!encoding) throw IoError(path, "NRRD header has no 'encoding' field");
    std::string name = toLower(*encoding);
    if (name == "raw") return Encoding::Raw;
    if (name == "gzip" || name == "gz") return Encoding::Gzip;
    throw IoError(
        path, "unsupported NRRD encoding '" + printable(*encoding) + "' (supported: raw, gzip)");
}

/// The spatial dims; a 4D file's first (fastest) axis holds interleaved channels, whose count
/// goes to `channels` (1 otherwise).
glm::ivec3 parseSizes(const std::string& path, const NrrdHeader& header, int64_t& channels) {
    const std::string* dimension = field(header, {"dimension"});
    const std::string* sizes = field(header, {"sizes"});
    if (!dimension || !sizes) throw IoError(path, "NRRD header needs 'dimension' and 'sizes'");
    int64_t n = parseInteger(path, "dimension", *dimension);
    std::vector<std::string> words = splitWords(*sizes);
    if ((n < 2 || n > 4) || words.size() != size_t(n))
        throw IoError(path, "NRRD dimension " + std::to_string(n) + " with sizes '" +
                                printable(*sizes) +
                                "' not supported (need 3D, 2D read as one slice, or 4D with "
                                "channels on the first axis)");
    const size_t first = n == 4 ? 1 : 0;
    channels = n == 4 ? parseInteger(path, "sizes", words[0]) : 1;
    glm::i64vec3 dims(1);
    for (size_t axis = first; axis < words.size(); ++axis)
        dims[int(axis - first)] = parseInteger(path, "sizes", words[axis]);
    requireValidDims(path, dims, "sizes");
    return glm::ivec3(dims);
}

/// "(x,y,z)" (or "(x,y)" in a 2D space) -> vector; "none" -> nullopt.
std::optional<glm::dvec3> parseVector(const std::string& path, std::string_view text) {
    text = trim(text);
    if (text == "none") return std::nullopt;
    if (text.size() < 2 || text.front() != '(' || text.back() != ')')
        throw IoError(path, "bad NRRD vector '" + printable(text) + "'");
    std::string_view inner = text.substr(1, text.size() - 2);
    glm::dvec3 v(0.0);
    for (int axis = 0;; ++axis) {
        size_t comma = inner.find(',');
        if (axis > 2) throw IoError(path, "NRRD vector '" + printable(text) + "' is not 2D or 3D");
        v[axis] = parseReal(path, "vector", inner.substr(0, comma));
        if (comma == std::string_view::npos) break;
        inner = inner.substr(comma + 1);
    }
    return v;
}

/// Vectors of "space directions", split at the spaces between the parentheses.
std::vector<std::string> splitVectors(std::string_view text) {
    std::vector<std::string> parts;
    for (std::string& word : splitWords(text)) {
        if (!parts.empty() && parts.back().front() == '(' && parts.back().back() != ')')
            parts.back() += word;  // "(1, 0, 0)" written with spaces inside
        else
            parts.push_back(word);
    }
    return parts;
}

/// Spacing and direction from "space directions" (the axis vectors), else spacing from
/// "spacings"; NaN or absent means 1. The world is the file's own "space" (LPS, RAS, ...).
void parseGeometry(const std::string& path, const NrrdHeader& header, int dimension,
                   VolumeDesc& desc, std::string& orientation) {
    // A 4D file's channel axis comes first, with "none" for its direction and spacing.
    const int first = dimension == 4 ? 1 : 0;
    if (const std::string* directions = field(header, {"space directions"})) {
        std::vector<std::string> vectors = splitVectors(*directions);
        glm::dmat3 axes(0.0);
        for (int axis = first; axis < std::min<int>(dimension, int(vectors.size())); ++axis) {
            std::optional<glm::dvec3> v = parseVector(path, vectors[size_t(axis)]);
            if (v && axis - first < 3) axes[axis - first] = *v;
        }
        orientation = "space directions=" + *directions;
        if (const std::string* space = field(header, {"space"})) orientation += " space=" + *space;
        if (!setAxes(axes, desc))
            orientation += " (sheared or incomplete: drawn axis-aligned, spacing kept)";
    } else if (const std::string* spacings = field(header, {"spacings"})) {
        std::vector<std::string> words = splitWords(*spacings);
        for (int axis = first; axis < std::min<int>(dimension, int(words.size())); ++axis) {
            double s = toLower(words[size_t(axis)]) == "nan"
                           ? 1.0
                           : parseReal(path, "spacings", words[size_t(axis)]);
            if (s != 0.0 && std::isfinite(s)) desc.spacing[axis - first] = std::abs(s);
        }
    }
    if (const std::string* origin = field(header, {"space origin"})) {
        if (std::optional<glm::dvec3> o = parseVector(path, *origin))
            desc.origin = cornerFromFirstCentre(*o, desc.spacing, desc.direction);
    }
}

/// Byte offset after `lines` newlines starting at `offset` (the "line skip" field).
uint64_t skipLines(const std::string& path, uint64_t offset, int64_t lines) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(offset));
    for (int64_t i = 0; i < lines; ++i) {
        in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
        if (!in) throw IoError(path, "line skip " + std::to_string(lines) + " passes the end");
    }
    return uint64_t(in.tellg());
}

/// The file holding the voxels and the offset where its data begins (line skip applied).
std::pair<std::string, uint64_t> locateData(const std::string& path, const NrrdHeader& header) {
    std::string dataFile = path;
    uint64_t start = header.headerEnd;
    if (const std::string* name = field(header, {"data file", "datafile"})) {
        if (name->starts_with("LIST") || name->find('%') != std::string::npos ||
            splitWords(*name).size() > 1)
            throw IoError(path, "multi-file NRRD data ('" + printable(*name) + "') not supported");
        dataFile = dataFilePath(path, *name);
        start = 0;
    }
    if (const std::string* lines = field(header, {"line skip", "lineskip"}))
        start = skipLines(dataFile, start, parseInteger(path, "line skip", *lines));
    return {dataFile, start};
}

/// The value range of the "min"/"max" fields, else the type's nominal one.
void setValueRange(const std::string& path, const NrrdHeader& header, const DenseLayout& layout,
                   VolumeDesc& desc) {
    setNominalRange(desc, layout);
    const std::string* low = field(header, {"min"});
    const std::string* high = field(header, {"max"});
    if (low && high) {
        desc.valueMin = parseReal(path, "min", *low);
        desc.valueMax = parseReal(path, "max", *high);
    }
}

/// Opens the voxel stream and sets layout.dataOffset (byte skip applied); `dataFile` is set to
/// the file holding the voxels.
std::unique_ptr<ByteReader> openData(const std::string& path, const NrrdHeader& header,
                                     Encoding encoding, const VolumeDesc& desc, DenseLayout& layout,
                                     std::string& dataFile) {
    auto [file, start] = locateData(path, header);
    dataFile = file;
    int64_t byteSkip = 0;
    if (const std::string* skip = field(header, {"byte skip", "byteskip"}))
        byteSkip = parseInteger(path, "byte skip", *skip);
    if (encoding == Encoding::Gzip) {
        if (byteSkip < 0) throw IoError(path, "byte skip -1 is not allowed with gzip encoding");
        layout.dataOffset = uint64_t(byteSkip);
        requireInflatable(dataFile, start, layout.dataOffset, desc, layout.type, "gzip",
                          layout.channels);
        return openGzipReader(dataFile, start);
    }
    if (byteSkip < -1) throw IoError(path, "bad byte skip " + std::to_string(byteSkip));
    const uint64_t dataBytes = voxelBytes(dataFile, desc, layout.type, layout.channels);
    const uint64_t size = fileSize(dataFile);
    layout.dataOffset =
        byteSkip == -1 ? (size >= dataBytes ? size - dataBytes : 0) : start + uint64_t(byteSkip);
    requireDataBytes(dataFile, layout.dataOffset, desc, layout.type, layout.channels);
    return openPlainReader(dataFile, 0);
}

}  // namespace

std::unique_ptr<VolumeSource> openNrrd(const std::string& path, int channel) {
    requireFile(path);
    NrrdHeader header = parseHeader(path);
    VolumeDesc desc;
    int64_t channels = 1;
    desc.dims = parseSizes(path, header, channels);
    DenseLayout layout;
    layout.type = parseType(path, header);
    const std::string channelNote = chooseChannel(path, channels, channel, layout);
    const Encoding encoding = parseEncoding(path, header);
    if (const std::string* endian = field(header, {"endian"})) layout.bigEndian = *endian == "big";
    std::string orientation;
    int dimension = int(parseInteger(path, "dimension", *field(header, {"dimension"})));
    parseGeometry(path, header, dimension, desc, orientation);
    desc.type = deliveredType(layout);
    setValueRange(path, header, layout, desc);

    std::string dataFile;
    std::unique_ptr<ByteReader> reader = openData(path, header, encoding, desc, layout, dataFile);
    std::string extra = encoding == Encoding::Gzip ? "gzip" : "";
    if (dataFile != path) extra += (extra.empty() ? "data " : " data ") + dataFile;
    if (!orientation.empty()) extra += (extra.empty() ? "" : " ") + orientation;
    if (!channelNote.empty()) extra += (extra.empty() ? "" : " ") + channelNote;
    desc.source = describeSource("nrrd", path, desc, extra);
    return std::make_unique<DenseFileSource>(desc, layout, std::move(reader));
}

}  // namespace brickray::readers
