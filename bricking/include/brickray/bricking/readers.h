/// @file readers.h
/// Opening a volume to read in z-slabs: files (raw, NRRD, NIfTI-1/2, MHD/MHA, TIFF stacks, OpenVDB,
/// HDF5: a dataset, Imaris, BigDataViewer; Zarr and OME-Zarr stores; DICOM series) and the
/// built-in generators ("gen:NAME[:SIZE]"), all as VolumeSource.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/bricking/volume_source.h>

namespace brickray {

/// How to read an input. Only raw files need the geometry fields.
struct ReaderOptions {
    /// "", "raw", "nrrd", "nifti", "mhd", "tiff", "vdb", "hdf5", "bdv", "zarr", "dicom",
    /// "gen": empty
    /// chooses by content or extension.
    std::string format;
    glm::ivec3 dims{0};             ///< raw: voxels per axis
    std::string type;               ///< raw: "u8", "u16", "i16", "f32"
    std::string endian = "little";  ///< raw: "little" or "big"
    glm::dvec3 spacing{1.0};        ///< raw: voxel spacing
    size_t headerBytes = 0;         ///< raw: bytes to skip at the start
    std::string grid;               ///< vdb: grid name (empty: the first float/double/int32 grid)
    /// Volumes of several channels (MetaImage ElementNumberOfChannels, a 4D NRRD whose first axis
    /// holds them, an Imaris file's Channel groups, a BigDataViewer file's setups, an OME-Zarr
    /// image's c axis): the one to
    /// read, from 0. -1 (the default) refuses them, saying how many there are.
    int channel = -1;
    /// hdf5: the path of the 3D dataset to read ("/group/name"); empty: an Imaris file's image,
    /// or the file's only 3D numeric dataset.
    std::string dataset;
    /// Files that hold a resolution pyramid (Imaris, BigDataViewer, OME-Zarr multiscales): the
    /// level to read, 0 the finest.
    int level = 0;
    /// dicom: the series to read when a folder holds several (DicomSeries::id, as `brickray
    /// info FOLDER` lists them); empty: the folder's only series.
    std::string series;
};

/// One series of a DICOM folder: the slices (or frames) of one SeriesInstanceUID and one
/// orientation.
struct DicomSeries {
    /// The SeriesInstanceUID, with "/N" (N from 1) after it where the series holds slices of
    /// several orientations (a localizer's three planes): what ReaderOptions::series takes.
    std::string id;
    std::string description;  ///< SeriesDescription (may be empty)
    std::string modality;     ///< Modality: CT, MR, PT...
    int slices = 0;           ///< slices, or frames of a multi-frame file
    glm::ivec3 dims{0};       ///< columns, rows, slices
    glm::dvec3 spacing{0.0};  ///< column and row spacing, then along the normal (0 where unknown)
    /// Why the series cannot be read (a gap, a duplicate position, slices of two sizes...), in
    /// the words openVolumeSource() would throw; empty where it can.
    std::string problem;
};

/// True for a DICOM file (the "DICM" prefix at byte 128) or a folder holding one (its files
/// and subfolders, looked at until one tells: the first DICOM or TIFF file decides).
bool isDicomInput(const std::string& path);

/// The series a DICOM folder (or file) holds, in the order of their ids. Reads each file's
/// header only. Throws IoError where there is no DICOM image, or the build has no GDCM.
std::vector<DicomSeries> listDicomSeries(const std::string& path);

/// Opens `path` (or a "gen:" spec). Checks what can be checked before any voxel is read (file
/// exists, header well formed, file long enough for dims x type) and throws IoError naming the
/// file and the problem, or InputError for bad options. Never modifies the input.
std::unique_ptr<VolumeSource> openVolumeSource(const std::string& path,
                                               const ReaderOptions& options = {});

/// Reads a whole volume into memory (for renderers that need every voxel: the CPU reference, or
/// volumes small enough to brick in memory). The value range is recomputed from the voxels for
/// files; generators keep their nominal range.
DenseVolume readWholeVolume(const std::string& path, const ReaderOptions& options = {});

}  // namespace brickray
