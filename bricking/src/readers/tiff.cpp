/// @file tiff.cpp
/// TIFF stacks through OpenImageIO: a folder of 2D slices (every .tif/.tiff file, in natural
/// order so that slice2 comes before slice10) or one multi-page TIFF (page i = slice z = i).
///
/// Every slice's header is read at open, so a stack with a slice of the wrong size or type
/// fails before any voxel is read, naming the slice. Pixels are read in their stored type
/// (OIIO's conversion to float would normalise integers to [0,1]) and converted here.
#include <algorithm>
#include <cstring>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include <brickray/bricking/bricker.h>
#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

namespace fs = std::filesystem;

/// The size and type every slice must share.
struct SliceFormat {
    int width = 0, height = 0;
    OIIO::TypeDesc type;
    std::string where;  ///< the slice the format was taken from, for messages
};

std::string sizeText(int width, int height) {
    return std::to_string(width) + "x" + std::to_string(height);
}

VoxelType voxelTypeOf(const std::string& where, const OIIO::ImageSpec& spec) {
    if (spec.nchannels != 1)
        throw IoError(where, "has " + std::to_string(spec.nchannels) +
                                 " channels; TIFF stacks must be single-channel");
    if (spec.format == OIIO::TypeDesc::UINT8) return VoxelType::U8;
    if (spec.format == OIIO::TypeDesc::UINT16) return VoxelType::U16;
    if (spec.format == OIIO::TypeDesc::INT16) return VoxelType::I16;
    if (spec.format == OIIO::TypeDesc::FLOAT) return VoxelType::F32;
    throw IoError(where, std::string("unsupported type ") + spec.format.c_str() +
                             " (supported: 8/16-bit unsigned, 16-bit signed, 32-bit float)");
}

/// Checks one slice against the first; `where` names it (a file, or "FILE page N"), `file` is
/// the file that holds it. An uncompressed slice must fit in its file (OpenImageIO itself only
/// refuses images over its limits:imagesize_MB, 32 GB).
void checkSlice(const std::string& where, const std::string& file, const OIIO::ImageSpec& spec,
                SliceFormat& format) {
    voxelTypeOf(where, spec);
    const uint64_t bytes = uint64_t(spec.width) * uint64_t(spec.height) * spec.format.size();
    if (spec.get_string_attribute("compression") == "none" && bytes > fileSize(file))
        throw IoError(where, "an uncompressed " + sizeText(spec.width, spec.height) +
                                 " slice needs " + std::to_string(bytes) + " bytes, the file has " +
                                 std::to_string(fileSize(file)));
    if (format.where.empty()) {
        format = {spec.width, spec.height, spec.format, where};
        return;
    }
    if (spec.width != format.width || spec.height != format.height)
        throw IoError(where, "slice is " + sizeText(spec.width, spec.height) + " but " +
                                 format.where + " is " + sizeText(format.width, format.height));
    if (spec.format != format.type)
        throw IoError(where, std::string("slice type ") + spec.format.c_str() + " differs from " +
                                 format.type.c_str() + " of " + format.where);
}

std::unique_ptr<OIIO::ImageInput> openImage(const std::string& path) {
    auto input = OIIO::ImageInput::open(path);
    if (!input) throw IoError(path, "cannot read as TIFF: " + OIIO::geterror());
    return input;
}

bool isTiffName(const fs::path& file) {
    std::string extension = toLower(file.extension().string());
    return (extension == ".tif" || extension == ".tiff") &&
           !file.filename().string().starts_with('.');  // "._x.tif" resource forks
}

std::vector<std::string> listSlices(const std::string& folder) {
    std::vector<std::string> names;
    std::error_code error;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder, error))
        if (entry.is_regular_file() && isTiffName(entry.path()))
            names.push_back(entry.path().filename().string());
    if (error) throw IoError(folder, "cannot list the folder: " + error.message());
    if (names.empty()) throw IoError(folder, "folder holds no .tif/.tiff slices");
    std::sort(names.begin(), names.end(), naturalLess);
    for (std::string& name : names) name = (fs::path(folder) / name).string();
    return names;
}

