/// @file dicom.cpp
/// DICOM series through GDCM: a folder (searched with its subfolders) or one file.
///
/// Scanning reads each file's header only (GDCM stops before the pixel data) and turns it into
/// frames: one per classic single-frame file, one per frame of an enhanced multi-frame file
/// (its per-frame functional groups give each frame's position, and its shared or per-frame
/// groups the orientation, pixel spacing and rescale). Frames are grouped by SeriesInstanceUID
/// and, within one UID, by ImageOrientationPatient (equal within 1e-4 per component): a
/// localizer's three planes become three series, "UID/1", "UID/2", "UID/3".
///
/// Geometry. World is DICOM's patient frame, LPS (x to the patient's left, y to the posterior,
/// z to the head), kept as the file's own space as every reader does (NIfTI RAS, MetaImage LPS):
/// index x runs along the row direction (IOP 1-3), y along the column direction (IOP 4-6), z
/// along the normal, their cross product, so the direction has determinant +1. Slices are
/// sorted by the dot of ImagePositionPatient with the normal (never SliceLocation, which many
/// scanners write with another sign or origin). The spacing is PixelSpacing (rows apart, then
/// columns apart: y, x) and, along z, the step between the sorted positions; the origin is the
/// first sorted slice's position less half a voxel. A step that differs from the median step
/// by more than 1% of it is a gap (a missing slice doubles a step) and refused; so is a step
/// under 1e-4 mm (two slices at one position). Slices whose positions move sideways too
/// (gantry tilt) are drawn axis-aligned with their axes' lengths, and the source says so.
///
/// Values. Stored samples are masked to BitsStored and sign-extended where PixelRepresentation
/// is 1, then value = stored * RescaleSlope + RescaleIntercept, per slice. Where every slope and
/// intercept is a whole number the volume is delivered as the smallest of u8, u16 and i16 that
/// holds the rescaled range of BitsStored (12-bit CT with intercept -1024: i16), else as f32
/// (16-bit signed CT with intercept -1024 needs 17 bits: f32, exact for such integers; 32-bit
/// samples past 2^24 are rounded to f32). Colour (SamplesPerPixel > 1) is refused.
///
/// Memory: one decoded frame. A single-frame file is decoded whole by gdcm::ImageReader (every
/// transfer syntax GDCM knows: native, deflate, RLE, JPEG, JPEG-LS, JPEG 2000); a multi-frame
/// file is read a frame at a time through gdcm::ImageRegionReader, kept open while the planes
/// read come from that file.
#include "dicom_reader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include <gdcmBoxRegion.h>
#include <gdcmDataSet.h>
#include <gdcmImageHelper.h>
#include <gdcmImageReader.h>
#include <gdcmImageRegionReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>

#include <brickray/bricking/bricker.h>
#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

namespace fs = std::filesystem;

const gdcm::Tag kPixelData(0x7fe0, 0x0010);
const gdcm::Tag kRows(0x0028, 0x0010);
const gdcm::Tag kSeriesUid(0x0020, 0x000e);
const gdcm::Tag kSeriesDescription(0x0008, 0x103e);
const gdcm::Tag kModality(0x0008, 0x0060);
const gdcm::Tag kPosition(0x0020, 0x0032);     // ImagePositionPatient
const gdcm::Tag kOrientation(0x0020, 0x0037);  // ImageOrientationPatient
const gdcm::Tag kPixelSpacing(0x0028, 0x0030);
const gdcm::Tag kSliceThickness(0x0018, 0x0050);
const gdcm::Tag kSpacingBetweenSlices(0x0018, 0x0088);
const gdcm::Tag kIntercept(0x0028, 0x1052);
const gdcm::Tag kSlope(0x0028, 0x1053);
const gdcm::Tag kSharedGroups(0x5200, 0x9229);
const gdcm::Tag kPerFrameGroups(0x5200, 0x9230);
const gdcm::Tag kPixelMeasures(0x0028, 0x9110);
const gdcm::Tag kPlanePosition(0x0020, 0x9113);
const gdcm::Tag kPlaneOrientation(0x0020, 0x9116);
const gdcm::Tag kValueTransformation(0x0028, 0x9145);

