/// @file metaimage.cpp
/// MetaImage (ITK / VTK): a "Key = Value" text header that ends with ElementDataFile, then
/// the voxels either right after that line (LOCAL, .mha) or in a data file named relative to
/// the header (.mhd). CompressedData = True means one zlib stream, decoded with inflate as it
/// is read. HeaderSize skips bytes of the data file (-1: the data is the file's last bytes).
#include <cmath>
#include <map>

#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

using Fields = std::map<std::string, std::string>;  ///< lower-case key -> value

bool isDataFileLine(std::string_view line) {
    size_t equals = line.find('=');
    return equals != std::string_view::npos &&
           toLower(trim(line.substr(0, equals))) == "elementdatafile";
}

Fields parseHeader(const std::string& path, uint64_t& dataStart) {
    TextHeader text = readTextHeader(path, isDataFileLine);
    if (!text.complete) throw IoError(path, "MetaImage header has no ElementDataFile line");
    Fields fields;
    for (const std::string& line : text.lines) {
        size_t equals = line.find('=');
        if (trim(line).empty() || equals == std::string::npos) continue;
        fields[toLower(trim(std::string_view(line).substr(0, equals)))] =
            std::string(trim(std::string_view(line).substr(equals + 1)));
    }
    if (!fields.count("objecttype") && !fields.count("ndims"))
        throw IoError(path, "not a MetaImage header (no ObjectType or NDims)");
    dataStart = text.endOffset;
    return fields;
}

const std::string* find(const Fields& fields, const char* key) {
    auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
}

bool isTrue(const Fields& fields, const char* key) {
    const std::string* value = find(fields, key);
    return value && toLower(*value) == "true";
}

StoredType parseElementType(const std::string& path, const Fields& fields) {
    const std::string* type = find(fields, "elementtype");
    if (!type) throw IoError(path, "MetaImage header has no ElementType");
    if (*type == "MET_UCHAR") return StoredType::U8;
    if (*type == "MET_SHORT") return StoredType::I16;
    if (*type == "MET_USHORT") return StoredType::U16;
    if (*type == "MET_FLOAT") return StoredType::F32;
    if (*type == "MET_DOUBLE") return StoredType::F64;
    throw IoError(path,
                  "unsupported type " + printable(*type) +
                      " (supported: MET_UCHAR, MET_SHORT, MET_USHORT, MET_FLOAT, MET_DOUBLE)");
}

/// Up to three numbers of a field (missing trailing axes keep `fallback`).
glm::dvec3 parseTriple(const std::string& path, const Fields& fields, const char* key, int ndims,
                       glm::dvec3 fallback) {
    const std::string* value = find(fields, key);
    if (!value) return fallback;
    std::vector<std::string> words = splitWords(*value);
    if (words.size() < size_t(ndims))
        throw IoError(path, std::string("MetaImage ") + key + " '" + printable(*value) +
                                "' has fewer than " + std::to_string(ndims) + " values");
    for (int axis = 0; axis < ndims; ++axis)
        fallback[axis] = parseReal(path, key, words[size_t(axis)]);
    return fallback;
}

/// The direction from TransformMatrix (or its synonyms Rotation, Orientation): NDims^2
/// numbers, each NDims of them one index axis's world direction (how ITK writes and reads it).
/// Returns a note for desc.source where it is not used.
std::string parseDirection(const std::string& path, const Fields& fields, int ndims,
                           VolumeDesc& desc) {
    const std::string* value = nullptr;
    for (const char* key : {"transformmatrix", "rotation", "orientation"})
        if (!value) value = find(fields, key);
    if (!value) return "";
    std::vector<std::string> words = splitWords(*value);
    if (words.size() != size_t(ndims * ndims))
        throw IoError(path, "MetaImage TransformMatrix '" + printable(*value) + "' needs " +
                                std::to_string(ndims * ndims) + " values");
    glm::dmat3 axes(1.0);
    for (int a = 0; a < ndims; ++a)
        for (int r = 0; r < ndims; ++r)
            axes[a][r] = parseReal(path, "TransformMatrix", words[size_t(a * ndims + r)]);
    for (int a = 0; a < 3; ++a) axes[a] *= desc.spacing[a];
    const glm::dvec3 spacing = desc.spacing;  // ElementSpacing is the spacing, whatever the
    const bool turned = setAxes(axes, desc);  // matrix's rounding
    desc.spacing = spacing;
    if (turned) return "";
    return "TransformMatrix " + printable(*value) + " is not a rotation: drawn axis-aligned";
}

