// Oriented volumes through the readers: the direction of NRRD space directions, NIfTI sform
// and qform, a MetaImage TransformMatrix, and an OpenVDB rotation; the box corner moved from
// the first voxel's centre along the turned axes; sheared axes drawn axis-aligned with a note;
// and the direction kept by the .brk file.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>

#include "reader_test_files.h"
#include "test_util.h"
#include "vdb_test_grids.h"

namespace brickray {
namespace {

using namespace test;

constexpr double kPi = 3.14159265358979323846;

void expectNear(const glm::dmat3& a, const glm::dmat3& b, double tolerance) {
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(a[c][r], b[c][r], tolerance) << c << "," << r;
}

void expectNear(glm::dvec3 a, glm::dvec3 b, double tolerance) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tolerance) << i;
}

std::string vec(glm::dvec3 v) {
    char text[128];
    std::snprintf(text, sizeof text, "(%.17g,%.17g,%.17g)", v.x, v.y, v.z);
    return text;
}

// A turn of 30 degrees about z and then 20 about x, and a reflection in x.
const glm::dmat3 kTurn = rotationAbout(0, 20.0) * rotationAbout(2, 30.0);
const glm::dmat3 kMirror = glm::dmat3(-1, 0, 0, 0, 1, 0, 0, 0, 1) * kTurn;
const glm::dvec3 kSpacing(0.5, 1.25, 2.0);
const glm::dvec3 kFirstCentre(10.0, -20.0, 30.0);

TEST(Orientation, NrrdSpaceDirectionsGiveTheDirection) {
    for (const glm::dmat3& r : {kTurn, kMirror}) {
        std::string folder = testFolder();
        std::string header =
            "NRRD0005\ntype: uint8\ndimension: 3\nspace: left-posterior-superior\n"
            "sizes: 19 13 7\nspace directions: " +
            vec(r[0] * kSpacing.x) + " " + vec(r[1] * kSpacing.y) + " " + vec(r[2] * kSpacing.z) +
            "\nspace origin: " + vec(kFirstCentre) + "\nencoding: raw\n\n";
        writeFile(folder + "/turned.nrrd", header + knownBytes(StoredKind::U8, kKnownDims, false));
        auto source = openVolumeSource(folder + "/turned.nrrd");
        VolumeDesc d = source->desc();
        expectNear(d.direction, r, 1e-12);
        expectNear(d.spacing, kSpacing, 1e-12);
        // The corner lies half a voxel back along each turned axis from the first centre.
        expectNear(d.origin, kFirstCentre - r * (0.5 * kSpacing), 1e-12);
        expectNear(d.origin + d.toWorldAxes(0.5 * kSpacing), kFirstCentre, 1e-12);
        expectSlabsEqual(*source, knownValues(StoredKind::U8, kKnownDims));  // voxels untouched
    }
}

TEST(Orientation, NrrdShearedDirectionsAreDrawnAxisAlignedWithANote) {
    std::string folder = testFolder();
    writeFile(folder + "/sheared.nrrd",
              "NRRD0005\ntype: uint8\ndimension: 3\nsizes: 19 13 7\n"
              "space directions: (1,0,0) (0.5,1,0) (0,0,1)\nencoding: raw\n\n" +
                  knownBytes(StoredKind::U8, kKnownDims, false));
    VolumeDesc d = openVolumeSource(folder + "/sheared.nrrd")->desc();
    EXPECT_TRUE(d.axisAligned());
    expectNear(d.spacing, glm::dvec3(1.0, std::sqrt(1.25), 1.0), 1e-12);
    EXPECT_NE(d.source.find("sheared"), std::string::npos) << d.source;
}

TEST(Orientation, NiftiSformGivesTheDirection) {
    for (int version : {1, 2}) {
        std::string folder = testFolder();
        NiftiSpec spec;
        spec.version = version;
        spec.pixdim = kSpacing;
        spec.sformCode = 1;
        spec.sformAxes =
            glm::dmat3(kMirror[0] * kSpacing.x, kMirror[1] * kSpacing.y, kMirror[2] * kSpacing.z);
        spec.srowTranslation = kFirstCentre;
        writeNifti(folder + "/s.nii", spec, knownBytes(StoredKind::U8, kKnownDims, false));
        VolumeDesc d = openVolumeSource(folder + "/s.nii")->desc();
        const double tolerance = version == 1 ? 1e-6 : 1e-12;  // NIfTI-1 holds floats
        expectNear(d.direction, kMirror, tolerance);
        expectNear(d.spacing, kSpacing, tolerance);
        expectNear(d.origin, kFirstCentre - kMirror * (0.5 * kSpacing), 1e-5);
    }
}

