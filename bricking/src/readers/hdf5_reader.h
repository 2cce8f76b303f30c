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
/// Imaris size larger than its dataset, a filter libhdf5 lacks). A BigDataViewer .h5 opened
/// alone is read as its views, without the transform its XML holds.
std::unique_ptr<VolumeSource> openHdf5(const std::string& path, const ReaderOptions& options);

/// A BigDataViewer XML and the HDF5 file it names: setup `options.channel` (in the XML's
/// order) at its first time point, level `options.level`, with its registration's transform as
/// spacing, direction and origin. Throws IoError naming the file and the problem.
std::unique_ptr<VolumeSource> openBdv(const std::string& path, const ReaderOptions& options);

}  // namespace brickray::readers
