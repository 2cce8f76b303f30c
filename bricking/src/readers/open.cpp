/// @file open.cpp
/// openVolumeSource(): picks a reader and adapts the generators to VolumeSource.
///
/// Detection order: ReaderOptions::format; the "gen:" prefix; a Zarr store (a folder holding
/// .zattrs, .zarray or zarr.json, or named *.zarr; or one of those files); a folder whose first
/// DICOM or TIFF file (walking its subfolders too) is a DICOM one is a DICOM series; any other
/// folder is a TIFF stack; then the file's content (DICM at byte 128 for DICOM) (magic numbers are
/// more trustworthy than names, and a .gz name says nothing of what is inside); the extension; raw
/// when raw options were given. The content checks read at most a few hundred bytes (decompressed
/// for gzip files), and 8 bytes at each power of two from 512 where an HDF5 file's signature may
/// follow a user block.
#include <algorithm>
#include <cstring>
#include <filesystem>

#include <brickray/bricking/generators.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "dicom_reader.h"
#include "hdf5_reader.h"
#include "reader_util.h"
#include "zarr_reader.h"

namespace brickray {
namespace readers {
namespace {

constexpr size_t kSniffBytes = 1024;

class GeneratorSource final : public VolumeSource {
  public:
    explicit GeneratorSource(std::unique_ptr<VolumeGenerator> generator, const std::string& spec)
        : generator_(std::move(generator)), desc_(generator_->desc()) {
        if (desc_.source.empty()) desc_.source = spec;
    }
    VolumeDesc desc() const override { return desc_; }
    void readSlab(int z0, int count, float* values, uint8_t* /*active*/) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        generator_->fillSlab(z0, count, values);
    }

  private:
    std::unique_ptr<VolumeGenerator> generator_;
    VolumeDesc desc_;
};

uint32_t littleEndian32(const std::string& bytes, size_t offset) {
    uint32_t value = 0;
    for (size_t i = 0; i < 4; ++i) value |= uint32_t(uint8_t(bytes[offset + i])) << (8 * i);
    return value;
}

bool isNiftiHead(const std::string& head) {
    if (head.size() < 348) return false;
    uint32_t size = littleEndian32(head, 0);
    uint32_t swapped = __builtin_bswap32(size);
    return size == 348 || size == 540 || swapped == 348 || swapped == 540;
}

bool isMetaImageHead(const std::string& head) {
    // The first key of a MetaImage header is conventionally ObjectType or NDims.
    std::string_view text = trim(head);
    for (const char* key : {"ObjectType", "NDims"}) {
        if (!text.starts_with(key)) continue;
        std::string_view rest = trim(text.substr(std::strlen(key)));
        if (rest.starts_with('=')) return true;
    }
    return false;
}

/// The 8-byte signature of an HDF5 file, at offset 0 or after a user block of 512, 1024, 2048...
/// bytes.
const std::string kHdf5Signature("\x89HDF\r\n\x1a\n", 8);

bool hasHdf5UserBlock(const std::string& path) {
    const uint64_t size = fileSize(path);
    std::unique_ptr<ByteReader> reader = openPlainReader(path, 0);
    std::string bytes(kHdf5Signature.size(), '\0');
    for (uint64_t offset = 512; offset + bytes.size() <= size; offset *= 2) {
        reader->read(offset, bytes.data(), bytes.size());
        if (bytes == kHdf5Signature) return true;
    }
    return false;
}

/// A BigDataViewer XML: SpimData is its root, the first element after the XML declaration.
bool isBdvXmlHead(const std::string& head) {
    return trim(head).starts_with("<") && head.find("<SpimData") != std::string::npos;
}

bool isTiffHead(const std::string& head) {
    return head.starts_with(std::string("II*\0", 4)) || head.starts_with(std::string("MM\0*", 4)) ||
           head.starts_with(std::string("II+\0", 4)) || head.starts_with(std::string("MM\0+", 4));
}

/// A folder whose first DICOM or TIFF file, walking it and its subfolders (at most 4096
/// entries), is a DICOM file.
bool isDicomFolder(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code error;
    int entries = 0;
    for (fs::recursive_directory_iterator
             it(path, fs::directory_options::skip_permission_denied, error),
         end;
         it != end && !error && entries++ < 4096; it.increment(error)) {
        if (!it->is_regular_file(error)) continue;
        if (hasDicomPrefix(it->path().string())) return true;
        if (isTiffHead(readHead(it->path().string(), 4, false))) return false;
    }
    return false;
}

/// The format named by the file's first bytes, or "" when none.
std::string formatByContent(const std::string& path) {
    std::string head = readHead(path, kSniffBytes, false);
    if (head.starts_with("NRRD000")) return "nrrd";
    if (head.starts_with(kHdf5Signature)) return "hdf5";
    // Before TIFF: a DICOM preamble may hold a TIFF header (a dual-personality file).
    if (head.size() >= 132 && head.compare(128, 4, "DICM") == 0) return "dicom";
    if (isTiffHead(head)) return "tiff";
    if (head.size() >= 8 && littleEndian32(head, 0) == 0x56444220u) return "vdb";
    if (isMetaImageHead(head)) return "mhd";
    if (isBdvXmlHead(head)) return "bdv";
    if (isNiftiHead(head)) return "nifti";
    if (head.size() >= 2 && uint8_t(head[0]) == 0x1f && uint8_t(head[1]) == 0x8b &&
        isNiftiHead(readHead(path, 540, true)))
        return "nifti";
    if (hasHdf5UserBlock(path)) return "hdf5";
    return "";
}

bool endsWith(const std::string& name, std::string_view suffix) {
    return name.size() >= suffix.size() &&
           toLower(std::string_view(name).substr(name.size() - suffix.size())) == suffix;
}

std::string formatByExtension(const std::string& path) {
    const std::pair<std::string_view, const char*> table[] = {
        {".nrrd", "nrrd"}, {".nhdr", "nrrd"}, {".nii", "nifti"}, {".nii.gz", "nifti"},
        {".mhd", "mhd"},   {".mha", "mhd"},   {".tif", "tiff"},  {".tiff", "tiff"},
        {".vdb", "vdb"},   {".raw", "raw"},   {".h5", "hdf5"},   {".hdf5", "hdf5"},
        {".ims", "hdf5"},  {".dcm", "dicom"}};
    for (const auto& [suffix, format] : table)
        if (endsWith(path, suffix)) return format;
    return "";
}

bool hasRawOptions(const ReaderOptions& options) {
    return options.dims != glm::ivec3(0) || !options.type.empty();
}

std::string detectFormat(const std::string& path, const ReaderOptions& options) {
    std::error_code error;
    if (!std::filesystem::exists(path, error)) throw IoError(path, "no such file or directory");
    if (isZarrStore(path)) return "zarr";  // a folder (or its .zarray, .zattrs, zarr.json)
    if (std::filesystem::is_directory(path, error)) return isDicomFolder(path) ? "dicom" : "tiff";
    requireFile(path);
    std::string format = formatByContent(path);
    if (format.empty()) format = formatByExtension(path);
    if (format.empty() && hasRawOptions(options)) format = "raw";
    if (format.empty())
        throw IoError(path, "cannot tell the format of " + path +
                                "; use --format or give --dims/--type for raw");
    return format;
}

}  // namespace

std::unique_ptr<VolumeSource> openGenerator(const std::string& spec) {
    return std::make_unique<GeneratorSource>(makeGeneratorFromSpec(spec), spec);
}

bool hasDicomPrefix(const std::string& path) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) return false;
    const std::string head = readHead(path, 132, false);
    return head.size() == 132 && head.compare(128, 4, "DICM") == 0;
}

}  // namespace readers

