// Levels of detail that keep the image (issue 12), on the kind of data that broke them: an
// OpenVDB level set made here (a dodecahedron, off-centre, non-cubic bounds, a negative index
// origin) bricked into a file, then drawn through levels 0-3.
//  - coarse levels keep the surface in place (silhouette and depth against level 0);
//  - every skipping method is bit-identical to method none at every level, in iso and DVR,
//    under a transfer function that makes the background visible, and at an iso value equal
//    to the background;
//  - Empty bricks stand for the background: the GPU agrees with the CPU reference of the file;
//  - a pool the single-texture limit cannot hold is clamped, says so, and draws the same image.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

#include <unistd.h>

#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/error.h>
#include <brickray/raycast/reference_renderer.h>
#include <brickray/raycast/streaming_render.h>
#include <brickray/residency/residency_manager.h>

#include "test_scene.h"
#include "test_util.h"
#include "vdb_test_grids.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

/// Bricks `source` into `path` (B = 16; LOD filter chosen from the field unless given).
void brickInto(const std::string& source, const std::string& path,
               std::optional<brk::LodFilter> filter) {
    std::unique_ptr<VolumeSource> volume = openVolumeSource(source);
    BrickingOptions o;
    o.brickSize = 16;
    o.lodFilter = filter;
    o.codec = brk::Codec::Lz4;
    o.syncToDisk = false;
    o.overwrite = true;
    // Suites run as parallel processes that may build the same file: each writes its own
    // temporary, and the rename is atomic.
    std::string tmp = path + ".building." + std::to_string(::getpid());
    brickVolumeToFile(*volume, tmp, o);
    fs::rename(tmp, path);
}

/// The folder of this suite's files; the format version in its name, so that a file cached by
/// a build of another version is not reused.
std::string lodDir() {
    std::string dir = test::outputDir() + "/lod-v" + std::to_string(brk::kVersion);
    fs::create_directories(dir);
    return dir;
}

/// A narrow-band level set of a dodecahedron written as .vdb, once per build folder.
std::string levelSetVdb() {
    std::string vdb = lodDir() + "/dodecahedron.vdb";
    if (fs::exists(vdb)) return vdb;
    // Suites run as parallel processes that may write it at once: each writes its own
    // temporary, and the rename is atomic.
    std::string tmp = vdb + "." + std::to_string(::getpid());
    test::writePlatonicLevelSet(tmp, "dodecahedron", 12, 56.0f, {9.3f, -31.1f, 4.7f}, 1.0f, 3.0f);
    fs::rename(tmp, vdb);
    return vdb;
}

/// That level set bricked (the LOD filter chosen from the field unless given), once.
std::string levelSetFile(std::optional<brk::LodFilter> filter = std::nullopt) {
    std::string brk = lodDir() + "/dodecahedron" +
                      (filter ? "_" + std::string(brk::lodFilterName(*filter)) : "") + ".brk";
    if (!fs::exists(brk)) brickInto(levelSetVdb(), brk, filter);
    return brk;
}

/// BrkFile::regionGrid(level, size), built from the stored Data-brick regions, against the grid
/// brute-forced from every brick at the stored R and then coarsened: bit for bit, at every
/// level and every size from R to four times the brick size (regions coarser than a brick).
void expectRegionGridsEqualCoarsenedBricks(const std::string& path) {
    SCOPED_TRACE(path);
    BrkFile file(path);
    const int R = file.metadata().regionSize, B = file.metadata().brickSize;
    for (int k = 0; k < file.levelCount(); ++k) {
        const RegionGrid fine = computeRegionMinMax(file.readBrickedVolume(k), R);
        for (int size = R; size <= 4 * B; size *= 2) {
            RegionGrid expected = coarsenRegionGrid(fine, size), actual = file.regionGrid(k, size);
            ASSERT_EQ(actual.regionSize, size);
            ASSERT_EQ(actual.dims, expected.dims) << "level " << k << " size " << size;
            ASSERT_EQ(std::memcmp(actual.minMax.data(), expected.minMax.data(),
                                  expected.minMax.size() * sizeof(glm::vec2)),
                      0)
                << "level " << k << " size " << size;
        }
    }
}

