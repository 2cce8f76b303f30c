/// @file gpu_skip_maps.h
/// The GPU skip-map builder: region min/max uploaded once per volume; occupancy, brick
/// occupancy and Chebyshev distance maps rebuilt on every transfer-function change by compute
/// shaders (one invocation per region or scanline, no barriers).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <brickray/bricking/region_minmax.h>
#include <brickray/core/gl.h>
#include <brickray/core/shader.h>
#include <brickray/raycast/skip_maps.h>
#include <brickray/residency/page_table.h>

namespace brickray {

/// What a rebuild classifies against.
struct SkipMapRequest {
    bool operator==(const SkipMapRequest&) const = default;
    SkipMethod method = SkipMethod::Chebyshev;
    bool iso = false;       ///< isosurface occupancy (min <= isoValue <= max) instead of the table
    float isoValue = 0.0f;  ///< data units
    /// Transfer-function table as the ray caster uses it (alpha corrected for the step), and the
    /// map from data values to its coordinate: c = v * scale + offset.
    std::vector<glm::vec4> table;
    float scale = 1.0f, offset = 0.0f;
    /// True when `table` is a 2D table (TransferFunction2D::sampleTable, step-corrected).
    bool tf2d = false;
    /// 2D only: gradient coordinate of the bound per data unit of a region's max - min
    /// (occupancyFromMinMax2D()).
    float gradientBoundScale = 0.0f;
};

/// What a pass that reads the volume binds, gathered in one place after Filament's descriptor
/// sets: the pass binds them itself instead of relying on bindings left by the caller. The ray
/// caster builds one per frame; the voxel-classified occupancy pass reads the volume through the
/// page table with the frame's parameters and table, exactly as the ray caster samples it.
struct VolumeBindings {
    const gl::Buffer& params;      ///< BrRenderParams of the frame, uploaded (uniform block)
    const gl::Buffer& table;       ///< the frame's transfer-function table (storage)
    const gl::Texture& atlas;      ///< brick-pool atlas
    const PageTable& pageTable;    ///< page table (directory and block atlas)
    const gl::Texture& constants;  ///< constant brick values
    /// Binds each at its unit of br_shared.h (BR_BIND_PARAMS, BR_BIND_TF, BR_UNIT_ATLAS, ...).
    void bind() const;
};

/// Where each coarse level's maps lie in the stacked level maps (GpuSkipMaps with levels;
/// entry j is level j + 1, level 0 keeps its own textures): levels side by side along
/// `levelAxis`, entry j at origin levelOrigin[j] along it; in the octant stack each level's 8
/// maps follow one another along `octantAxis` (map s of entry j at levelOrigin[j] along
/// levelAxis plus s * regions[j][octantAxis] along octantAxis).
struct LevelMapLayout {
    std::vector<glm::ivec3> regions;  ///< regions per axis of each level
    std::vector<int> levelOrigin;     ///< first index of each level along levelAxis
    std::vector<int> regionEdge;      ///< region edge of each level in level-0 voxels
    int levelAxis = 0, octantAxis = 0;
    glm::ivec3 distanceDims{0}, octantDims{0};  ///< the stacked textures' sizes

    /// The layout for these levels (the finest first), octants along the finest one's smallest
    /// axis and levels along the shorter of the other two.
    static LevelMapLayout of(const std::vector<glm::ivec3>& regions);
    /// Whether the stacked textures `method` needs fit the 3D-texture limit `maxSize`.
    bool fits(SkipMethod method, int maxSize) const;
    /// Bytes of the stacked textures `method` needs (0 for methods that read level 0 only).
    size_t bytes(SkipMethod method) const;
};

/// Whether `method` reads per-level maps under levels of detail (the distance maps; the other
/// methods skip at level 0 only).
bool readsLevelMaps(SkipMethod method);

/// Skip maps of one volume level on the GPU, and optionally of every coarser level too.
class GpuSkipMaps {
  public:
    /// Uploads the region grid; its region size must divide `brickSize` or be a multiple of it
    /// (regions coarser than a brick: a brick is then occupied iff its region is). Throws
    /// InputError otherwise.
    GpuSkipMaps(const ShaderLibrary& shaders, const RegionGrid& regions, glm::ivec3 brickGrid,
                int brickSize);
    /// Maps of every level: levels[k] is level k's region grid (its regionSize in level-k
    /// voxels, a power of two; br_skip.glsl reads level k's regions as regionSize 2^k level-0
    /// voxels), brickGrids[k] its brick grid. Level 0 is as above; under levels of detail the
    /// distance methods then also read the map of the level a sample wants, levels 1..
    /// stacked in one texture per kind, with no margin (br_skip.glsl). Throws GlError when a stack
    /// exceeds the 3D-texture limit.
    GpuSkipMaps(const ShaderLibrary& shaders, const std::vector<RegionGrid>& levels,
                const std::vector<glm::ivec3>& brickGrids, int brickSize);