bool isDicomInput(const std::string& path) {
    std::error_code error;
    if (std::filesystem::is_directory(path, error)) return readers::isDicomFolder(path);
    return readers::hasDicomPrefix(path);
}

#if !BRICKRAY_HAVE_GDCM
std::vector<DicomSeries> listDicomSeries(const std::string& path) {
    throw IoError(path, "DICOM input needs a build with GDCM (libgdcm-dev)");
}
#endif

std::unique_ptr<VolumeSource> openVolumeSource(const std::string& path,
                                               const ReaderOptions& options) {
    std::string format = options.format;
    if (format.empty())
        format = path.starts_with("gen:") ? "gen" : readers::detectFormat(path, options);
    if (options.channel > 0 && format != "nrrd" && format != "mhd" && format != "mha" &&
        format != "hdf5" && format != "bdv" && format != "zarr")
        throw InputError(path + ": --channel " + std::to_string(options.channel) +
                         " applies to MetaImage, NRRD, Imaris, BigDataViewer and OME-Zarr "
                         "volumes with channels, not to " +
                         format);
    if (format != "hdf5" && format != "bdv" && format != "zarr" &&
        (!options.dataset.empty() || options.level != 0))
        throw InputError(path + ": " + (options.dataset.empty() ? "--level" : "--dataset") +
                         " applies to HDF5 files, not to " + format);
    if (format != "dicom" && !options.series.empty())
        throw InputError(path + ": --series applies to DICOM folders, not to " + format);
    if (format == "gen") return readers::openGenerator(path);
    if (format == "raw") return readers::openRaw(path, options);
    if (format == "nrrd") return readers::openNrrd(path, options.channel);
    if (format == "nifti") return readers::openNifti(path);
    if (format == "mhd" || format == "mha") return readers::openMetaImage(path, options.channel);
    if (format == "tiff") return readers::openTiff(path);
    if (format == "vdb") return readers::openVdb(path, options.grid);
    if (format == "zarr") return readers::openZarr(path, options);
#if BRICKRAY_HAVE_HDF5
    if (format == "hdf5") return readers::openHdf5(path, options);
    if (format == "bdv") return readers::openBdv(path, options);
#else
    if (format == "hdf5" || format == "bdv")
        throw IoError(path, "HDF5 input needs a build with libhdf5");
#endif
#if BRICKRAY_HAVE_GDCM
    if (format == "dicom") return readers::openDicom(path, options);
#else
    if (format == "dicom") throw IoError(path, "DICOM input needs a build with GDCM (libgdcm-dev)");
#endif
    throw InputError(path + ": unknown format '" + format +
                     "' (use raw, nrrd, nifti, mhd, tiff, vdb, hdf5, bdv, zarr, dicom or gen)");
}

DenseVolume readWholeVolume(const std::string& path, const ReaderOptions& options) {
    std::unique_ptr<VolumeSource> source = openVolumeSource(path, options);
    VolumeDesc desc = source->desc();
    DenseVolume volume(desc.dims, desc.type);
    volume.desc() = desc;
    source->readSlab(0, desc.dims.z, volume.values().data(), nullptr);
    if (path.rfind("gen:", 0) != 0) volume.updateValueRange();
    return volume;
}

}  // namespace brickray