/// `source` bricked at brick size B and region size R into the LOD test folder.
std::string brickedWithRegions(const std::string& source, const std::string& name, int B, int R) {
    std::string path = lodDir() + "/" + name + ".brk";
    std::unique_ptr<VolumeSource> volume = openVolumeSource(source);
    BrickingOptions o;
    o.brickSize = B, o.regionSize = R;
    o.codec = brk::Codec::Lz4;
    o.syncToDisk = false;
    o.overwrite = true;
    brickVolumeToFile(*volume, path, o);
    return path;
}

TEST(RegionGrids, BuiltFromDataBricksEqualTheCoarsenedBruteForce) {
    // Dims that B does not divide (partial edge bricks, regions past the box), several levels,
    // every brick kind, a level set whose Empty bricks stand for the background.
    for (const std::string& path :
         {brickedWithRegions("gen:sphere:40", "regions_sphere", 16, 2),
          brickedWithRegions("gen:shell:45x37x29", "regions_shell", 8, 1),
          brickedWithRegions("gen:vessels:70x33x50", "regions_vessels", 16, 4),
          brickedWithRegions(levelSetVdb(), "regions_levelset", 16, 2), levelSetFile()}) {
        BrkFile file(path);
        const BrkLevelInfo& l0 = file.metadata().levels[0];
        EXPECT_GT(l0.dataBricks, 0u);
        EXPECT_GT(l0.constantBricks + l0.emptyBricks, 0u);
        EXPECT_GT(file.levelCount(), 1);
        expectRegionGridsEqualCoarsenedBricks(path);
    }
}

RenderSettings isoSettings(Interpolation interp) {
    RenderSettings s;
    s.width = s.height = 96;
    s.interpolation = interp;
    s.stepVoxels = 0.5;
    s.mode = RenderMode::Iso;
    s.isoValue = 0.0;
    s.transferFunction = TransferFunction::parse("default");
    return s;
}

/// Faint everywhere the level set is outside (towards +background): the background is visible.
RenderSettings backgroundDvr(Interpolation interp) {
    RenderSettings s = isoSettings(interp);
    s.mode = RenderMode::Dvr;
    s.transferFunction = TransferFunction::parse("points:0,0;0.55,0;1,0.03");
    return s;
}

class LevelSetLod : public test::GlTest {
  protected:
    void SetUp() override {
        test::GlTest::SetUp();
        raycaster_ = std::make_unique<GpuRaycaster>();
        useFile(levelSetFile());
    }
    void useFile(const std::string& path) {
        all_.reset();
        maps_.reset();
        file_ = std::make_unique<BrkFile>(path);
        camera_ = Camera::orbit(file_->desc(0), 30, 20, 2.2);
    }
    GpuSkipMaps& maps() {
        if (!maps_) maps_ = test::levelZeroSkipMaps(*file_);
        return *maps_;
    }
    /// Every sample drawn from level k (a level shift of k over every level resident).
    Image atLevel(int k, const RenderSettings& s, std::vector<float>* depth = nullptr,
                  RenderStats* stats = nullptr) {
        if (!all_)
            all_ = std::make_unique<GpuBrickedVolume>(
                uploadAllLevels(*file_, {usesHardwareFilter(s.interpolation), 0}, 1e-6));
        all_->lod.levelShift = k;
        all_->feedback->resetCounters();
        return raycaster_->render(*all_, &maps(), camera_, s, stats, depth);
    }

    /// Every lossless method against none at levels 0-3, image and depth bit for bit.
    /// Shader-exact interpolation, so that a brick's slot cannot change a bit: any difference
    /// is a skip that left out a sample that counts (coarse levels read beyond level 0's
    /// regions; the maps are read with a margin for them).
    /// CI-sized (test::quick()): levels 0 and 2 only.
    void expectMethodsMatchNone(const RenderSettings& base, const std::string& what) {
        const SkipMethod methods[] = {SkipMethod::Bricks, SkipMethod::Occupancy,
                                      SkipMethod::Chebyshev, SkipMethod::ChebyshevAniso};
        for (int k = 0; k <= 3; k += test::quick() ? 2 : 1) {
            RenderSettings s = base;
            s.method = SkipMethod::None;
            std::vector<float> noneDepth;
            Image none = atLevel(k, s, &noneDepth);
            EXPECT_GT(test::coverage(none), 0.15) << "the view must show something";
            for (SkipMethod method : methods) {
                s.method = method;
                std::vector<float> depth;
                Image img = atLevel(k, s, &depth);
                std::string where = what + " " + std::string(skipMethodName(method)) + " level " +
                                    std::to_string(k) + " mode " + std::to_string(int(s.mode)) +
                                    " iso " + std::to_string(s.isoValue);
                EXPECT_EQ(test::compareImages(img, none).differing, 0u) << where;
                EXPECT_EQ(depth, noneDepth) << where;
            }
        }
    }

