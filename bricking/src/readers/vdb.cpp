/// @file vdb.cpp
/// OpenVDB grids (float, double, int32) as sparse volume sources.
///
/// The volume's box is the grid's active voxel bounding box. A slab is filled with the
/// background and then with every value that differs from it (active or not: a level set's
/// interior is an inactive -background) found by walking the tree from the root and descending
/// only into nodes that overlap the slab, so a slab costs the nodes it touches, not the grid's
/// size, and the grid is never densified. Active tiles count as active voxels. The grid is
/// read whole at open, without delayed loading: delayed loading memory-maps the file and keeps
/// every leaf it loads, so the bricker (which touches every leaf) ended with the mapped file
/// and the whole grid resident, 1 GB more at 8192 wide (docs/BENCHMARKS.md).
#include <cstring>
#include <mutex>
#include <sstream>
#include <vector>

#include <openvdb/openvdb.h>
#include <tbb/parallel_for.h>

#include <brickray/core/error.h>

#include "reader_util.h"
#include "vdb_check.h"

namespace brickray::readers {
namespace {

void initialiseOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

/// Calls write(coord, value, active) for every voxel of `node` (the root, an internal node or a
/// leaf) inside `box` whose value is not the background or which is active: the voxels of
/// leaves and of tiles, active or not. An
/// inactive voxel keeps the value the tree gives it: a level set's interior is -background, not
/// the background, and its sign is what puts the surface on the right side.
template <typename NodeT, typename Write>
void visitValues(const NodeT& node, const openvdb::CoordBBox& box,
                 const typename NodeT::ValueType& background, Write& write) {
    if constexpr (NodeT::LEVEL == 0) {
        for (auto it = node.cbeginValueAll(); it; ++it)
            if ((it.isValueOn() || *it != background) && box.isInside(it.getCoord()))
                write(it.getCoord(), *it, it.isValueOn());
    } else {
        for (auto it = node.cbeginChildOn(); it; ++it)
            if (box.hasOverlap(it->getNodeBoundingBox())) visitValues(*it, box, background, write);
        for (auto it = node.cbeginValueAll(); it; ++it) {
            if (!it.isValueOn() && *it == background) continue;
            auto tile = openvdb::CoordBBox::createCube(it.getCoord(), NodeT::ChildNodeType::DIM);
            tile.intersect(box);
            if (tile.empty()) continue;
            for (auto c = tile.begin(); c; ++c) write(*c, *it, it.isValueOn());
        }
    }
}

/// The voxels of a box of a grid, block by block of leaf size, through an accessor: a box
/// that one tile holds costs one query, one that tiles cover a query per block, and only the
/// leaves are visited voxel by voxel. Gives exactly the values and flags readSlab() gives.
template <typename GridT>
class BoxReader {
  public:
    using Tree = typename GridT::TreeType;
    using Value = typename GridT::ValueType;
    using Leaf = typename Tree::LeafNodeType;
    explicit BoxReader(const GridT& grid)
        : accessor_(grid.tree()), background_(grid.background()) {}

    /// True when every voxel of `box` has one value and flag (set to them). Leaves are not
    /// looked into: a box that one overlaps is not uniform for this test.
    bool uniform(const openvdb::CoordBBox& box, float& value, bool& active) {
        int depth = accessor_.getValueDepth(box.min());
        if (depth == int(Tree::DEPTH) - 1) return false;  // a leaf's voxel
        if (tileBox(box.min(), depth).isInside(box)) {
            read(box.min(), value, active);
            return true;
        }
        bool first = true;
        for (auto block : blocks(box)) {
            if (accessor_.probeConstLeaf(block)) return false;
            float v;
            bool on;
            read(block, v, on);
            if (!first && (std::memcmp(&v, &value, sizeof(float)) != 0 || on != active))
                return false;
            value = v, active = on, first = false;
        }
        return true;
    }

    /// Writes the voxels of `box` (x fastest, then y, z; the arrays are `stride` voxels wide
    /// and `rows` high) that readSlab() writes; the others keep what they hold (the background,
    /// inactive).
    void fill(const openvdb::CoordBBox& box, float* values, uint8_t* active, size_t stride,
              size_t rows) {
        auto put = [&](const openvdb::Coord& c, const Value& v, bool on) {
            if (!on && v == background_) return;
            size_t i =
                (size_t(c.z() - box.min().z()) * rows + size_t(c.y() - box.min().y())) * stride +
                size_t(c.x() - box.min().x());
            values[i] = float(v), active[i] = uint8_t(on);
        };
        for (auto block : blocks(box)) {
            openvdb::CoordBBox part = openvdb::CoordBBox::createCube(block, Leaf::DIM);
            part.intersect(box);
            const Leaf* leaf = accessor_.probeConstLeaf(block);
            if (leaf) {
                for (auto c = part.begin(); c; ++c)
                    put(*c, leaf->getValue(*c), leaf->isValueOn(*c));
                continue;
            }
            Value v = accessor_.getValue(block);
            bool on = accessor_.isValueOn(block);
            for (auto c = part.begin(); c; ++c) put(*c, v, on);
        }
    }

