/// @file dicom_reader.h
/// The DICOM reader (private to the bricking stage): built only where GDCM was found
/// (BRICKRAY_HAVE_GDCM); open.cpp says so in its error otherwise. Telling a DICOM input needs no
/// GDCM and lives in open.cpp.
#pragma once

#include <memory>
#include <string>

#include <brickray/bricking/readers.h>
#include <brickray/bricking/volume_source.h>

namespace brickray::readers {

/// True for a regular file with "DICM" at byte 128 (the DICOM file preamble and prefix).
bool hasDicomPrefix(const std::string& path);

/// A DICOM series: the one series of a folder (or `options.series` of several), or a single
/// file (one slice, or the frames of a multi-frame file), sorted along the slice normal, with
/// the rescale applied. Throws IoError naming the folder and the problem (several series, a gap
/// or a duplicate position, slices of two sizes, colour, a transfer syntax GDCM cannot decode).
std::unique_ptr<VolumeSource> openDicom(const std::string& path, const ReaderOptions& options);

}  // namespace brickray::readers