    std::unique_ptr<BrkFile> file_;
    std::unique_ptr<GpuRaycaster> raycaster_;
    std::unique_ptr<GpuSkipMaps> maps_;
    std::unique_ptr<GpuBrickedVolume> all_;
    Camera camera_;
};

TEST_F(LevelSetLod, TheFileKnowsItIsALevelSet) {
    const BrkMetadata& m = file_->metadata();
    EXPECT_TRUE(m.levelSet);
    EXPECT_TRUE(m.sparse);
    EXPECT_EQ(m.lodFilter, brk::LodFilter::Mean);  // chosen from the grid class
    EXPECT_FLOAT_EQ(float(m.background), 3.0f);    // half width 3 voxels of size 1
    ASSERT_GE(file_->levelCount(), 4);
    EXPECT_NE(m.desc.dims.x, m.desc.dims.y);  // non-cubic bounds
    EXPECT_LT(m.desc.origin.y, 0.0);          // a negative index origin
    // The interior is the level set's -background, not the background: an inactive interior
    // brick is Empty and holds -3, so the sign inside is right at every level.
    bool interior = false;
    for (size_t i = 0; i < file_->layout(0).brickCount(); ++i) {
        const brk::BrickRecord& r = file_->record(0, i);
        if (BrickKind(r.kind) == BrickKind::Empty && r.constant == -3.0f) interior = true;
    }
    EXPECT_TRUE(interior);
}

TEST_F(LevelSetLod, CoarseLevelsKeepTheSurfaceInPlace) {
    // Silhouette agreement (intersection over union of the hit pixels) and depth against level
    // 0: within half a coarse voxel where both hit, in the median (the mean filter moves a
    // curved surface by O(s^2 / r) and an edge of the solid by up to a coarse voxel).
    RenderSettings s = isoSettings(Interpolation::Linear);
    std::vector<float> depth0;
    Image level0 = atLevel(0, s, &depth0);
    ASSERT_GT(test::coverage(level0), 0.15);
    const double voxel = file_->desc(0).spacing.x;
    for (int k = 1; k <= 3; ++k) {
        std::vector<float> depth;
        Image coarse = atLevel(k, s, &depth);
        size_t both = 0, either = 0;
        std::vector<double> errors;
        for (size_t p = 0; p < depth.size(); ++p) {
            bool a = std::isfinite(depth0[p]), b = std::isfinite(depth[p]);
            both += a && b, either += a || b;
            if (a && b) errors.push_back(std::abs(double(depth[p]) - double(depth0[p])));
        }
        double iou = double(both) / double(either);
        std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
        double median = errors[errors.size() / 2] / voxel;
        double halfCoarse = 0.5 * double(1 << k);
        // Level 3's voxels are 8 wide, a ninth of the solid: its edges round off.
        EXPECT_GE(iou, k < 3 ? 0.98 : 0.94) << "level " << k;
        EXPECT_LE(median, halfCoarse) << "level " << k;
        test::ImageDiff d = test::compareImages(coarse, level0);
        EXPECT_GE(d.psnr, k == 1 ? 28.0 : k == 2 ? 22.0 : 19.0) << "level " << k;
        test::writeComparison("lod_iso_level" + std::to_string(k), coarse, level0);
    }
}

