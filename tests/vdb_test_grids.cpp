#include "vdb_test_grids.h"

#include <unistd.h>

#include <filesystem>
#include <string>

#include <openvdb/openvdb.h>

namespace brickray::test {

VdbGrid& VdbGrid::on(glm::ivec3 at, double value) {
    edits.push_back({Edit::On, at, value});
    return *this;
}

VdbGrid& VdbGrid::off(glm::ivec3 at, double value) {
    edits.push_back({Edit::Off, at, value});
    return *this;
}

VdbGrid& VdbGrid::tile(int level, glm::ivec3 at, double value, bool active) {
    edits.push_back({Edit::Tile, at, value, level, active});
    return *this;
}

namespace {

template <typename GridT>
openvdb::GridBase::Ptr build(const VdbGrid& spec) {
    using V = typename GridT::ValueType;
    auto grid = GridT::create(V(spec.background));
    grid->setName(spec.name);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(spec.voxelSize));
    auto& tree = grid->tree();
    for (const VdbGrid::Edit& e : spec.edits) {
        openvdb::Coord c(e.at.x, e.at.y, e.at.z);
        V v = V(e.value);
        switch (e.kind) {
            case VdbGrid::Edit::On:
                tree.setValueOn(c, v);
                break;
            case VdbGrid::Edit::Off:
                tree.setValueOff(c, v);
                break;
            case VdbGrid::Edit::Tile:
                tree.addTile(openvdb::Index(e.tileLevel), c, v, e.tileActive);
        }
    }
    return grid;
}

}  // namespace

void writeVdb(const std::string& path, const std::vector<VdbGrid>& grids) {
    openvdb::initialize();
    openvdb::GridPtrVec out;
    for (const VdbGrid& g : grids) {
        switch (g.type) {
            case VdbType::Bool:
                out.push_back(build<openvdb::BoolGrid>(g));
                break;
            case VdbType::Float:
                out.push_back(build<openvdb::FloatGrid>(g));
                break;
            case VdbType::Double:
                out.push_back(build<openvdb::DoubleGrid>(g));
                break;
            case VdbType::Int32:
                out.push_back(build<openvdb::Int32Grid>(g));
                break;
        }
    }
    // Tests run as parallel processes, and some write the same grid: each writes its own
    // temporary, and the rename is atomic, so that a reader never sees a half-written file.
    std::string tmp = path + ".writing." + std::to_string(::getpid());
    openvdb::io::File(tmp).write(out);
    std::filesystem::rename(tmp, path);
}

void writeTurnedVdbGrid(const std::string& path, const glm::dmat3& direction, glm::dvec3 spacing,
                        glm::dvec3 firstCentre) {
    openvdb::initialize();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("turned");
    for (int z = 0; z < 5; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 3; ++x)
                grid->tree().setValueOn({x, y, z}, float(1 + x + 3 * y + 12 * z));
    // OpenVDB multiplies row vectors: row a of the matrix is where index axis a goes.
    openvdb::Mat4d m = openvdb::Mat4d::identity();
    for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) m(a, c) = direction[a][c] * spacing[a];
    for (int c = 0; c < 3; ++c) m(3, c) = firstCentre[c];
    grid->setTransform(openvdb::math::Transform::createLinearTransform(m));
    std::string tmp = path + ".writing." + std::to_string(::getpid());
    openvdb::io::File(tmp).write({grid});
    std::filesystem::rename(tmp, path);
}

}  // namespace brickray::test