TEST(Orientation, NiftiQformQuaternionAndQfac) {
    // 40 degrees about the axis (1, 2, 2)/3: quaternion (cos 20, sin 20 * axis).
    const glm::dvec3 axis = glm::dvec3(1, 2, 2) / 3.0;
    const double half = 20.0 * kPi / 180.0;
    const glm::dvec3 bcd = std::sin(half) * axis;
    // The same rotation by Rodrigues' formula, the oracle.
    const double c = std::cos(2 * half), s = std::sin(2 * half);
    glm::dmat3 k(0, axis.z, -axis.y, -axis.z, 0, axis.x, axis.y, -axis.x, 0);  // columns
    glm::dmat3 expected = glm::dmat3(1.0) + s * k + (1 - c) * (k * k);
    for (double qfac : {1.0, -1.0}) {
        std::string folder = testFolder();
        NiftiSpec spec;
        spec.version = 2;
        spec.pixdim = kSpacing;
        spec.qformCode = 1;
        spec.quatern = bcd;
        spec.qfac = qfac;
        spec.qoffset = kFirstCentre;
        writeNifti(folder + "/q.nii", spec, knownBytes(StoredKind::U8, kKnownDims, false));
        VolumeDesc d = openVolumeSource(folder + "/q.nii")->desc();
        glm::dmat3 r = expected;
        if (qfac < 0) r[2] = -r[2];
        expectNear(d.direction, r, 1e-12);
        expectNear(d.spacing, kSpacing, 1e-12);
        expectNear(d.origin, kFirstCentre - r * (0.5 * kSpacing), 1e-12);
    }
}

TEST(Orientation, MetaImageTransformMatrixGivesTheDirection) {
    std::string folder = testFolder();
    std::string matrix;
    for (int a = 0; a < 3; ++a)
        for (int r = 0; r < 3; ++r) matrix += " " + std::to_string(kTurn[a][r]);
    writeFile(folder + "/t.mha",
              "ObjectType = Image\nNDims = 3\nDimSize = 19 13 7\nElementType = MET_UCHAR\n"
              "TransformMatrix =" +
                  matrix +
                  "\nOffset = 10 -20 30\nElementSpacing = 0.5 1.25 2\n"
                  "ElementDataFile = LOCAL\n" +
                  knownBytes(StoredKind::U8, kKnownDims, false));
    VolumeDesc d = openVolumeSource(folder + "/t.mha")->desc();
    expectNear(d.direction, kTurn, 1e-6);  // std::to_string keeps 6 decimals
    expectNear(d.origin, kFirstCentre - d.direction * (0.5 * kSpacing), 1e-12);

    writeFile(folder + "/bad.mha",
              "ObjectType = Image\nNDims = 3\nDimSize = 19 13 7\nElementType = MET_UCHAR\n"
              "TransformMatrix = 1 0 0 1 1 0 0 0 1\nElementDataFile = LOCAL\n" +
                  knownBytes(StoredKind::U8, kKnownDims, false));
    VolumeDesc bad = openVolumeSource(folder + "/bad.mha")->desc();
    EXPECT_TRUE(bad.axisAligned());
    EXPECT_NE(bad.source.find("not a rotation"), std::string::npos) << bad.source;
}

TEST(Orientation, OpenVdbRotationGivesTheDirection) {
    std::string folder = testFolder();
    std::string path = folder + "/turned.vdb";
    writeTurnedVdbGrid(path, kTurn, kSpacing, kFirstCentre);
    VolumeDesc d = openVolumeSource(path)->desc();
    expectNear(d.direction, kTurn, 1e-12);
    expectNear(d.spacing, kSpacing, 1e-12);
    // The grid's active box starts at index (0,0,0), whose centre is kFirstCentre.
    expectNear(d.origin, kFirstCentre - kTurn * (0.5 * kSpacing), 1e-9);
}

TEST(Orientation, TheBrkFileKeepsTheDirection) {
    std::string folder = testFolder();
    std::string header = "NRRD0005\ntype: uint8\ndimension: 3\nsizes: 19 13 7\nspace directions: " +
                         vec(kMirror[0]) + " " + vec(kMirror[1]) + " " + vec(kMirror[2]) +
                         "\nencoding: raw\n\n";
    writeFile(folder + "/m.nrrd", header + knownBytes(StoredKind::U8, kKnownDims, false));
    auto source = openVolumeSource(folder + "/m.nrrd");
    BrickingOptions o;
    o.brickSize = 8;
    brickVolumeToFile(*source, folder + "/m.brk", o);
    BrkFile file(folder + "/m.brk");
    for (int k = 0; k < file.levelCount(); ++k) {
        EXPECT_EQ(file.desc(k).direction, source->desc().direction) << "level " << k;
        EXPECT_EQ(file.desc(k).origin, source->desc().origin) << "level " << k;
    }
}

}  // namespace
}  // namespace brickray