constexpr double kOrientationTolerance = 1e-4;
constexpr double kGapTolerance = 0.01;  ///< of the median step
constexpr double kDuplicateDistanceMm = 1e-4;

// ---- header values -------------------------------------------------------------------------

/// The text of element `tag` of `ds` without its padding (spaces, NULs), "" where absent. Every
/// element read here has a text VR (UI, LO, CS, DS, IS), the same in either byte order.
std::string text(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
    if (!ds.FindDataElement(tag)) return "";
    const gdcm::ByteValue* value = ds.GetDataElement(tag).GetByteValue();
    if (!value || !value->GetPointer()) return "";
    std::string s(value->GetPointer(), value->GetLength());
    const size_t end = s.find_last_not_of(std::string(" \0", 2));
    s.resize(end == std::string::npos ? 0 : end + 1);
    const size_t begin = s.find_first_not_of(' ');
    return begin == std::string::npos ? "" : s.substr(begin);
}

/// A DS value of exactly `count` numbers ("a\b\c"); empty where the element is absent or empty.
std::vector<double> numbers(const std::string& file, const std::string& value, const char* field,
                            size_t count) {
    std::vector<double> result;
    if (value.empty()) return result;
    size_t start = 0;
    while (start <= value.size()) {
        const size_t end = std::min(value.find('\\', start), value.size());
        result.push_back(
            parseReal(file, field, trim(std::string_view(value).substr(start, end - start))));
        start = end + 1;
    }
    if (result.size() != count)
        throw IoError(file, std::string(field) + " '" + value + "': expected " +
                                std::to_string(count) + " numbers");
    return result;
}

/// Element `tag` of the first item of sequence `macro` in `group` (a functional group item).
std::string nestedText(const gdcm::DataSet& group, const gdcm::Tag& macro, const gdcm::Tag& tag) {
    if (!group.FindDataElement(macro)) return "";
    gdcm::SmartPointer<gdcm::SequenceOfItems> items = group.GetDataElement(macro).GetValueAsSQ();
    if (!items || items->GetNumberOfItems() < 1) return "";
    return text(items->GetItem(1).GetNestedDataSet(), tag);
}

// ---- frames and series ---------------------------------------------------------------------

/// How a file's samples are stored (ImageHelper's reading of the Image Pixel module).
struct PixelLayout {
    int rows = 0, columns = 0, samples = 1, bitsAllocated = 16, bitsStored = 16, highBit = 15;
    bool isSigned = false;
    bool operator==(const PixelLayout&) const = default;
};

/// One plane of a series: a single-frame file, or one frame of a multi-frame file.
struct Frame {
    std::string file;
    int frame = 0, framesInFile = 1;
    PixelLayout pixels;
    bool placed = false;  ///< has a position and an orientation
    glm::dvec3 position{0.0};
    std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
    glm::dvec2 pixelSpacing{0.0};  ///< rows apart (y), columns apart (x); 0 where not given
    double slope = 1.0, intercept = 0.0;
    double sliceSpacing = 0.0;  ///< SpacingBetweenSlices, else SliceThickness (one-slice series)
};

struct Series {
    std::string uid, id, description, modality;
    std::vector<Frame> frames;
};

bool sameOrientation(const std::array<double, 6>& a, const std::array<double, 6>& b) {
    for (size_t i = 0; i < 6; ++i)
        if (std::abs(a[i] - b[i]) > kOrientationTolerance) return false;
    return true;
}