    /// Rebuilds what `request.method` needs. `volume` is what voxel-classified occupancy reads
    /// (required for that method, unused by the others, which read only the maps). Returns the
    /// rebuild time in ms (finished on the GPU).
    double rebuild(const SkipMapRequest& request, const VolumeBindings* volume = nullptr);
    /// rebuild() unless `request` equals the last one built; returns the time spent (0 if none).
    double ensure(const SkipMapRequest& request, const VolumeBindings* volume = nullptr);

    int regionSize() const { return regionSize_; }
    glm::ivec3 regionDims() const { return regionDims_; }
    const gl::Texture& regionMinMax() const { return minMax_; }
    const gl::Texture& occupancy() const { return occupancy_; }
    /// Per-brick occupancy, built only by a rebuild for SkipMethod::Bricks (empty before).
    const gl::Texture& brickOccupancy() const { return brickOccupancy_; }
    /// Occupancy by the paper's per-voxel test (after a voxel-classified rebuild).
    const gl::Texture& voxelOccupancy() const { return voxelOccupancy_; }
    /// The isotropic map (also the voxel-classified one).
    const gl::Texture& distance() const { return distance_; }
    /// The map of ray octant s (bit 0: x < 0, bit 1: y < 0, bit 2: z < 0).
    const gl::Texture& octantDistance(int s) const { return octants_[size_t(s)]; }
    /// All 8 octant maps in one texture, map s at offset s * octantStride() (a ray reads its
    /// octant's map with one fetch: on llvmpipe a switch over 8 samplers costs all 8).
    const gl::Texture& octantStack() const { return octantStack_; }
    glm::ivec3 octantStride() const { return octantStride_; }
    /// Levels the maps cover (1 unless built for every level).
    int levelCount() const { return 1 + int(coarse_.size()); }
    /// Whether the stacked level maps exist and are built for `method` (then a frame under
    /// levels of detail reads them).
    bool hasLevelMaps(SkipMethod method) const;
    const LevelMapLayout& levelLayout() const { return layout_; }
    /// The isotropic maps of levels 1.., stacked (levelLayout()).
    const gl::Texture& levelDistance() const { return levelDistance_; }
    /// The octant maps of levels 1.., stacked (levelLayout()).
    const gl::Texture& levelOctants() const { return levelOctants_; }
    /// The maps of level k >= 1 (tests).
    const GpuSkipMaps& level(int k) const { return *coarse_[size_t(k - 1)]; }

    /// Bytes of GPU memory the maps hold (8x more when the octant maps are built; the per-brick
    /// map once a bricks rebuild has made it).
    size_t bytes() const;
    /// The most bytes() can reach for these grids (every map built, octant and brick maps
    /// included).
    static size_t maxBytes(glm::ivec3 regionDims, glm::ivec3 brickGrid);
    /// maxBytes() of maps of every level and their stacks (both kinds).
    static size_t maxBytes(const std::vector<glm::ivec3>& regionDims,
                           const std::vector<glm::ivec3>& brickGrids);
    /// What bytes() is once the maps are built for `method` (octant maps for ChebyshevAniso,
    /// the voxel-classified map for VoxelClassified, the per-brick map for Bricks), from the
    /// dims alone: a region size can
    /// be chosen against a budget before any map exists.
    static size_t bytesFor(glm::ivec3 regionDims, glm::ivec3 brickGrid, SkipMethod method);
    /// bytesFor() of maps of every level (the second constructor) and their stacks.
    static size_t bytesFor(const std::vector<glm::ivec3>& regionDims,
                           const std::vector<glm::ivec3>& brickGrids, SkipMethod method);

    /// Reads back an r8ui map (tests).
    static std::vector<uint8_t> download(const gl::Texture& map);

  private:
    void buildOccupancy(const SkipMapRequest& request);
    void buildBrickOccupancy();
    void distancePass(const gl::Texture& in, const gl::Texture& out, int axis, int dir,
                      bool first) const;
    void buildIsotropic(const gl::Texture& occupancy);
    void buildOctants();
    void stackLevels(SkipMethod method);
    gl::Texture map() const;

    /// The builder's programs, compiled once and shared by every level's maps.
    struct Programs {
        gl::ComputeProgram occupancy, distance, brick, voxel;
    };
    GpuSkipMaps(std::shared_ptr<const Programs> programs, const RegionGrid& regions,
                glm::ivec3 brickGrid, int brickSize);

    std::shared_ptr<const Programs> programs_;
    int regionSize_, brickSize_;
    glm::ivec3 regionDims_, brickGrid_;
    gl::Texture minMax_, occupancy_, brickOccupancy_, distance_, scratch_[2], voxelOccupancy_;
    std::array<gl::Texture, 2> halfX_;
    std::array<gl::Texture, 4> quarterXY_;
    std::array<gl::Texture, 8> octants_;
    gl::Texture octantStack_;
    glm::ivec3 octantStride_{0};
    bool octantsBuilt_ = false;
    bool built_ = false;
    SkipMapRequest last_;
    // Levels 1.. and the stacked maps of every level (empty unless built for levels).
    std::vector<std::unique_ptr<GpuSkipMaps>> coarse_;
    LevelMapLayout layout_;
    gl::Texture levelDistance_, levelOctants_;
    SkipMethod stackedFor_ = SkipMethod::None;
};

}  // namespace brickray
