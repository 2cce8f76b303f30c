/// @file volume_source.h
/// Where voxels come from: a volume read in z-slabs. Readers of files (raw, NRRD, NIfTI, MHD, TIFF,
/// OpenVDB) and the procedural generators all implement it, so the bricker never holds more
/// than the slabs it is assembling, whatever the size of the input.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <brickray/core/volume.h>

namespace brickray {

/// Where a sparse source writes a slab cut into square xy tiles (VolumeSource::readTiles()):
/// tile (tx, ty) covers x in [tx * edge, (tx + 1) * edge) and y likewise, clipped to the
/// volume. Called concurrently for distinct tiles, once per tile.
class TileSink {
  public:
    virtual ~TileSink() = default;
    /// Every voxel of the tile in every plane of the slab holds `value` and is `active` (or not).
    virtual void uniform(int tx, int ty, float value, bool active) = 0;
    /// The tile's voxels: edge * edge * count values (x fastest, then y, then z) and flags alike,
    /// what readSlab() gives for them; entries past the volume's border are ignored.
    virtual void dense(int tx, int ty, const float* values, const uint8_t* active) = 0;
};

/// A volume read slab by slab.
class VolumeSource {
  public:
    virtual ~VolumeSource() = default;
    /// dims, spacing, origin, type; valueMin/valueMax may be nominal until the data is read.
    virtual VolumeDesc desc() const = 0;
    /// Reads voxels with z in [z0, z0 + count), x fastest then y, in data units, into `values`.
    /// When `active` is not null and the source is sparse(), also writes 1 for active voxels and
    /// 0 for inactive ones (whose value is the background). Sources are read in increasing z
    /// order; a reader may make other orders slower but not wrong. Throws IoError naming the
    /// file and what is wrong (short file, corrupt data).
    virtual void readSlab(int z0, int count, float* values, uint8_t* active) = 0;
    /// The same voxels in the storage type desc().type (native byte order), for sources that
    /// hold them so: exactly what readSlab() then encodeVoxels() would give, without the
    /// detour through float. Returns false, writing nothing, where the source cannot (the
    /// default; then readSlab() is used). Only for sources that are not sparse().
    virtual bool readStoredSlab(int /*z0*/, int /*count*/, void* /*voxels*/) { return false; }
    /// Rows [y0, y1) of planes [z0, z0 + count) as readStoredSlab() gives them (plane after
    /// plane, each (y1 - y0) * X voxels), for bricking in bands of rows when planes are too
    /// wide for memory. Returns false, writing nothing, where the source cannot (the default;
    /// then whole planes are read one at a time and cut). count 0 asks, reading nothing.
    virtual bool readStoredRows(int /*z0*/, int /*count*/, int /*y0*/, int /*y1*/,
                                void* /*voxels*/) {
        return false;
    }
    /// Planes [z0, z0 + count) of a sparse() source into `sink`, tile by tile, with the values
    /// and flags readSlab() gives, in time that follows what the source stores: a tile that
    /// one value covers is reported uniform without visiting its voxels. Returns false,
    /// writing nothing, where the source cannot (the default).
    virtual bool readTiles(int /*z0*/, int /*count*/, int /*edge*/, TileSink& /*sink*/) {
        return false;
    }
    /// Interleaved channels of the file (ReaderOptions::channel picked the one read); 1 for
    /// single-channel sources.
    virtual int channels() const { return 1; }
    /// True for sources with inactive voxels (OpenVDB grids): bricks with no active voxel
    /// become Empty bricks.
    virtual bool sparse() const { return false; }
    /// The value of the space the source does not store (OpenVDB's background), which Empty
    /// bricks stand for.
    virtual double background() const { return 0.0; }
    /// True for a signed distance field (an OpenVDB level set): the surface is its zero
    /// crossing, which the coarse levels must keep in place.
    virtual bool levelSet() const { return false; }
};

}  // namespace brickray