/// The geometry and rescale of `frame`: each element from the first of `groups` (the frame's
/// own functional groups, then the shared ones) whose macro holds it, else from the top level
/// `ds` (a classic single-frame file).
void readFrameGroups(const std::string& file, const std::vector<const gdcm::DataSet*>& groups,
                     const gdcm::DataSet& ds, Frame& frame) {
    auto value = [&](const gdcm::Tag& macro, const gdcm::Tag& tag) {
        for (const gdcm::DataSet* group : groups) {
            std::string found = nestedText(*group, macro, tag);
            if (!found.empty()) return found;
        }
        return text(ds, tag);
    };
    const std::vector<double> position =
        numbers(file, value(kPlanePosition, kPosition), "ImagePositionPatient", 3);
    const std::vector<double> orientation =
        numbers(file, value(kPlaneOrientation, kOrientation), "ImageOrientationPatient", 6);
    const std::vector<double> spacing =
        numbers(file, value(kPixelMeasures, kPixelSpacing), "PixelSpacing", 2);
    const std::vector<double> slope =
        numbers(file, value(kValueTransformation, kSlope), "RescaleSlope", 1);
    const std::vector<double> intercept =
        numbers(file, value(kValueTransformation, kIntercept), "RescaleIntercept", 1);
    frame.placed = !position.empty() && !orientation.empty();
    if (!position.empty()) frame.position = {position[0], position[1], position[2]};
    if (!orientation.empty())
        std::copy(orientation.begin(), orientation.end(), frame.orientation.begin());
    if (!spacing.empty()) frame.pixelSpacing = {spacing[0], spacing[1]};
    if (!slope.empty()) frame.slope = slope[0];
    if (!intercept.empty()) frame.intercept = intercept[0];
    for (const gdcm::Tag& tag : {kSpacingBetweenSlices, kSliceThickness}) {
        const std::vector<double> v = numbers(file, value(kPixelMeasures, tag), "slice spacing", 1);
        if (!v.empty() && v[0] > 0.0 && frame.sliceSpacing == 0.0) frame.sliceSpacing = v[0];
    }
}

/// The frames of one file into `series` (keyed by UID), nothing where it holds no image.
void scanFile(const std::string& file, std::vector<Series>& series) {
    gdcm::Reader reader;
    reader.SetFileName(file.c_str());
    if (!reader.ReadUpToTag(kPixelData, {kPixelData}))
        throw IoError(file, "GDCM cannot read this DICOM file's header");
    const gdcm::File& header = reader.GetFile();
    const gdcm::DataSet& ds = header.GetDataSet();
    if (!ds.FindDataElement(kRows)) return;  // a DICOMDIR, a report, a plan: no image
    const gdcm::PixelFormat format = gdcm::ImageHelper::GetPixelFormatValue(header);
    const std::vector<unsigned int> dims = gdcm::ImageHelper::GetDimensionsValue(header);
    Frame frame;
    frame.file = file;
    frame.pixels = {int(dims[1]),
                    int(dims[0]),
                    int(format.GetSamplesPerPixel()),
                    int(format.GetBitsAllocated()),
                    int(format.GetBitsStored()),
                    int(format.GetHighBit()),
                    format.GetPixelRepresentation() == 1};
    const uint64_t frames = std::max(1u, dims.size() > 2 ? dims[2] : 1u);
    // Every frame takes a byte of the file at least: a NumberOfFrames past that is not trusted.
    if (frames > fileSize(file))
        throw IoError(
            file, "NumberOfFrames " + std::to_string(frames) + " is more than the file's bytes");
    frame.framesInFile = int(frames);
    // Decoding allocates whole frames: what the header claims is refused before GDCM trusts it
    // when it is far more than any codec makes of the file's bytes (RLE's worst case is 128:1).
    const uint64_t decoded = uint64_t(dims[0]) * uint64_t(dims[1]) *
                             uint64_t(std::max(1, frame.pixels.samples)) *
                             uint64_t(std::max(8, frame.pixels.bitsAllocated) / 8) * frames;
    constexpr uint64_t kFreeBytes = uint64_t(256) << 20, kMaxRatio = 1024;
    if (decoded > kFreeBytes && decoded / kMaxRatio > fileSize(file))
        throw IoError(file, std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
                                " pixels in " + std::to_string(frames) +
                                " frame(s) would decode to " + std::to_string(decoded >> 20) +
                                " MiB from a file of " + std::to_string(fileSize(file)) +
                                " bytes: more than " + std::to_string(kMaxRatio) +
                                ":1, not trusted");
    const std::string uid = text(ds, kSeriesUid);
    auto at =
        std::find_if(series.begin(), series.end(), [&](const Series& s) { return s.uid == uid; });
    if (at == series.end()) {
        series.push_back({uid, uid, text(ds, kSeriesDescription), text(ds, kModality), {}});
        at = series.end() - 1;
    }
    gdcm::SmartPointer<gdcm::SequenceOfItems> perFrame, shared;
    if (ds.FindDataElement(kPerFrameGroups))
        perFrame = ds.GetDataElement(kPerFrameGroups).GetValueAsSQ();
    if (ds.FindDataElement(kSharedGroups)) shared = ds.GetDataElement(kSharedGroups).GetValueAsSQ();
    if (perFrame && perFrame->GetNumberOfItems() != size_t(frame.framesInFile))
        throw IoError(file, "PerFrameFunctionalGroupsSequence has " +
                                std::to_string(perFrame->GetNumberOfItems()) + " items for " +
                                std::to_string(frame.framesInFile) + " frames");
    for (int k = 0; k < frame.framesInFile; ++k) {
        std::vector<const gdcm::DataSet*> groups;
        if (perFrame) groups.push_back(&perFrame->GetItem(size_t(k) + 1).GetNestedDataSet());
        if (shared && shared->GetNumberOfItems() > 0)
            groups.push_back(&shared->GetItem(1).GetNestedDataSet());
        Frame f = frame;
        f.frame = k;
        readFrameGroups(file, groups, ds, f);
        // A classic multi-frame file (NM, RT dose) gives one position for all its frames.
        if (frame.framesInFile > 1 && !perFrame) f.placed = false;
        at->frames.push_back(std::move(f));
    }
}

