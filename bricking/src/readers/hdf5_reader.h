/// @file hdf5_reader.h
/// The HDF5 reader (private to the bricking stage): built only where libhdf5 was found
/// (BRICKRAY_HAVE_HDF5); open.cpp says so in its error otherwise.
#pragma once

#include <memory>
#include <string>

#include <brickray/bricking/readers.h>
#include <brickray/bricking/volume_source.h>

namespace brickray::readers {

/// An HDF5 file: the dataset `options.dataset` names; else an Imaris (.ims) file's image at
/// `options.level` and `options.channel`; else the file's only 3D numeric dataset. Throws
/// IoError naming the file and the problem (no such dataset, not 3D, unsupported type, an
/// Imaris size larger than its dataset, a filter libhdf5 lacks).
std::unique_ptr<VolumeSource> openHdf5(const std::string& path, const ReaderOptions& options);

}  // namespace brickray::readers
