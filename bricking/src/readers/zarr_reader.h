/// @file zarr_reader.h
/// The Zarr / OME-Zarr reader (private to the bricking stage): local stores, Zarr v2 (OME-Zarr
/// 0.4 and a plain array) and Zarr v3 (OME-Zarr 0.5).
#pragma once

#include <memory>
#include <string>

#include <brickray/bricking/readers.h>
#include <brickray/bricking/volume_source.h>

namespace brickray::readers {

/// True for a folder holding .zattrs, .zarray or zarr.json, a folder named *.zarr, or one of
/// those three metadata files itself (its folder is the store).
bool isZarrStore(const std::string& path);

/// A Zarr store: an OME-Zarr multiscale image (level `options.level`, channel `options.channel`,
/// time point 0, with its scale and translation as spacing and origin) or a plain array of 3 to
/// 5 dimensions (t, c, z, y, x). Throws IoError naming the metadata file and the problem.
std::unique_ptr<VolumeSource> openZarr(const std::string& path, const ReaderOptions& options);

}  // namespace brickray::readers