/// Each UID's frames split by orientation, the ids made unique ("UID/1"...), sorted by id.
std::vector<Series> splitByOrientation(std::vector<Series> byUid) {
    std::vector<Series> result;
    for (Series& s : byUid) {
        std::vector<Series> parts;
        for (Frame& f : s.frames) {
            auto at = std::find_if(parts.begin(), parts.end(), [&](const Series& p) {
                return sameOrientation(p.frames[0].orientation, f.orientation);
            });
            if (at == parts.end()) {
                parts.push_back({s.uid, s.uid, s.description, s.modality, {}});
                at = parts.end() - 1;
            }
            at->frames.push_back(std::move(f));
        }
        for (size_t i = 0; i < parts.size() && parts.size() > 1; ++i)
            parts[i].id = s.uid + "/" + std::to_string(i + 1);
        for (Series& p : parts) result.push_back(std::move(p));
    }
    std::sort(result.begin(), result.end(),
              [](const Series& a, const Series& b) { return naturalLess(a.id, b.id); });
    return result;
}

/// The DICOM files of `path` (itself, or its folder's and subfolders', in natural order).
std::vector<std::string> dicomFiles(const std::string& path) {
    std::error_code error;
    if (!fs::is_directory(path, error)) {
        requireFile(path);
        if (!hasDicomPrefix(path))
            throw IoError(path, "not a DICOM file (no DICM prefix at byte 128)");
        return {path};
    }
    std::vector<std::string> files;
    for (fs::recursive_directory_iterator
             it(path, fs::directory_options::skip_permission_denied, error),
         end;
         it != end && !error; it.increment(error))
        if (it->is_regular_file(error) && hasDicomPrefix(it->path().string()))
            files.push_back(it->path().string());
    if (error) throw IoError(path, "cannot list the folder: " + error.message());
    std::sort(files.begin(), files.end(), naturalLess);
    return files;
}