TEST_F(LevelSetLod, AnIsosurfaceAtEachLevelIsThatLevelAlone) {
    // Refinement, gradient and lattice at level k: drawn through the LOD path (a level shift of
    // k), the isosurface must be level k's own volume rendered on the same world lattice (step
    // scaled by 2^-k) bit for bit, shading included. A gradient offset of half a level-0 voxel
    // instead of half a level-k voxel shades a different surface normal.
    RenderSettings s = isoSettings(Interpolation::Nearest);
    s.method = SkipMethod::None;
    for (int k = 1; k <= 3; ++k) {
        std::vector<float> depth, aloneDepth;
        Image lod = atLevel(k, s, &depth);
        RenderSettings sk = s;
        sk.stepVoxels = s.stepVoxels / double(1 << k);
        GpuBrickedVolume alone = uploadAll(file_->readBrickedVolume(k), {false, 0});
        Image expected = raycaster_->render(alone, nullptr, camera_, sk, nullptr, &aloneDepth);
        EXPECT_EQ(test::compareImages(expected, lod).differing, 0u) << "level " << k;
        EXPECT_EQ(depth, aloneDepth) << "level " << k;
        EXPECT_GT(test::coverage(expected), 0.15) << "level " << k;
    }
}

TEST_F(LevelSetLod, EverySkippingMethodMatchesNoneAtEveryLevel) {
    // Iso at the surface and at the background, DVR under a background-visible function and
    // under a band just inside the surface, for the level set's own (mean) filter and max.
    RenderSettings iso = isoSettings(Interpolation::LinearExact);
    RenderSettings dvr = backgroundDvr(Interpolation::LinearExact);
    RenderSettings isoBackground = iso;
    isoBackground.isoValue = 3.0;  // the background itself
    RenderSettings dvrBand = dvr;
    dvrBand.transferFunction =
        TransferFunction::parse("points:0,0;0.3,0;0.4,0.05;0.5,0.05;0.55,0;1,0");
    std::vector<std::string> paths = {levelSetFile(), levelSetFile(brk::LodFilter::Max)};
    if (test::quick()) paths.pop_back();  // CI-sized: the level set's own filter only
    for (const std::string& path : paths) {
        useFile(path);
        for (const RenderSettings* s : {&iso, &dvr, &isoBackground, &dvrBand})
            expectMethodsMatchNone(*s, path);
    }
}

TEST_F(LevelSetLod, EverySkippingMethodMatchesNoneUnderPreintegration) {
    // Pre-integration composites segments between samples: a skip must leave out only segments
    // whose both ends lie in the dilated empty box of the level they want, and the sample before a
    // landing is re-read at its own level (tests/test_preintegration.cpp has the level-0 cases).
    RenderSettings band = backgroundDvr(Interpolation::LinearExact);
    band.transferFunction =
        TransferFunction::parse("points:0,0;0.3,0;0.4,0.05;0.5,0.05;0.55,0;1,0");
    band.preintegrated = true;
    band.stepVoxels = 1.0;
    expectMethodsMatchNone(band, levelSetFile());
}

/// Thin bright vessels, max-filtered levels.
std::string maxFilteredVessels() {
    std::string path = lodDir() + "/vessels96_max.brk";
    if (!fs::exists(path)) brickInto("gen:vessels:96", path, brk::LodFilter::Max);
    return path;
}

/// DVR and iso (at 128) of the vessels, 128 x 128.
std::pair<RenderSettings, RenderSettings> vesselSettings() {
    RenderSettings dvr = isoSettings(Interpolation::LinearExact);
    dvr.mode = RenderMode::Dvr;
    dvr.width = dvr.height = 128;
    RenderSettings iso = dvr;
    iso.mode = RenderMode::Iso;
    iso.isoValue = 128.0;
    return {dvr, iso};
}

TEST_F(LevelSetLod, ThinFeaturesOfAMaxFilteredLevelAreNotSkipped) {
    // Thin bright vessels through max-filtered levels: a coarse voxel carries a vessel's value
    // up to 2^(k+1) voxels from it, into regions level 0 calls empty; without the margin the
    // distance maps skip those samples (172 of 25,600 pixels differed at LOD bias 2).
    std::string path = maxFilteredVessels();
    useFile(path);
    auto [dvr, iso] = vesselSettings();
    for (const RenderSettings* s : {&dvr, &iso}) expectMethodsMatchNone(*s, path);
}