class TiffSource final : public VolumeSource {
  public:
    /// A folder of slices (`files` in z order) or a multi-page file (`files` = {path}).
    TiffSource(std::string path, std::vector<std::string> files, bool multiPage)
        : path_(std::move(path)), files_(std::move(files)), multiPage_(multiPage) {
        int slices = multiPage_ ? scanPages() : scanFiles();
        desc_.dims = {format_.width, format_.height, slices};
        requireValidDims(path_, glm::i64vec3(desc_.dims), "stack size");
        desc_.type = voxelTypeOf(format_.where, pageSpec_);
        DenseLayout nominal;
        nominal.type = desc_.type == VoxelType::U8    ? StoredType::U8
                       : desc_.type == VoxelType::U16 ? StoredType::U16
                       : desc_.type == VoxelType::I16 ? StoredType::I16
                                                      : StoredType::F32;
        setNominalRange(desc_, nominal);
        desc_.source =
            describeSource("tiff", path_, desc_,
                           multiPage_ ? "multi-page" : std::to_string(files_.size()) + " slices");
    }

    VolumeDesc desc() const override { return desc_; }

    void readSlab(int z0, int count, float* values, uint8_t* /*active*/) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        const size_t planeVoxels = size_t(desc_.dims.x) * size_t(desc_.dims.y);
        for (int i = 0; i < count; ++i) {
            readPlane(z0 + i);
            convertPlane(values + size_t(i) * planeVoxels);
        }
    }

  private:
    int scanFiles() {
        for (const std::string& file : files_) {
            pageSpec_ = openImage(file)->spec();
            checkSlice(file, file, pageSpec_, format_);
        }
        pageSpec_ = openImage(files_.front())->spec();
        return int(files_.size());
    }

    int scanPages() {
        input_ = openImage(path_);
        int pages = 0;
        while (input_->seek_subimage(pages, 0)) {
            checkSlice(path_ + " page " + std::to_string(pages), path_, input_->spec(), format_);
            ++pages;
        }
        pageSpec_ = input_->spec(0, 0);
        return pages;
    }

    void readPlane(int z) {
        std::string where = multiPage_ ? path_ + " page " + std::to_string(z) : files_[size_t(z)];
        std::unique_ptr<OIIO::ImageInput> sliceInput;
        OIIO::ImageInput* input = input_.get();
        if (!multiPage_) {
            sliceInput = openImage(where);
            input = sliceInput.get();
            checkSlice(where, where, input->spec(), format_);  // it may have changed since open
        }
        // Allocated on first use: opening a stack costs nothing its headers' sizes decide.
        plane_.resize(size_t(format_.width) * size_t(format_.height) * format_.type.size());
        int subimage = multiPage_ ? z : 0;
        if (!input->read_image(subimage, 0, 0, 1, format_.type, plane_.data()))
            throw IoError(where, "cannot read the slice: " + input->geterror());
    }

    void convertPlane(float* values) const {
        decodeVoxels(desc_.type, plane_.data(), plane_.size() / voxelTypeSize(desc_.type), values);
    }

    std::string path_;
    std::vector<std::string> files_;
    bool multiPage_;
    std::unique_ptr<OIIO::ImageInput> input_;  ///< multi-page: open for the source's lifetime
    SliceFormat format_;
    OIIO::ImageSpec pageSpec_;
    VolumeDesc desc_;
    std::vector<uint8_t> plane_;
};

}  // namespace

std::unique_ptr<VolumeSource> openTiff(const std::string& path) {
    std::error_code error;
    if (fs::is_directory(path, error))
        return std::make_unique<TiffSource>(path, listSlices(path), false);
    requireFile(path);
    return std::make_unique<TiffSource>(path, std::vector<std::string>{path}, true);
}

}  // namespace brickray::readers