std::vector<Series> scanSeries(const std::string& path) {
    gdcm::Trace::WarningOff();  // GDCM's own warnings would go to stderr; problems are thrown
    gdcm::Trace::ErrorOff();
    std::vector<Series> byUid;
    for (const std::string& file : dicomFiles(path)) scanFile(file, byUid);
    if (byUid.empty()) throw IoError(path, "no DICOM image (files with pixel data) found");
    return splitByOrientation(std::move(byUid));
}

// ---- a series' volume ----------------------------------------------------------------------

std::string number(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", v);
    return buffer;
}

/// The range of stored values BitsStored and the sign allow.
std::pair<double, double> storedRange(const PixelLayout& p) {
    const double span = std::ldexp(1.0, p.bitsStored);
    return p.isSigned ? std::pair(-span / 2, span / 2 - 1) : std::pair(0.0, span - 1);
}

/// The delivered type: the smallest integer type that holds every rescaled value, else f32.
VoxelType chooseType(const std::vector<Frame>& frames, VolumeDesc& desc) {
    const auto [lo, hi] = storedRange(frames[0].pixels);
    bool whole = true;
    desc.valueMin = INFINITY, desc.valueMax = -INFINITY;
    for (const Frame& f : frames) {
        whole = whole && f.slope == std::round(f.slope) && f.intercept == std::round(f.intercept);
        for (double v : {lo * f.slope + f.intercept, hi * f.slope + f.intercept})
            desc.valueMin = std::min(desc.valueMin, v), desc.valueMax = std::max(desc.valueMax, v);
    }
    if (whole && desc.valueMin >= 0 && desc.valueMax <= 255) return VoxelType::U8;
    if (whole && desc.valueMin >= 0 && desc.valueMax <= 65535) return VoxelType::U16;
    if (whole && desc.valueMin >= -32768 && desc.valueMax <= 32767) return VoxelType::I16;
    return VoxelType::F32;
}

/// Throws unless every frame has the first one's size, pixel layout and spacing, and the
/// layout is one brickray reads.
void requireUniformPixels(const std::string& where, const std::vector<Frame>& frames) {
    const Frame& first = frames[0];
    for (const Frame& f : frames) {
        if (!(f.pixels == first.pixels))
            throw IoError(where, "slices of two sizes or pixel formats (" + first.file + ": " +
                                     std::to_string(first.pixels.columns) + "x" +
                                     std::to_string(first.pixels.rows) + ", " + f.file + ": " +
                                     std::to_string(f.pixels.columns) + "x" +
                                     std::to_string(f.pixels.rows) + ")");
        if (glm::any(
                glm::greaterThan(glm::abs(f.pixelSpacing - first.pixelSpacing), glm::dvec2(1e-6))))
            throw IoError(where,
                          "slices of two PixelSpacings (" + first.file + " and " + f.file + ")");
        if (!f.placed && frames.size() > 1)
            throw IoError(where,
                          f.file +
                              (f.framesInFile > 1
                                   ? " has frames without positions of their own (no "
                                     "PerFrameFunctionalGroupsSequence)"
                                   : " has no ImagePositionPatient or ImageOrientationPatient") +
                              ": the slices' order is unknown");
    }
    const PixelLayout& p = first.pixels;
    if (p.samples != 1)
        throw IoError(
            where, std::to_string(p.samples) + " samples per pixel (colour): brickray reads one");
    if (p.bitsAllocated != 8 && p.bitsAllocated != 16 && p.bitsAllocated != 32)
        throw IoError(where, "BitsAllocated " + std::to_string(p.bitsAllocated) +
                                 ": brickray reads 8, 16 and 32");
    if (p.bitsStored < 1 || p.bitsStored > p.bitsAllocated || p.highBit != p.bitsStored - 1)
        throw IoError(where, "BitsStored " + std::to_string(p.bitsStored) + " with HighBit " +
                                 std::to_string(p.highBit) +
                                 ": brickray reads HighBit = BitsStored - 1");
}