TEST_F(LevelSetLod, EverySkippingMethodMatchesNoneWithRegionsCoarserThanABrick) {
    // Maps at R = 2B and 4B (a brick is occupied iff the region holding it is), from the file's
    // regions: the level set in iso and DVR, the max-filtered vessels (where the LOD margin
    // counts) in DVR and iso.
    auto [vesselDvr, vesselIso] = vesselSettings();
    struct Case {
        std::string path;
        std::vector<RenderSettings> settings;
    };
    const Case cases[] = {
        {levelSetFile(),
         {isoSettings(Interpolation::LinearExact), backgroundDvr(Interpolation::LinearExact)}},
        {maxFilteredVessels(), {vesselDvr, vesselIso}}};
    for (size_t n = 0; n < std::size(cases); ++n) {
        const Case& c = cases[n];
        useFile(c.path);
        const int B = file_->layout(0).brickSize;
        std::vector<int> sizes = {2 * B, 4 * B};
        if (test::quick()) sizes = {n == 0 ? 4 * B : 2 * B};  // CI-sized: one R per file
        for (int R : sizes) {
            maps_ = std::make_unique<GpuSkipMaps>(ShaderLibrary(), file_->regionGrid(0, R),
                                                  file_->layout(0).gridDims(), B);
            for (RenderSettings s : c.settings) {
                s.regionSize = R;
                s.width = s.height = 64;  // 8 cases of 4 levels: kept small
                expectMethodsMatchNone(s, c.path + " R " + std::to_string(R));
            }
        }
    }
}

TEST_F(LevelSetLod, PerLevelMapsStackEachLevelsOwnMaps) {
    // The stacked textures hold each coarse level's own isotropic and octant maps where the
    // layout says (non-cubic dims, so the axes and the levels' sizes differ).
    const int R = file_->metadata().regionSize;
    maps_ = levelSkipMaps(*file_, R);
    ASSERT_EQ(maps_->levelCount(), file_->levelCount());
    ASSERT_GE(maps_->levelCount(), 4);
    const LevelMapLayout& l = maps_->levelLayout();
    EXPECT_NE(l.levelAxis, l.octantAxis);
    RenderSettings s = isoSettings(Interpolation::LinearExact);
    s.regionSize = R;
    auto boxOf = [](const std::vector<uint8_t>& all, glm::ivec3 dims, glm::ivec3 origin,
                    glm::ivec3 n) {
        std::vector<uint8_t> out;
        for (int z = 0; z < n.z; ++z)
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    glm::ivec3 p = origin + glm::ivec3(x, y, z);
                    out.push_back(
                        all[size_t(p.x) +
                            size_t(dims.x) * (size_t(p.y) + size_t(dims.y) * size_t(p.z))]);
                }
        return out;
    };
    for (SkipMethod method : {SkipMethod::Chebyshev, SkipMethod::ChebyshevAniso}) {
        s.method = method;
        maps_->rebuild(GpuRaycaster::skipRequest(file_->desc(0), s));
        ASSERT_TRUE(maps_->hasLevelMaps(method));
        const bool aniso = method == SkipMethod::ChebyshevAniso;
        const gl::Texture& stack = aniso ? maps_->levelOctants() : maps_->levelDistance();
        std::vector<uint8_t> all = GpuSkipMaps::download(stack);
        size_t nonzero = 0;
        for (int k = 1; k < maps_->levelCount(); ++k) {  // level 0 keeps its own textures
            const GpuSkipMaps& m = maps_->level(k);
            ASSERT_EQ(m.regionDims(), l.regions[size_t(k - 1)]);
            glm::ivec3 origin(0);
            origin[l.levelAxis] = l.levelOrigin[size_t(k - 1)];
            for (int o = 0; o < (aniso ? 8 : 1); ++o) {
                glm::ivec3 at = origin;
                at[l.octantAxis] += o * m.regionDims()[l.octantAxis];
                std::vector<uint8_t> own =
                    GpuSkipMaps::download(aniso ? m.octantDistance(o) : m.distance());
                for (uint8_t v : own) nonzero += v != 0;
                EXPECT_EQ(boxOf(all, stack.size(), at, m.regionDims()), own)
                    << skipMethodName(method) << " level " << k << " octant " << o;
            }
        }
        EXPECT_GT(nonzero, 0u);
        EXPECT_EQ(maps_->bytes(), GpuSkipMaps::bytesFor(
                                      levelRegionDims(*file_, R),
                                      [&] {
                                          std::vector<glm::ivec3> g;
                                          for (int k = 0; k < file_->levelCount(); ++k)
                                              g.push_back(file_->layout(k).gridDims());
                                          return g;
                                      }(),
                                      method) +
                                      (aniso ? l.bytes(SkipMethod::Chebyshev) : 0))
            << "the isotropic stack stays allocated after the octant rebuild";
    }
}

