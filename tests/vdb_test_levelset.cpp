// writePlatonicLevelSet (vdb_test_grids.h), apart from the edited grids so that the two
// OpenVDB-heavy objects compile in parallel.
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetPlatonic.h>

#include "vdb_test_grids.h"

namespace brickray::test {

void writePlatonicLevelSet(const std::string& path, const std::string& name, int faces, float scale,
                           glm::vec3 center, float voxelSize, float halfWidth) {
    openvdb::initialize();
    auto grid = openvdb::tools::createLevelSetPlatonic<openvdb::FloatGrid>(
        faces, scale, openvdb::Vec3f(center.x, center.y, center.z), voxelSize, halfWidth);
    grid->setName(name);
    openvdb::io::File(path).write({grid});
}

}  // namespace brickray::test