/// The step between sorted positions along the normal; throws at a duplicate or a gap.
double uniformStep(const std::string& where, const std::string& id,
                   const std::vector<double>& along) {
    std::vector<double> steps;
    for (size_t i = 1; i < along.size(); ++i) {
        const double step = along[i] - along[i - 1];
        if (step < kDuplicateDistanceMm)
            throw IoError(where, "series " + id + ": two slices at one position (" +
                                     number(along[i]) + " mm along the normal)");
        steps.push_back(step);
    }
    if (steps.empty()) return 0.0;
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + ptrdiff_t(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (size_t i = 0; i < steps.size(); ++i)
        if (std::abs(steps[i] - median) > kGapTolerance * median)
            throw IoError(where, "series " + id + ": slices not uniformly spaced: a gap of " +
                                     number(steps[i]) + " mm between " + number(along[i]) +
                                     " and " + number(along[i + 1]) +
                                     " mm along the normal, where the others are " +
                                     number(median) + " mm apart (tolerance 1%): a slice missing?");
    return (along.back() - along.front()) / double(along.size() - 1);
}

/// Sorts the series' frames along the normal and describes the volume they make.
VolumeDesc seriesVolume(const std::string& path, Series& series, std::string& note) {
    std::vector<Frame>& frames = series.frames;
    requireUniformPixels(path, frames);
    const std::array<double, 6>& o = frames[0].orientation;
    const glm::dvec3 row(o[0], o[1], o[2]), column(o[3], o[4], o[5]);
    const glm::dvec3 normal = glm::cross(row, column);
    if (!(glm::length(normal) > 0.5))
        throw IoError(path,
                      "series " + series.id + ": ImageOrientationPatient is not two unit vectors");
    const glm::dvec3 unitNormal = glm::normalize(normal);
    std::stable_sort(frames.begin(), frames.end(), [&](const Frame& a, const Frame& b) {
        return glm::dot(a.position, unitNormal) < glm::dot(b.position, unitNormal);
    });
    std::vector<double> along;
    for (const Frame& f : frames) along.push_back(glm::dot(f.position, unitNormal));
    uniformStep(path, series.id, along);
    VolumeDesc desc;
    requireValidDims(path,
                     {frames[0].pixels.columns, frames[0].pixels.rows, int64_t(frames.size())},
                     "Rows/Columns");
    desc.dims = {frames[0].pixels.columns, frames[0].pixels.rows, int(frames.size())};
    glm::dvec2 inPlane = frames[0].pixelSpacing;
    if (inPlane.x <= 0.0 || inPlane.y <= 0.0) inPlane = {1.0, 1.0}, note += ", no PixelSpacing: 1";
    const double thickness = frames[0].sliceSpacing > 0.0 ? frames[0].sliceSpacing : 1.0;
    const glm::dvec3 step = frames.size() > 1 ? (frames.back().position - frames[0].position) /
                                                    double(frames.size() - 1)
                                              : unitNormal * thickness;
    const glm::dmat3 axes(row * inPlane.y, column * inPlane.x, step);
    if (!setAxes(axes, desc)) note += ", sheared (gantry tilt?): drawn axis-aligned";
    if (frames[0].placed)
        desc.origin = cornerFromFirstCentre(frames[0].position, desc.spacing, desc.direction);
    desc.type = chooseType(frames, desc);
    return desc;
}

// ---- the source ----------------------------------------------------------------------------

/// A series read a frame at a time.
class DicomSource final : public VolumeSource {
  public:
    DicomSource(std::string path, std::vector<Frame> frames, VolumeDesc desc)
        : path_(std::move(path)), frames_(std::move(frames)), desc_(std::move(desc)) {}
    VolumeDesc desc() const override { return desc_; }

    void readSlab(int z0, int count, float* values, uint8_t* /*active*/) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        const size_t plane = size_t(desc_.dims.x) * size_t(desc_.dims.y);
        for (int i = 0; i < count; ++i)
            readPlane(frames_[size_t(z0 + i)], values + size_t(i) * plane);
    }
    bool readStoredSlab(int z0, int count, void* voxels) override {
        const size_t plane = size_t(desc_.dims.x) * size_t(desc_.dims.y);
        values_.resize(plane);
        for (int i = 0; i < count; ++i) {
            readSlab(z0 + i, 1, values_.data(), nullptr);
            encodeVoxels(
                desc_.type, values_.data(), plane,
                static_cast<uint8_t*>(voxels) + size_t(i) * plane * voxelTypeSize(desc_.type));
        }
        return true;
    }

  private:
    /// The decoded samples of `frame` into bytes_ (native byte order, BitsAllocated wide).
    void decode(const Frame& frame) {
        const size_t bytes =
            size_t(frame.pixels.bitsAllocated / 8) * size_t(desc_.dims.x) * size_t(desc_.dims.y);
        if (frame.framesInFile == 1) {
            gdcm::ImageReader reader;
            reader.SetFileName(frame.file.c_str());
            if (!reader.Read()) throw IoError(frame.file, "GDCM cannot read this DICOM image");
            const gdcm::Image& image = reader.GetImage();
            if (image.GetBufferLength() != bytes)
                throw IoError(frame.file,
                              "GDCM decodes " + std::to_string(image.GetBufferLength()) +
                                  " bytes of pixel data, the header says " + std::to_string(bytes));
            bytes_.resize(bytes);
            if (!image.GetBuffer(reinterpret_cast<char*>(bytes_.data())))
                throw IoError(
                    frame.file,
                    "GDCM cannot decode the pixel data (transfer syntax " +
                        std::string(
                            reader.GetFile().GetHeader().GetDataSetTransferSyntax().GetString()) +
                        ")");
            return;
        }
        if (!region_ || regionFile_ != frame.file)
            openRegionReader(frame.file, bytes * size_t(frame.framesInFile));
        gdcm::BoxRegion box;
        box.SetDomain(0, unsigned(desc_.dims.x - 1), 0, unsigned(desc_.dims.y - 1),
                      unsigned(frame.frame), unsigned(frame.frame));
        region_->SetRegion(box);
        bytes_.resize(bytes);
        if (region_->ComputeBufferLength() != bytes ||
            !region_->ReadIntoBuffer(reinterpret_cast<char*>(bytes_.data()), bytes))
            throw IoError(frame.file, "GDCM cannot decode frame " + std::to_string(frame.frame) +
                                          " of " + std::to_string(frame.framesInFile));
    }

    void openRegionReader(const std::string& file, uint64_t frameBytes) {
        region_.reset();
        auto reader = std::make_unique<gdcm::ImageRegionReader>();
        reader->SetFileName(file.c_str());
        if (!reader->ReadInformation())
            throw IoError(file, "GDCM cannot read this multi-frame image");
        // GDCM reads native frames without checking the stream: a short file is caught here.
        const gdcm::TransferSyntax& syntax =
            reader->GetFile().GetHeader().GetDataSetTransferSyntax();
        if (!syntax.IsEncapsulated() && fileSize(file) < frameBytes)
            throw IoError(file,
                          "truncated: its frames need " + std::to_string(frameBytes) + " bytes");
        region_ = std::move(reader), regionFile_ = file;
    }

    /// `frame` decoded, masked, sign-extended and rescaled into `out`.
    void readPlane(const Frame& frame, float* out) {
        decode(frame);
        const PixelLayout& p = frame.pixels;
        const size_t count = size_t(desc_.dims.x) * size_t(desc_.dims.y);
        const uint32_t mask = p.bitsStored == 32 ? ~0u : (1u << p.bitsStored) - 1u;
        const int64_t sign = p.isSigned ? int64_t(1) << (p.bitsStored - 1) : 0;
        const int width = p.bitsAllocated / 8;
        for (size_t i = 0; i < count; ++i) {
            uint32_t raw = 0;
            if (width == 1) raw = bytes_[i];
            if (width == 2) {  // GDCM's buffer is in the machine's byte order
                uint16_t sample;
                std::memcpy(&sample, bytes_.data() + 2 * i, 2);
                raw = sample;
            }
            if (width == 4) std::memcpy(&raw, bytes_.data() + 4 * i, 4);
            int64_t stored = int64_t(raw & mask);
            if (p.isSigned) stored = (stored ^ sign) - sign;
            out[i] = float(double(stored) * frame.slope + frame.intercept);
        }
    }

    std::string path_;
    std::vector<Frame> frames_;
    VolumeDesc desc_;
    std::vector<uint8_t> bytes_;
    std::vector<float> values_;
    std::unique_ptr<gdcm::ImageRegionReader> region_;
    std::string regionFile_;
};