TEST_F(LevelSetLod, EverySkippingMethodMatchesNoneThroughPerLevelMaps) {
    // Maps of every level: a sample reads the map of the level it wants, with no margin. As
    // lossless as level 0's maps with the margin: the level set in iso and DVR under a
    // background-visible function (and pre-integrated), and the max-filtered vessels, where the
    // margin counted;
    // level 0 at the file's region size and at 2B, the coarse levels at the file's.
    auto [vesselDvr, vesselIso] = vesselSettings();
    RenderSettings dvrBand = backgroundDvr(Interpolation::LinearExact);
    dvrBand.transferFunction =
        TransferFunction::parse("points:0,0;0.3,0;0.4,0.05;0.5,0.05;0.55,0;1,0");
    struct Case {
        std::string path;
        std::vector<RenderSettings> settings;
    };
    RenderSettings preintegrated = dvrBand;  // segments between samples (test_preintegration)
    preintegrated.preintegrated = true;
    preintegrated.stepVoxels = 1.0;
    const Case cases[] = {{levelSetFile(),
                           {isoSettings(Interpolation::LinearExact),
                            backgroundDvr(Interpolation::LinearExact), dvrBand, preintegrated}},
                          {maxFilteredVessels(), {vesselDvr, vesselIso}}};
    for (size_t n = 0; n < std::size(cases); ++n) {
        const Case& c = cases[n];
        useFile(c.path);
        const int B = file_->layout(0).brickSize, stored = file_->metadata().regionSize;
        std::vector<int> sizes = {stored, 2 * B};
        if (test::quick()) sizes = {n == 0 ? stored : 2 * B};  // CI-sized: one R per file
        for (int R : sizes) {
            maps_ = levelSkipMaps(*file_, R, stored);  // coarse maps at the file's R
            for (RenderSettings s : c.settings) {
                s.regionSize = R;
                s.width = s.height = 64;
                expectMethodsMatchNone(s, c.path + " level maps R " + std::to_string(R));
                s.method = SkipMethod::Chebyshev;
                atLevel(1, s);
                EXPECT_TRUE(maps_->hasLevelMaps(SkipMethod::Chebyshev));
            }
        }
    }
}

TEST_F(LevelSetLod, PerLevelMapsLeapFurtherAtCoarseLevels) {
    // Level 0's maps read at level k lose the margin from every distance; with the wanted
    // level's own map as well (no margin) a ray leaps as far as the further of the two: the
    // same image from no more samples at any level, and fewer at level 1. Coarse maps at the
    // file's R, under level-0 maps at R and at 2B (where level 0's maps allow no leap at all at
    // levels 1-2: the margin eats the distance).
    RenderSettings s = isoSettings(Interpolation::LinearExact);
    const int B = file_->layout(0).brickSize, C = file_->metadata().regionSize;
    for (SkipMethod method : {SkipMethod::Chebyshev, SkipMethod::ChebyshevAniso}) {
        for (int R : {C, 2 * B}) {
            s.method = method;
            s.regionSize = R;
            for (int k = 1; k <= 3; ++k) {
                std::string where = std::string(skipMethodName(method)) + " R " +
                                    std::to_string(R) + " level " + std::to_string(k);
                maps_ = std::make_unique<GpuSkipMaps>(ShaderLibrary(), file_->regionGrid(0, R),
                                                      file_->layout(0).gridDims(), B);
                RenderStats level0, levels;
                Image a = atLevel(k, s, nullptr, &level0);
                maps_ = levelSkipMaps(*file_, R, C);
                Image b = atLevel(k, s, nullptr, &levels);
                EXPECT_EQ(test::compareImages(a, b).differing, 0u) << where;
                EXPECT_LE(levels.samples, level0.samples) << where;
                if (k == 1) {
                    EXPECT_LT(double(levels.samples), 0.9 * double(level0.samples))
                        << where << ": " << levels.samples << " samples against " << level0.samples;
                }
            }
        }
    }
}