  private:
    /// The leaf-aligned blocks that overlap `box`, by their first voxel.
    static std::vector<openvdb::Coord> blocks(const openvdb::CoordBBox& box) {
        std::vector<openvdb::Coord> out;
        const int dim = int(Leaf::DIM);
        openvdb::Coord lo = box.min() & ~(dim - 1), hi = box.max() & ~(dim - 1);
        for (int z = lo.z(); z <= hi.z(); z += dim)
            for (int y = lo.y(); y <= hi.y(); y += dim)
                for (int x = lo.x(); x <= hi.x(); x += dim) out.emplace_back(x, y, z);
        return out;
    }

    /// The tile that holds voxel c, found at `depth` (-1: the background outside the root's
    /// table, which comes in root-child-sized cubes too).
    static openvdb::CoordBBox tileBox(const openvdb::Coord& c, int depth) {
        using Root = typename Tree::RootNodeType;
        using Upper = typename Root::ChildNodeType;
        using Lower = typename Upper::ChildNodeType;
        int dim = depth <= 0 ? int(Upper::DIM) : depth == 1 ? int(Lower::DIM) : int(Leaf::DIM);
        return openvdb::CoordBBox::createCube(c & ~(dim - 1), dim);
    }

    /// The value and flag readSlab() gives a voxel outside any leaf.
    void read(const openvdb::Coord& c, float& value, bool& active) {
        Value v = accessor_.getValue(c);
        active = accessor_.isValueOn(c);
        value = float(!active && v == background_ ? background_ : v);
    }

    openvdb::tree::ValueAccessor<const Tree, false> accessor_;
    Value background_;
};

/// Spacing and direction from a linear index-to-world map (OpenVDB multiplies row vectors:
/// index axis i goes to row i of the matrix). Returns false for a frustum or a sheared map,
/// which VolumeDesc cannot express (then only the voxel size is kept).
bool setVdbAxes(const openvdb::math::Transform& transform, VolumeDesc& desc) {
    if (!transform.isLinear()) return false;
    openvdb::Mat4d m = transform.baseMap()->getAffineMap()->getMat4();
    glm::dmat3 axes;
    for (int i = 0; i < 3; ++i) axes[i] = {m(i, 0), m(i, 1), m(i, 2)};
    return setAxes(axes, desc);
}

template <typename GridT>
class VdbSource final : public VolumeSource {
  public:
    VdbSource(const std::string& path, typename GridT::ConstPtr grid)
        : grid_(std::move(grid)), box_(grid_->evalActiveVoxelBoundingBox()) {
        if (box_.empty())
            throw IoError(path, "grid '" + printable(grid_->getName()) + "' has no active voxels");
        // In 64 bits: CoordBBox::dim() overflows int for a box wider than 2^31 - 1.
        const glm::i64vec3 dims = glm::i64vec3(box_.max().x(), box_.max().y(), box_.max().z()) -
                                  glm::i64vec3(box_.min().x(), box_.min().y(), box_.min().z()) +
                                  int64_t(1);
        requireValidDims(path, dims, "active voxel box");
        desc_.dims = glm::ivec3(dims);
        desc_.type = VoxelType::F32;
        desc_.valueMin = 0.0;  // nominal: the bricker measures the real range
        desc_.valueMax = 1.0;
        const openvdb::math::Transform& transform = grid_->transform();
        const bool oriented = setVdbAxes(transform, desc_);
        if (!oriented) {
            openvdb::Vec3d voxelSize = transform.voxelSize();
            desc_.spacing = {voxelSize.x(), voxelSize.y(), voxelSize.z()};
        }
        openvdb::Vec3d firstCentre = transform.indexToWorld(box_.min());
        desc_.origin = cornerFromFirstCentre({firstCentre.x(), firstCentre.y(), firstCentre.z()},
                                             desc_.spacing, desc_.direction);
        std::ostringstream extra;
        extra << "grid '" << grid_->getName() << "' (" << grid_->valueType() << ") index bbox "
              << box_ << ", " << grid_->activeVoxelCount() << " active voxels";
        if (!oriented)
            extra << ", transform not linear or sheared: drawn axis-aligned (only the voxel size "
                     "kept)";
        desc_.source = describeSource("vdb", path, desc_, extra.str());
    }

    VolumeDesc desc() const override { return desc_; }
    bool sparse() const override { return true; }
    double background() const override { return double(grid_->background()); }
    bool levelSet() const override { return grid_->getGridClass() == openvdb::GRID_LEVEL_SET; }