/// The series `options.series` names, or the only one; throws listing them otherwise.
Series& chooseSeries(const std::string& path, std::vector<Series>& all, const std::string& wanted) {
    if (!wanted.empty()) {
        for (Series& s : all)
            if (s.id == wanted) return s;
    } else if (all.size() == 1) {
        return all[0];
    }
    std::string list;
    for (size_t i = 0; i < all.size() && i < 8; ++i)
        list += (i ? "; " : "") + all[i].id + " (" +
                (all[i].modality.empty() ? "?" : all[i].modality) +
                (all[i].description.empty() ? "" : " '" + all[i].description + "'") + ", " +
                std::to_string(all[i].frames.size()) + " slices)";
    if (all.size() > 8) list += "; ... (brickray info lists them all)";
    if (!wanted.empty())
        throw IoError(path, "no series " + wanted + " here; the " + std::to_string(all.size()) +
                                " series: " + list);
    throw IoError(path, "holds " + std::to_string(all.size()) +
                            " DICOM series: choose one with --series: " + list);
}

}  // namespace

std::unique_ptr<VolumeSource> openDicom(const std::string& path, const ReaderOptions& options) {
    std::vector<Series> all = scanSeries(path);
    Series& series = chooseSeries(path, all, options.series);
    std::string note;
    VolumeDesc desc = seriesVolume(path, series, note);
    const Frame& first = series.frames[0];
    std::string extra = "series " + series.id +
                        (series.modality.empty() ? "" : " " + series.modality) +
                        (series.description.empty() ? "" : " '" + series.description + "'");
    if (first.framesInFile > 1) extra += ", frames of " + fs::path(first.file).filename().string();
    const bool oneRescale = std::all_of(
        series.frames.begin(), series.frames.end(),
        [&](const Frame& f) { return f.slope == first.slope && f.intercept == first.intercept; });
    if (!oneRescale)
        extra += ", rescale slope and intercept per slice";
    else if (first.slope != 1.0 || first.intercept != 0.0)
        extra += ", rescale slope " + number(first.slope) + " intercept " + number(first.intercept);
    desc.source = describeSource("dicom", path, desc, extra + note);
    return std::make_unique<DicomSource>(path, std::move(series.frames), std::move(desc));
}

}  // namespace brickray::readers

namespace brickray {

std::vector<DicomSeries> listDicomSeries(const std::string& path) {
    std::vector<readers::Series> all = readers::scanSeries(path);
    std::vector<DicomSeries> result;
    for (readers::Series& s : all) {
        DicomSeries d;
        d.id = s.id, d.description = s.description, d.modality = s.modality;
        d.slices = int(s.frames.size());
        d.dims = {s.frames[0].pixels.columns, s.frames[0].pixels.rows, d.slices};
        try {
            std::string note;
            const VolumeDesc desc = readers::seriesVolume(path, s, note);
            d.spacing = desc.spacing;
        } catch (const Error& e) {
            d.problem = e.what();
        }
        result.push_back(std::move(d));
    }
    return result;
}

}  // namespace brickray
