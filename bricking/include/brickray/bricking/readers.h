/// @file readers.h
/// Opening a volume to read in z-slabs: files (raw, NRRD, NIfTI-1/2, MHD/MHA, TIFF stacks, OpenVDB,
/// HDF5: a dataset, Imaris, BigDataViewer) and the built-in generators ("gen:NAME[:SIZE]"), all
/// as VolumeSource.
#pragma once

#include <memory>
#include <string>

#include <glm/glm.hpp>

#include <brickray/bricking/volume_source.h>

namespace brickray {

/// How to read an input. Only raw files need the geometry fields.
struct ReaderOptions {
    /// "", "raw", "nrrd", "nifti", "mhd", "tiff", "vdb", "hdf5", "bdv", "zarr", "gen": empty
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
};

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
