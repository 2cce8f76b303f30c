/// @file bdv_xml.h
/// What a BigDataViewer (BDV) XML file says of its views (private to the bricking stage): the
/// HDF5 file that holds the voxels, the view setups and each one's transform from voxel indices
/// to world. hdf5.cpp reads the voxels; this part is text only (open.cpp recognises the file).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace brickray::readers {

/// One view setup (a channel, angle, tile or illumination) of a BDV data set.
struct BdvSetup {
    int id = 0;          ///< its `<id>`: the HDF5 groups are s%02d of it
    std::string name;    ///< its `<name>`, or ""
    glm::ivec3 size{0};  ///< `<size>` x y z at full resolution; 0 where absent
    /// The composed ViewTransforms of its registration at the chosen time point: the world
    /// position of the centre of voxel (i, j, k) is axes * (i, j, k) + translation. BDV's own
    /// `<voxelSize>` where there is no registration.
    glm::dmat3 axes{1.0};
    glm::dvec3 translation{0.0};
    bool registered = false;  ///< a ViewRegistration gave the transform
};

/// A BDV XML file (`<SpimData>` with an ImageLoader of format bdv.hdf5).
struct BdvXml {
    std::string hdf5Path;          ///< the HDF5 file, resolved against the XML's folder
    int timepoint = 0;             ///< the first of `<Timepoints>` (t%05d in the HDF5 file)
    int timepoints = 1;            ///< how many `<Timepoints>` lists
    std::vector<BdvSetup> setups;  ///< in the order of the XML
};

/// Reads and checks a BDV XML file; throws IoError naming it and what is wrong (not XML, no
/// SpimData, an image loader other than bdv.hdf5, no setups, a bad number).
BdvXml readBdvXml(const std::string& path);

}  // namespace brickray::readers
