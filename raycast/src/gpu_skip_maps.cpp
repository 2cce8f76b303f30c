#include <brickray/raycast/gpu_skip_maps.h>

#include <algorithm>
#include <chrono>

#include <br_shared.h>
#include <brickray/core/error.h>
#include <brickray/raycast/transfer_function_2d.h>

namespace brickray {
namespace {

/// Workgroups of one invocation per cell (region or brick).
glm::uvec3 groups3(glm::ivec3 n) {
    return glm::uvec3((n + shared::BR_SKIP_CELL_GROUP - 1) / shared::BR_SKIP_CELL_GROUP);
}

}  // namespace

void VolumeBindings::bind() const {
    params.bindUniform(shared::BR_BIND_PARAMS);
    table.bindStorage(shared::BR_BIND_TF);
    atlas.bindSampler(shared::BR_UNIT_ATLAS);
    pageTable.bind();
    constants.bindSampler(shared::BR_UNIT_CONSTANTS);
}

LevelMapLayout LevelMapLayout::of(const std::vector<glm::ivec3>& regions) {
    BR_CHECK(!regions.empty());
    LevelMapLayout l;
    l.regions = regions;
    const glm::ivec3 r0 = regions[0];
    // The octant axis as the finest level's own stack picks it; a coarser level is no larger
    // on any axis.
    for (int a = 1; a < 3; ++a)
        if (r0[a] < r0[l.octantAxis]) l.octantAxis = a;
    auto total = [&](int a) {
        int n = 0;
        for (const glm::ivec3& r : regions) n += r[a];
        return n;
    };
    int a1 = (l.octantAxis + 1) % 3, a2 = (l.octantAxis + 2) % 3;
    l.levelAxis = total(a1) <= total(a2) ? a1 : a2;
    int origin = 0;
    for (const glm::ivec3& r : regions) {
        l.levelOrigin.push_back(origin);
        origin += r[l.levelAxis];
    }
    l.distanceDims = r0;
    l.distanceDims[l.levelAxis] = origin;
    l.octantDims = l.distanceDims;
    l.octantDims[l.octantAxis] *= 8;
    return l;
}

bool LevelMapLayout::fits(SkipMethod method, int maxSize) const {
    glm::ivec3 dims = method == SkipMethod::ChebyshevAniso ? octantDims : distanceDims;
    return !readsLevelMaps(method) || std::max({dims.x, dims.y, dims.z}) <= maxSize;
}

size_t LevelMapLayout::bytes(SkipMethod method) const {
    if (!readsLevelMaps(method)) return 0;
    glm::ivec3 d = method == SkipMethod::ChebyshevAniso ? octantDims : distanceDims;
    return size_t(d.x) * size_t(d.y) * size_t(d.z) * gl::formatSize(gl::Format::R8UI);
}

bool readsLevelMaps(SkipMethod method) {
    return method == SkipMethod::Chebyshev || method == SkipMethod::ChebyshevAniso;
}

GpuSkipMaps::GpuSkipMaps(const ShaderLibrary& shaders, const RegionGrid& regions,
                         glm::ivec3 brickGrid, int brickSize)
    : GpuSkipMaps(std::make_shared<const Programs>(Programs{
                      shaders.compute("skip_occupancy.comp"), shaders.compute("skip_distance.comp"),
                      shaders.compute("skip_brick_occupancy.comp"),
                      shaders.compute("skip_voxel_occupancy.comp", {{"BR_DENSE", "0"}})}),
                  regions, brickGrid, brickSize) {}

GpuSkipMaps::GpuSkipMaps(std::shared_ptr<const Programs> programs, const RegionGrid& regions,
                         glm::ivec3 brickGrid, int brickSize)
    : programs_(std::move(programs)),
      regionSize_(regions.regionSize),
      brickSize_(brickSize),
      regionDims_(regions.dims),
      brickGrid_(brickGrid) {
    if (brickSize % regionSize_ != 0 && regionSize_ % brickSize != 0)
        throw InputError("the region size " + std::to_string(regionSize_) +
                         " must divide the brick size " + std::to_string(brickSize) +
                         " or be a multiple of it");
    minMax_ = gl::Texture(regionDims_, gl::Format::RG32F, false);
    minMax_.upload(glm::ivec3(0), regionDims_, regions.minMax.data());
    occupancy_ = map();
    distance_ = map();
    scratch_[0] = map();
    scratch_[1] = map();
}

GpuSkipMaps::GpuSkipMaps(const ShaderLibrary& shaders, const std::vector<RegionGrid>& levels,
                         const std::vector<glm::ivec3>& brickGrids, int brickSize)
    : GpuSkipMaps(shaders, levels.at(0), brickGrids.at(0), brickSize) {
    BR_CHECK_EQ(levels.size(), brickGrids.size());
    if (levels.size() < 2) return;
    std::vector<glm::ivec3> dims;
    for (size_t k = 1; k < levels.size(); ++k) {
        coarse_.push_back(std::unique_ptr<GpuSkipMaps>(
            new GpuSkipMaps(programs_, levels[k], brickGrids[k], brickSize)));
        dims.push_back(levels[k].dims);
    }
    layout_ = LevelMapLayout::of(dims);
    for (size_t k = 1; k < levels.size(); ++k)
        layout_.regionEdge.push_back(levels[k].regionSize << k);
}

bool GpuSkipMaps::hasLevelMaps(SkipMethod method) const {
    return !coarse_.empty() && readsLevelMaps(method) && stackedFor_ == method;
}

gl::Texture GpuSkipMaps::map() const {
    return gl::Texture(regionDims_, gl::Format::R8UI, false);
}

namespace {
/// Region maps of one 8-bit map each, and what the octant maps add.
constexpr size_t kBaseMaps = 4, kOctantMaps = 2 + 4 + 8 + 8;
}  // namespace

size_t GpuSkipMaps::bytes() const {
    size_t one = occupancy_.bytes();
    size_t total = minMax_.bytes() + brickOccupancy_.bytes() + kBaseMaps * one;
    if (octantsBuilt_) total += kOctantMaps * one;
    for (const auto& c : coarse_) total += c->bytes();
    total += levelDistance_.bytes() + levelOctants_.bytes();
    return total + voxelOccupancy_.bytes();  // the voxel-classified comparison's own map
}

size_t GpuSkipMaps::bytesFor(glm::ivec3 regionDims, glm::ivec3 brickGrid, SkipMethod method) {
    size_t regions = size_t(regionDims.x) * size_t(regionDims.y) * size_t(regionDims.z);
    size_t bricks = size_t(brickGrid.x) * size_t(brickGrid.y) * size_t(brickGrid.z);
    size_t one = regions * gl::formatSize(gl::Format::R8UI);
    size_t maps = kBaseMaps + (method == SkipMethod::ChebyshevAniso ? kOctantMaps : 0) +
                  (method == SkipMethod::VoxelClassified ? 1 : 0);
    // Only the bricks method reads (and so builds) the per-brick map.
    size_t brickMap = method == SkipMethod::Bricks ? bricks * gl::formatSize(gl::Format::R8UI) : 0;
    return regions * gl::formatSize(gl::Format::RG32F) + brickMap + maps * one;
}

size_t GpuSkipMaps::bytesFor(const std::vector<glm::ivec3>& regionDims,
                             const std::vector<glm::ivec3>& brickGrids, SkipMethod method) {
    BR_CHECK(!regionDims.empty() && regionDims.size() == brickGrids.size());
    size_t total = bytesFor(regionDims[0], brickGrids[0], method);
    // The coarse levels hold their region grids and base maps, and are built only for the
    // methods that read them (rebuild()).
    SkipMethod coarse = readsLevelMaps(method) ? method : SkipMethod::None;
    for (size_t k = 1; k < regionDims.size(); ++k)
        total += bytesFor(regionDims[k], brickGrids[k], coarse);
    if (regionDims.size() > 1)
        total += LevelMapLayout::of({regionDims.begin() + 1, regionDims.end()}).bytes(method);
    return total;
}

size_t GpuSkipMaps::maxBytes(glm::ivec3 regionDims, glm::ivec3 brickGrid) {
    // Every map: the octant maps, the voxel-classified one and the per-brick one.
    size_t base = bytesFor(regionDims, brickGrid, SkipMethod::None);
    return base + (bytesFor(regionDims, brickGrid, SkipMethod::ChebyshevAniso) - base) +
           (bytesFor(regionDims, brickGrid, SkipMethod::VoxelClassified) - base) +
           (bytesFor(regionDims, brickGrid, SkipMethod::Bricks) - base);
}

size_t GpuSkipMaps::maxBytes(const std::vector<glm::ivec3>& regionDims,
                             const std::vector<glm::ivec3>& brickGrids) {
    BR_CHECK(!regionDims.empty() && regionDims.size() == brickGrids.size());
    size_t total = 0;
    for (size_t k = 0; k < regionDims.size(); ++k) total += maxBytes(regionDims[k], brickGrids[k]);
    if (regionDims.size() == 1) return total;
    LevelMapLayout l = LevelMapLayout::of({regionDims.begin() + 1, regionDims.end()});
    return total + l.bytes(SkipMethod::Chebyshev) + l.bytes(SkipMethod::ChebyshevAniso);
}

void GpuSkipMaps::buildOccupancy(const SkipMapRequest& request) {
    std::vector<uint32_t> prefix =
        request.tf2d ? alphaSummedArea(request.table) : alphaPrefixSum(request.table);
    gl::Buffer prefixBuffer(prefix.size() * sizeof(uint32_t), prefix.data());
    prefixBuffer.bindStorage(shared::BR_BIND_ALPHA_PREFIX);
    minMax_.bindSampler(shared::BR_UNIT_MINMAX);
    occupancy_.bindImage(shared::BR_IMAGE_MAP_OUT, true);
    int mode = request.iso    ? shared::BR_OCCUPANCY_ISO
               : request.tf2d ? shared::BR_OCCUPANCY_TABLE2D
                              : shared::BR_OCCUPANCY_TABLE;
    programs_->occupancy.setUniform("br_grid", glm::ivec4(regionDims_, mode));
    float w = request.tf2d ? request.gradientBoundScale : request.isoValue;
    programs_->occupancy.setUniform(
        "br_map", glm::vec4(request.scale, request.offset, float(request.table.size()), w));
    programs_->occupancy.dispatch(groups3(regionDims_));
}

void GpuSkipMaps::buildBrickOccupancy() {
    if (!brickOccupancy_) brickOccupancy_ = gl::Texture(brickGrid_, gl::Format::R8UI, false);
    occupancy_.bindImage(shared::BR_IMAGE_MAP_IN, false);
    brickOccupancy_.bindImage(shared::BR_IMAGE_MAP_OUT, true);
    // Regions per brick edge when R <= B, bricks per region edge when R >= B (1 for the other).
    programs_->brick.setUniform("br_grid",
                                glm::ivec4(brickGrid_, std::max(1, brickSize_ / regionSize_)));
    programs_->brick.setUniform("br_rgrid",
                                glm::ivec4(regionDims_, std::max(1, regionSize_ / brickSize_)));
    programs_->brick.dispatch(groups3(brickGrid_));
}

void GpuSkipMaps::distancePass(const gl::Texture& in, const gl::Texture& out, int axis, int dir,
                               bool first) const {
    in.bindImage(shared::BR_IMAGE_MAP_IN, false);
    out.bindImage(shared::BR_IMAGE_MAP_OUT, true);
    programs_->distance.setUniform("br_pass", glm::ivec4(axis, dir, first ? 1 : 0, 0));
    programs_->distance.setUniform("br_dims", glm::ivec4(regionDims_, 0));
    int a0 = axis == 0 ? 1 : 0, a1 = axis == 2 ? 1 : 2;
    unsigned lines = unsigned(regionDims_[a0] * regionDims_[a1]);
    unsigned group = unsigned(shared::BR_SKIP_LINE_GROUP);
    programs_->distance.dispatch({(lines + group - 1) / group, 1, 1});
}

void GpuSkipMaps::buildIsotropic(const gl::Texture& occupancy) {
    distancePass(occupancy, scratch_[0], 0, 0, true);
    distancePass(scratch_[0], scratch_[1], 1, 0, false);
    distancePass(scratch_[1], distance_, 2, 0, false);
}

void GpuSkipMaps::buildOctants() {
    if (!octantsBuilt_) {
        for (auto& t : halfX_) t = map();
        for (auto& t : quarterXY_) t = map();
        for (auto& t : octants_) t = map();
        // Stack along the axis that leaves the most room under the 3D-texture limit.
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (regionDims_[a] < regionDims_[axis]) axis = a;
        if (8 * regionDims_[axis] > gl::max3DTextureSize())
            throw GlError("octant distance maps of " + std::to_string(regionDims_[axis]) +
                          " regions exceed the 3D texture limit; use --method chebyshev");
        octantStride_ = glm::ivec3(0);
        octantStride_[axis] = regionDims_[axis];
        glm::ivec3 stacked = regionDims_;
        stacked[axis] *= 8;
        octantStack_ = gl::Texture(stacked, gl::Format::R8UI, false);
        octantsBuilt_ = true;
    }
    // One-sided passes share prefixes: 2 x-passes, 4 y-passes, 8 z-passes (14, not 24).
    auto dir = [](int octant, int axis) { return ((octant >> axis) & 1) ? -1 : 1; };
    for (int s = 0; s < 2; ++s) distancePass(occupancy_, halfX_[size_t(s)], 0, dir(s, 0), true);
    for (int s = 0; s < 4; ++s)
        distancePass(halfX_[size_t(s & 1)], quarterXY_[size_t(s)], 1, dir(s, 1), false);
    for (int s = 0; s < 8; ++s)
        distancePass(quarterXY_[size_t(s & 3)], octants_[size_t(s)], 2, dir(s, 2), false);
    for (int s = 0; s < 8; ++s)
        gl::copyTexture(octants_[size_t(s)], octantStack_, s * octantStride_);
}

void GpuSkipMaps::stackLevels(SkipMethod method) {
    const bool aniso = method == SkipMethod::ChebyshevAniso;
    gl::Texture& stack = aniso ? levelOctants_ : levelDistance_;
    if (!stack) {
        if (!layout_.fits(method, gl::max3DTextureSize()))
            throw GlError("the skip maps of " + std::to_string(levelCount()) +
                          " levels stacked exceed the 3D texture limit of " +
                          std::to_string(gl::max3DTextureSize()) + "; use coarser regions");
        stack =
            gl::Texture(aniso ? layout_.octantDims : layout_.distanceDims, gl::Format::R8UI, false);
    }
    auto along = [](int axis, int n) {
        glm::ivec3 v(0);
        v[axis] = n;
        return v;
    };
    for (size_t k = 0; k < coarse_.size(); ++k) {
        const GpuSkipMaps& m = *coarse_[k];  // level k + 1
        glm::ivec3 origin = along(layout_.levelAxis, layout_.levelOrigin[k]);
        if (!aniso) {
            gl::copyTexture(m.distance_, stack, origin);
            continue;
        }
        int stride = layout_.regions[k][layout_.octantAxis];
        for (int s = 0; s < 8; ++s)
            gl::copyTexture(m.octants_[size_t(s)], stack,
                            origin + along(layout_.octantAxis, s * stride));
    }
    stackedFor_ = method;
}

double GpuSkipMaps::ensure(const SkipMapRequest& request, const VolumeBindings* volume) {
    if (built_ && request == last_) return 0.0;
    return rebuild(request, volume);
}

double GpuSkipMaps::rebuild(const SkipMapRequest& request, const VolumeBindings* volume) {
    // Voxel classification reads every voxel through the page table.
    BR_CHECK(volume != nullptr || request.method != SkipMethod::VoxelClassified);
    auto start = std::chrono::steady_clock::now();
    last_ = request;
    built_ = true;
    buildOccupancy(request);  // also for method none: the empty-sample statistic reads it
    if (request.method == SkipMethod::Bricks) buildBrickOccupancy();
    if (request.method == SkipMethod::Chebyshev) buildIsotropic(occupancy_);
    if (request.method == SkipMethod::ChebyshevAniso) buildOctants();
    if (request.method == SkipMethod::VoxelClassified) {
        if (!voxelOccupancy_) voxelOccupancy_ = map();
        volume->bind();
        voxelOccupancy_.bindImage(shared::BR_IMAGE_MAP_OUT, true);
        programs_->voxel.setUniform("br_rgrid", glm::ivec4(regionDims_, regionSize_));
        programs_->voxel.dispatch(groups3(regionDims_));
        buildIsotropic(voxelOccupancy_);
    }
    // Every level's maps for the methods that read them per level (a 2D function's gradient
    // bound is a level-0 voxel's, so 2D skips at level 0 only).
    stackedFor_ = SkipMethod::None;
    if (!coarse_.empty() && readsLevelMaps(request.method) && !request.tf2d) {
        for (auto& c : coarse_) c->rebuild(request);
        stackLevels(request.method);
    }
    gl::finish();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

std::vector<uint8_t> GpuSkipMaps::download(const gl::Texture& map) {
    std::vector<uint8_t> out(map.bytes());
    map.download(out.data(), out.size());
    return out;
}

}  // namespace brickray