    void readSlab(int z0, int count, float* values, uint8_t* active) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        if (count == 0) return;
        const size_t voxels = size_t(desc_.dims.x) * size_t(desc_.dims.y) * size_t(count);
        std::fill(values, values + voxels, float(grid_->background()));
        if (active) std::fill(active, active + voxels, uint8_t(0));
        openvdb::Coord low = box_.min().offsetBy(0, 0, z0);
        openvdb::Coord high = box_.max();
        high.z() = low.z() + count - 1;
        const openvdb::CoordBBox slab(low, high);
        auto write = [&](const openvdb::Coord& c, const typename GridT::ValueType& value, bool on) {
            size_t index =
                (size_t(c.z() - low.z()) * size_t(desc_.dims.y) + size_t(c.y() - low.y())) *
                    size_t(desc_.dims.x) +
                size_t(c.x() - low.x());
            values[index] = float(value);
            if (active) active[index] = uint8_t(on);
        };
        visitValues(grid_->tree().root(), slab, grid_->background(), write);
    }

    /// Each tile column is covered by one value (found from the tree's tiles, without visiting
    /// voxels) or filled as readSlab() fills it from the nodes that overlap it.
    bool readTiles(int z0, int count, int edge, TileSink& sink) override {
        BR_CHECK(z0 >= 0 && count > 0 && z0 + count <= desc_.dims.z && edge > 0);
        const int tilesX = (desc_.dims.x + edge - 1) / edge,
                  tilesY = (desc_.dims.y + edge - 1) / edge;
        const auto background = grid_->background();
        const size_t voxels = size_t(edge) * size_t(edge) * size_t(count);
        tbb::parallel_for(0, tilesY, [&](int ty) {
            BoxReader<GridT> reader(*grid_);
            std::vector<float> values(voxels);
            std::vector<uint8_t> active(voxels);
            for (int tx = 0; tx < tilesX; ++tx) {
                openvdb::Coord low = box_.min().offsetBy(tx * edge, ty * edge, z0);
                openvdb::Coord high = openvdb::Coord::minComponent(
                    low.offsetBy(edge - 1, edge - 1, count - 1), box_.max());
                const openvdb::CoordBBox tile(low, high);
                float value = 0.0f;
                bool on = false;
                if (reader.uniform(tile, value, on)) {
                    sink.uniform(tx, ty, value, on);
                    continue;
                }
                std::fill(values.begin(), values.end(), float(background));
                std::fill(active.begin(), active.end(), uint8_t(0));
                reader.fill(tile, values.data(), active.data(), size_t(edge), size_t(edge));
                sink.dense(tx, ty, values.data(), active.data());
            }
        });
        return true;
    }

  private:
    typename GridT::ConstPtr grid_;
    openvdb::CoordBBox box_;
    VolumeDesc desc_;
};

bool isSupportedGrid(const openvdb::GridBase& grid) {
    return grid.isType<openvdb::FloatGrid>() || grid.isType<openvdb::DoubleGrid>() ||
           grid.isType<openvdb::Int32Grid>();
}

/// The requested grid's name, or the first float/double/int32 grid's.
std::string chooseGrid(const std::string& path, openvdb::io::File& file, const std::string& grid) {
    std::string names;
    for (auto name = file.beginName(); name != file.endName(); ++name) {
        openvdb::GridBase::Ptr meta = file.readGridMetadata(name.gridName());
        names += (names.empty() ? "" : ", ") + printable(name.gridName()) + " (" +
                 printable(meta->valueType()) + ")";
        if (grid.empty() ? isSupportedGrid(*meta) : name.gridName() == grid) {
            if (!isSupportedGrid(*meta))
                throw IoError(path, "grid '" + printable(grid) + "' has unsupported type " +
                                        printable(meta->valueType()) +
                                        " (supported: float, double, int32)");
            return name.gridName();
        }
    }
    // Every name is escaped and capped; so is the list, which a file can make long.
    names = printable(names, 4 * kQuotedChars);
    if (!grid.empty())
        throw IoError(path, "no grid named '" + printable(grid) + "' (grids: " + names + ")");
    throw IoError(path, "no float, double or int32 grid (grids: " +
                            (names.empty() ? std::string("none") : names) + ")");
}

std::unique_ptr<VolumeSource> makeSource(const std::string& path, openvdb::GridBase::Ptr grid) {
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid))
        return std::make_unique<VdbSource<openvdb::FloatGrid>>(path, f);
    if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(grid))
        return std::make_unique<VdbSource<openvdb::DoubleGrid>>(path, d);
    return std::make_unique<VdbSource<openvdb::Int32Grid>>(
        path, openvdb::gridPtrCast<openvdb::Int32Grid>(grid));
}

}  // namespace

std::unique_ptr<VolumeSource> openVdb(const std::string& path, const std::string& grid) {
    requireFile(path);
    initialiseOpenVdb();
    // OpenVDB trusts every length in the file: bound them by the file first (vdb_check.h).
    const VdbLayout layout = checkVdbFile(path);
    try {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/false);
        std::string name = chooseGrid(path, file, grid);
        checkVdbGrid(path, layout, name);
        openvdb::GridBase::Ptr loaded = file.readGrid(name);
        file.close();
        return makeSource(path, loaded);
    } catch (const openvdb::Exception& e) {
        throw IoError(path, std::string("cannot read OpenVDB file: ") + e.what());
    }
}

}  // namespace brickray::readers