TEST_F(LevelSetLod, EmptyBricksDrawTheBackgroundAsTheReferenceDoes) {
    // A function that makes the outside visible: Empty bricks (never stored) stand for the
    // background, so the GPU must agree with the CPU reference reading the same file.
    // The iso value equal to the background is exact only with nearest sampling: a filtered
    // blend of equal values may round below them, on the GPU and in the double oracle alike.
    BrkLevelVoxels voxels(*file_, 0);
    for (RenderSettings s :
         {backgroundDvr(Interpolation::Linear), isoSettings(Interpolation::Nearest)}) {
        if (s.mode == RenderMode::Iso) s.isoValue = 3.0;  // a crossing into the background
        Image ref = renderReference(voxels, camera_, s);
        for (SkipMethod method :
             {SkipMethod::None, SkipMethod::Chebyshev, SkipMethod::ChebyshevAniso}) {
            s.method = method;
            Image gpu = atLevel(0, s);
            test::ImageDiff d = test::compareImages(gpu, ref);
            EXPECT_GE(d.psnr, 40.0) << skipMethodName(method) << " mode " << int(s.mode);
            EXPECT_LE(d.fractionOver, 0.01) << skipMethodName(method);
            EXPECT_NEAR(test::coverage(gpu), test::coverage(ref), 0.01) << skipMethodName(method);
        }
        EXPECT_GT(test::coverage(ref), 0.3) << "mode " << int(s.mode);
    }
}

/// Sets an environment variable for one scope.
class ScopedEnv {
  public:
    ScopedEnv(const char* name, const char* value) : name_(name) { setenv(name, value, 1); }
    ~ScopedEnv() { unsetenv(name_); }

  private:
    const char* name_;
};

TEST_F(LevelSetLod, APoolOverTheTextureLimitIsClampedAndDrawsTheSameImage) {
    RenderSettings s = isoSettings(Interpolation::Nearest);
    s.method = SkipMethod::Chebyshev;
    auto stream = [&](uint64_t budget, std::string* note, uint64_t* poolBytes) {
        ResidencyOptions o;
        o.gpuBudget = budget;
        o.otherGpuBytes = maps().bytes() + GpuRaycaster::frameBytes(s);
        o.linearFilter = false;
        o.lodBias = 1e-6;  // level 0 everywhere: the whole view's bricks
        ResidencyManager m(*file_, std::make_shared<BrkFileReader>(*file_), o);
        *note = m.poolNote();
        *poolBytes = m.volume().pool->bytes();
        StreamedFrame f = renderStreaming(m, *raycaster_, &maps(), camera_, s, 40);
        EXPECT_TRUE(f.final);
        return f.image;
    };
    std::string note;
    uint64_t poolBytes = 0;
    Image fits = stream(64ull << 20, &note, &poolBytes);
    EXPECT_TRUE(note.empty()) << note;
    // A limit that holds every Data brick with room to spare, far below what 64 MiB gives.
    uint64_t data = 0;
    for (const BrkLevelInfo& l : file_->metadata().levels) data += l.dataBricks;
    double limitMiB =
        1.5 *
        double(data * BrickPool::slotBytes(file_->layout(0).storedEdge(), file_->desc(0).type)) /
        double(1 << 20);
    ASSERT_LT(limitMiB, 32.0);
    Image clamped;
    {
        ScopedEnv limit("BRICKRAY_MAX_TEXTURE_MIB", std::to_string(limitMiB).c_str());
        clamped = stream(64ull << 20, &note, &poolBytes);
        EXPECT_LE(poolBytes, uint64_t(limitMiB * double(1 << 20)));
        EXPECT_NE(note.find("one texture holds"), std::string::npos) << note;
        // A texture over the limit is refused with a clear error, never allocated silently.
        int slices = int(std::ceil(limitMiB)) + 1;  // 1 MiB each
        EXPECT_THROW(gl::Texture({1024, 1024, slices}, gl::Format::R8, false), GlError);
    }
    EXPECT_EQ(test::compareImages(clamped, fits).differing, 0u);
    EXPECT_GT(test::coverage(fits), 0.15);
}

}  // namespace
}  // namespace brickray