std::string parseGeometry(const std::string& path, const Fields& fields, VolumeDesc& desc) {
    const std::string* ndimsText = find(fields, "ndims");
    const std::string* dimSize = find(fields, "dimsize");
    if (!ndimsText || !dimSize) throw IoError(path, "MetaImage header needs NDims and DimSize");
    int64_t ndims = parseInteger(path, "NDims", *ndimsText);
    if (ndims != 2 && ndims != 3)
        throw IoError(path, "MetaImage NDims " + std::to_string(ndims) + " not supported (2 or 3)");
    std::vector<std::string> sizes = splitWords(*dimSize);
    if (sizes.size() < size_t(ndims))
        throw IoError(
            path, "MetaImage DimSize '" + printable(*dimSize) + "' has fewer than NDims values");
    glm::i64vec3 dims(1);
    for (int axis = 0; axis < int(ndims); ++axis)
        dims[axis] = parseInteger(path, "DimSize", sizes[size_t(axis)]);
    requireValidDims(path, dims, "DimSize");
    desc.dims = glm::ivec3(dims);
    // ElementSpacing is the distance between voxel centres; ElementSize its older stand-in.
    glm::dvec3 spacing = parseTriple(path, fields, "elementsize", int(ndims), glm::dvec3(1.0));
    spacing = parseTriple(path, fields, "elementspacing", int(ndims), spacing);
    for (int axis = 0; axis < 3; ++axis)
        desc.spacing[axis] = spacing[axis] > 0.0 ? spacing[axis] : 1.0;
    glm::dvec3 offset(0.0);
    for (const char* key : {"origin", "position", "offset"})
        offset = parseTriple(path, fields, key, int(ndims), offset);
    std::string note = parseDirection(path, fields, int(ndims), desc);
    desc.origin = cornerFromFirstCentre(offset, desc.spacing, desc.direction);
    return note;
}

/// The data file and its first data byte (before HeaderSize).
std::pair<std::string, uint64_t> locateData(const std::string& path, const Fields& fields,
                                            uint64_t headerEnd) {
    const std::string& name = *find(fields, "elementdatafile");
    if (name == "LOCAL") return {path, headerEnd};
    if (name.starts_with("LIST") || name.find('%') != std::string::npos ||
        splitWords(name).size() > 1)
        throw IoError(path, "multi-file MetaImage data ('" + printable(name) + "') not supported");
    return {dataFilePath(path, name), 0};
}

}  // namespace

std::unique_ptr<VolumeSource> openMetaImage(const std::string& path, int channel) {
    requireFile(path);
    uint64_t headerEnd = 0;
    Fields fields = parseHeader(path, headerEnd);
    VolumeDesc desc;
    std::string note = parseGeometry(path, fields, desc);
    DenseLayout layout;
    layout.type = parseElementType(path, fields);
    int64_t channels = 1;
    if (const std::string* count = find(fields, "elementnumberofchannels"))
        channels = parseInteger(path, "ElementNumberOfChannels", *count);
    std::string channelNote = chooseChannel(path, channels, channel, layout);
    layout.bigEndian =
        isTrue(fields, "binarydatabyteordermsb") || isTrue(fields, "elementbyteordermsb");
    desc.type = deliveredType(layout);
    setNominalRange(desc, layout);
    const bool compressed = isTrue(fields, "compresseddata");

    auto [dataFile, start] = locateData(path, fields, headerEnd);
    int64_t headerSize = 0;
    if (const std::string* size = find(fields, "headersize"))
        headerSize = parseInteger(path, "HeaderSize", *size);
    uint64_t dataBytes = voxelBytes(dataFile, desc, layout.type, layout.channels);
    if (headerSize == -1 && !compressed) {
        uint64_t size = fileSize(dataFile);
        start = size >= dataBytes ? size - dataBytes : 0;
    } else if (headerSize < 0) {
        throw IoError(path, "bad HeaderSize " + std::to_string(headerSize));
    } else {
        start += uint64_t(headerSize);
    }
    std::string extra = compressed ? "zlib" : "";
    if (dataFile != path) extra += (extra.empty() ? "data " : " data ") + dataFile;
    if (!note.empty()) extra += (extra.empty() ? "" : " ") + note;
    if (!channelNote.empty()) extra += (extra.empty() ? "" : " ") + channelNote;
    desc.source = describeSource("mhd", path, desc, extra);
    if (compressed) {
        requireInflatable(dataFile, start, 0, desc, layout.type, "zlib", layout.channels);
        return std::make_unique<DenseFileSource>(desc, layout, openInflateReader(dataFile, start));
    }
    layout.dataOffset = start;
    requireDataBytes(dataFile, start, desc, layout.type, layout.channels);
    return std::make_unique<DenseFileSource>(desc, layout, openPlainReader(dataFile, 0));
}

}  // namespace brickray::readers
