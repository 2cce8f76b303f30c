// The DICOM reader against pydicom (Debian's python3-pydicom 2.3) and its test files: the
// 5-slice CT series of its dicomdirtests, copied and changed by the script below into a series
// with a gap, one with a duplicate position, a folder of two series, an oblique series, a
// 12-bit one and enhanced multi-frame files (native and RLE, frames stored out of order with a
// per-frame rescale); its compressed single images (RLE, JPEG-LS, JPEG 2000, big endian,
// implicit VR) against the uncompressed one; and its own folders of several series and of a
// gap as they are. Every voxel is checked against pydicom's pixel_array with the modality LUT
// (rescale) applied, sorted along the slice normal by the script's own NumPy.
#include <sys/resource.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "python_written.h"

namespace brickray {
namespace {

constexpr const char* kWriterScript = R"PY(
import copy, glob, json, os, sys
import numpy as np, pydicom
from pydicom.dataset import Dataset, FileDataset, FileMetaDataset
from pydicom.pixel_data_handlers.util import apply_modality_lut
from pydicom.sequence import Sequence
from pydicom.uid import ExplicitVRLittleEndian, RLELossless
out = sys.argv[1]
data = os.path.join(os.path.dirname(pydicom.__file__), "data", "test_files")
open(f"{out}/data_dir.txt", "w").write(data)
ct5 = [pydicom.dcmread(f) for f in sorted(glob.glob(f"{data}/dicomdirtests/98892001/CT5N/*"))]

def normal(d):
    o = np.array([float(v) for v in d.ImageOrientationPatient])
    return np.cross(o[:3], o[3:])

def along(d, n):
    return float(np.dot(np.array([float(v) for v in d.ImagePositionPatient]), n))

def dump(name, datasets):
    n = normal(datasets[0])
    ordered = sorted(datasets, key=lambda d: along(d, n))
    vol = np.stack([apply_modality_lut(d.pixel_array, d).astype(np.float64) for d in ordered])
    vol.astype(np.float32).tofile(f"{out}/{name}.f32")

def save(folder, datasets):
    os.makedirs(f"{out}/{folder}", exist_ok=True)
    for i, d in enumerate(datasets):  # names whose order is not the positions' order
        d.save_as(f"{out}/{folder}/slice{(i * 3) % len(datasets)}_{i}")

def changed(d, **values):
    d = copy.deepcopy(d)
    d.SOPInstanceUID = pydicom.uid.generate_uid()
    for k, v in values.items():
        setattr(d, k, v)
    return d

save("ct5", ct5); dump("ct5", ct5)
save("gap", ct5[:2] + ct5[3:])
save("duplicate", ct5 + [changed(ct5[2])])

# Two series in one folder: the copy has its own UID and other voxels.
other = []
for d in ct5:
    e = changed(d, SeriesInstanceUID="1.2.826.0.1.3680043.8.498.777", SeriesDescription="plus one")
    e.PixelData = (d.pixel_array + 1).astype("<i2").tobytes()
    other.append(e)
save("two", ct5 + other); dump("two_copy", other)

# 12 bits unsigned with intercept -1024: delivered as i16.
twelve = []
for d in ct5:
    e = changed(d, BitsStored=12, HighBit=11, PixelRepresentation=0)
    e.PixelData = np.clip(d.pixel_array.astype(np.int32) + 1024, 0, 4095).astype("<u2").tobytes()
    twelve.append(e)
save("twelve", twelve); dump("twelve", twelve)

# Oblique: every orientation and position turned by R (30 degrees about z, then 20 about x).
a, b = np.radians(30), np.radians(20)
rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
R = rx @ rz
ds_text = lambda v: [f"{x:.10g}" for x in v]
oblique = []
for d in ct5:
    o = np.array([float(v) for v in d.ImageOrientationPatient])
    p = np.array([float(v) for v in d.ImagePositionPatient])
    oblique.append(changed(d, ImageOrientationPatient=ds_text(np.concatenate([R @ o[:3], R @ o[3:]])),
                           ImagePositionPatient=ds_text(R @ p)))
save("oblique", oblique); dump("oblique", oblique)
first = min(oblique, key=lambda d: along(d, normal(oblique[0])))
ps = [float(v) for v in ct5[0].PixelSpacing]
spacing = [ps[1], ps[0], 2.5]
p0 = np.array([float(v) for v in first.ImagePositionPatient])
json.dump({"direction": R.T.tolist(), "spacing": spacing,
           "origin": (p0 - R @ (0.5 * np.array(spacing))).tolist()}, open(f"{out}/oblique.json", "w"))

# Enhanced CT: one file, the five frames stored in the order 2, 0, 4, 1, 3, each with its own
# position and slope (k + 1) in its functional groups; orientation and spacing shared.
def enhanced(path, order, rle):
    base = ct5[0]
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = "1.2.840.10008.5.1.4.1.1.2.1"
    meta.MediaStorageSOPInstanceUID = pydicom.uid.generate_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    f = FileDataset(path, Dataset(), file_meta=meta, preamble=b"\0" * 128)
    f.is_little_endian, f.is_implicit_VR = True, False
    f.SOPClassUID, f.SOPInstanceUID = meta.MediaStorageSOPClassUID, meta.MediaStorageSOPInstanceUID
    for key in ("PatientName", "PatientID", "StudyInstanceUID", "Modality", "FrameOfReferenceUID"):
        if key in base: setattr(f, key, getattr(base, key))
    f.SeriesInstanceUID = pydicom.uid.generate_uid()
    f.Rows, f.Columns, f.NumberOfFrames = base.Rows, base.Columns, len(order)
    f.SamplesPerPixel, f.PhotometricInterpretation = 1, "MONOCHROME2"
    f.BitsAllocated, f.BitsStored, f.HighBit, f.PixelRepresentation = 16, 16, 15, 1
    measures = Dataset(); measures.PixelSpacing = base.PixelSpacing; measures.SliceThickness = "2.5"
    plane = Dataset(); plane.ImageOrientationPatient = base.ImageOrientationPatient
    shared = Dataset(); shared.PixelMeasuresSequence = Sequence([measures])
    shared.PlaneOrientationSequence = Sequence([plane])
    f.SharedFunctionalGroupsSequence = Sequence([shared])
    groups, frames = [], []
    for k in order:
        position = Dataset(); position.ImagePositionPatient = ct5[k].ImagePositionPatient
        rescale = Dataset(); rescale.RescaleSlope = str(k + 1); rescale.RescaleIntercept = "-1024"
        rescale.RescaleType = "HU"
        item = Dataset(); item.PlanePositionSequence = Sequence([position])
        item.PixelValueTransformationSequence = Sequence([rescale])
        groups.append(item); frames.append(ct5[k].pixel_array.astype("<i2"))
    f.PerFrameFunctionalGroupsSequence = Sequence(groups)
    f.PixelData = np.stack(frames).tobytes()
    if rle: f.compress(RLELossless, np.stack(frames))
    f.save_as(path)

os.makedirs(f"{out}/enhanced", exist_ok=True)
enhanced(f"{out}/enhanced/native.dcm", [2, 0, 4, 1, 3], False)
enhanced(f"{out}/enhanced/rle.dcm", [2, 0, 4, 1, 3], True)
n = normal(ct5[0])
order = sorted(range(5), key=lambda k: along(ct5[k], n))
np.stack([ct5[k].pixel_array.astype(np.float64) * (k + 1) - 1024 for k in order]).astype(np.float32).tofile(f"{out}/enhanced.f32")

# Single images: the uncompressed MR and CT, and JPEG 2000 as pydicom (Pillow) decodes it.
for name in ("MR_small", "CT_small", "JPEG2000"):
    d = pydicom.dcmread(f"{data}/{name}.dcm")
    apply_modality_lut(d.pixel_array, d).astype(np.float32).tofile(f"{out}/{name}.f32")

# A compressed image whose Rows and Columns claim 40000 x 40000 (3.2 GB decoded) in a few KB.
d = pydicom.dcmread(f"{data}/MR_small_RLE.dcm")
d.Rows = 40000; d.Columns = 40000
d.save_as(f"{out}/huge_rows.dcm")
)PY";

const std::string& testFiles() {
    static test::PythonWrittenFiles files("dicom", "pydicom, numpy", kWriterScript);
    return files.folder();
}

#define REQUIRE_PYDICOM() \
    if (testFiles().empty()) GTEST_SKIP() << "python3-pydicom is not installed";

std::string path(const std::string& name) {
    return testFiles() + "/" + name;
}

/// pydicom's own test files.
std::string pydicomData() {
    std::ifstream in(path("data_dir.txt"));
    std::string folder;
    std::getline(in, folder);
    return folder;
}

void expectVoxels(VolumeSource& source, const std::string& truth, int slab = 2) {
    test::expectVoxelsEqual(source, test::readFloat32(path(truth + ".f32")), truth, "pydicom",
                            slab);
}

ReaderOptions series(const std::string& id) {
    ReaderOptions options;
    options.series = id;
    return options;
}

/// The message of the IoError `open` throws ("" with a failure where it throws none).
template <typename F>
std::string ioErrorOf(F&& open) {
    try {
        open();
    } catch (const IoError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no IoError";
    return "";
}

void expectMentions(const std::string& message, std::initializer_list<std::string> parts) {
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& part : parts)
        EXPECT_NE(message.find(part), std::string::npos)
            << "'" << message << "' does not mention '" << part << "'";
}

void expectNear(glm::dvec3 got, glm::dvec3 want, double tolerance, const char* what) {
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], want[a], tolerance) << what << " axis " << a;
}

/// The geometry of pydicom's 5-slice CT (CT5N), as a series or as frames.
void expectCt5Geometry(const VolumeDesc& d) {
    EXPECT_EQ(d.dims, glm::ivec3(16, 16, 5));
    // 16-bit signed with intercept -1024 needs 17 bits: f32.
    EXPECT_EQ(d.type, VoxelType::F32);
    expectNear(d.spacing, {0.488281, 0.488281, 2.5}, 1e-9, "spacing");
    // The lowest slice is at (-72.199997, -143, -1.2375); the origin is its first voxel's corner.
    expectNear(d.origin, {-72.199997 - 0.2441405, -143.0 - 0.2441405, -1.2375 - 1.25}, 1e-6,
               "origin");
    EXPECT_TRUE(d.axisAligned());
}

TEST(Dicom, FiveSliceCtSortedAlongTheNormal) {
    REQUIRE_PYDICOM();
    std::unique_ptr<VolumeSource> source = openVolumeSource(path("ct5"));  // by content
    const VolumeDesc d = source->desc();
    expectCt5Geometry(d);
    EXPECT_NE(d.source.find("dicom:"), std::string::npos) << d.source;
    EXPECT_NE(d.source.find("1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6"), std::string::npos);
    expectVoxels(*source, "ct5");
}

TEST(Dicom, TwelveBitsWithAnInterceptAreI16) {
    REQUIRE_PYDICOM();
    std::unique_ptr<VolumeSource> source = openVolumeSource(path("twelve"));
    EXPECT_EQ(source->desc().type, VoxelType::I16);
    EXPECT_EQ(source->desc().valueMin, -1024.0);
    EXPECT_EQ(source->desc().valueMax, 4095.0 - 1024.0);
    expectVoxels(*source, "twelve", 5);
}

TEST(Dicom, ObliqueSeriesKeepsItsDirection) {
    REQUIRE_PYDICOM();
    std::unique_ptr<VolumeSource> source = openVolumeSource(path("oblique"));
    const VolumeDesc d = source->desc();
    const nlohmann::json want = nlohmann::json::parse(std::ifstream(path("oblique.json")));
    EXPECT_FALSE(d.axisAligned());
    for (int c = 0; c < 3; ++c)
        expectNear(d.direction[c],
                   {want["direction"][c][0], want["direction"][c][1], want["direction"][c][2]},
                   1e-7, "direction column");
    expectNear(d.spacing, {want["spacing"][0], want["spacing"][1], want["spacing"][2]}, 1e-6,
               "spacing");
    expectNear(d.origin, {want["origin"][0], want["origin"][1], want["origin"][2]}, 1e-6, "origin");
    expectVoxels(*source, "oblique");
}

TEST(Dicom, EnhancedMultiFrameFramesSortedWithTheirOwnRescale) {
    REQUIRE_PYDICOM();
    for (const char* name : {"native.dcm", "rle.dcm"}) {
        SCOPED_TRACE(name);
        std::unique_ptr<VolumeSource> source = openVolumeSource(path("enhanced/") + name);
        expectCt5Geometry(source->desc());
        EXPECT_NE(source->desc().source.find(std::string("frames of ") + name), std::string::npos);
        expectVoxels(*source, "enhanced", 1);
        expectVoxels(*source, "enhanced", 5);
    }
    // The folder of both files holds two series, one per file.
    EXPECT_EQ(listDicomSeries(path("enhanced")).size(), 2u);
}

TEST(Dicom, CompressedSingleImagesEqualTheUncompressedOne) {
    REQUIRE_PYDICOM();
    for (const char* name :
         {"MR_small.dcm", "MR_small_RLE.dcm", "MR_small_jpeg_ls_lossless.dcm",
          "MR_small_jp2klossless.dcm", "MR_small_bigendian.dcm", "MR_small_implicit.dcm"}) {
        SCOPED_TRACE(name);
        std::unique_ptr<VolumeSource> source = openVolumeSource(pydicomData() + "/" + name);
        EXPECT_EQ(source->desc().dims, glm::ivec3(64, 64, 1));
        EXPECT_EQ(source->desc().type, VoxelType::I16);
        expectVoxels(*source, "MR_small", 1);
    }
    std::unique_ptr<VolumeSource> j2k = openVolumeSource(pydicomData() + "/JPEG2000.dcm");
    EXPECT_EQ(j2k->desc().dims, glm::ivec3(256, 1024, 1));
    expectVoxels(*j2k, "JPEG2000", 1);
    std::unique_ptr<VolumeSource> ct = openVolumeSource(pydicomData() + "/CT_small.dcm");
    EXPECT_EQ(ct->desc().type, VoxelType::F32);
    expectVoxels(*ct, "CT_small", 1);
}

TEST(Dicom, GapAndDuplicateRefusedNamingTheFolder) {
    REQUIRE_PYDICOM();
    expectMentions(ioErrorOf([] { openVolumeSource(path("gap")); }),
                   {path("gap"), "gap of 5 mm", "between 1.2625 and 6.2625", "2.5 mm apart"});
    expectMentions(ioErrorOf([] { openVolumeSource(path("duplicate")); }),
                   {path("duplicate"), "two slices at one position", "3.7625"});
    // pydicom's own CT series with a gap: -99.48, then 103.02 on in steps of 1.25.
    const std::vector<DicomSeries> listed =
        listDicomSeries(pydicomData() + "/dicomdirtests/77654033");
    int gaps = 0;
    for (const DicomSeries& s : listed) {
        if (s.problem.find("gap of 202.5 mm between -99.48 and 103.02") == std::string::npos)
            continue;
        ++gaps;
        EXPECT_EQ(s.slices, 4) << s.id;
    }
    EXPECT_EQ(gaps, 1);
    EXPECT_EQ(listed.size(), 4u);  // three one-image CR series and the CT
}

TEST(Dicom, ColourAndUnplacedFramesRefused) {
    REQUIRE_PYDICOM();
    const std::string rgb = pydicomData() + "/SC_rgb_rle.dcm";
    expectMentions(ioErrorOf([&] { openVolumeSource(rgb); }), {rgb, "3 samples per pixel"});
    // RT dose: 15 frames placed by GridFrameOffsetVector, not by functional groups.
    const std::string dose = pydicomData() + "/rtdose.dcm";
    expectMentions(ioErrorOf([&] { openVolumeSource(dose); }),
                   {dose, "frames without positions of their own"});
}

TEST(Dicom, AnImageThatClaimsFarMoreThanItsFileHoldsIsRefusedBeforeDecoding) {
    // Decoding would allocate the whole frame (3.2 GB for a file of a few KB): refused from the
    // header, in one line, with the process's memory left alone.
    REQUIRE_PYDICOM();
    const std::string huge = path("huge_rows.dcm");
    auto peakBytes = [] {
        rusage usage{};
        getrusage(RUSAGE_SELF, &usage);
        return size_t(usage.ru_maxrss) * 1024;
    };
    const size_t before = peakBytes();
    expectMentions(ioErrorOf([&] { openVolumeSource(huge); }),
                   {huge, "40000 x 40000", "would decode to"});
    EXPECT_LT(peakBytes() - before, size_t(256) << 20);
}

TEST(Dicom, SeveralSeriesNeedSeries) {
    REQUIRE_PYDICOM();
    const std::string ct = "1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6";
    const std::string copy = "1.2.826.0.1.3680043.8.498.777";
    expectMentions(ioErrorOf([] { openVolumeSource(path("two")); }),
                   {path("two"), "2 DICOM series", "--series", ct, copy, "'plus one'", "5 slices"});
    expectMentions(ioErrorOf([] { openVolumeSource(path("two"), series("1.2.3")); }),
                   {"no series 1.2.3", ct, copy});
    std::unique_ptr<VolumeSource> original = openVolumeSource(path("two"), series(ct));
    expectVoxels(*original, "ct5");
    std::unique_ptr<VolumeSource> plusOne = openVolumeSource(path("two"), series(copy));
    expectVoxels(*plusOne, "two_copy");

    const std::vector<DicomSeries> listed = listDicomSeries(path("two"));
    ASSERT_EQ(listed.size(), 2u);
    EXPECT_EQ(listed[0].id, copy);  // natural order of the ids
    EXPECT_EQ(listed[0].description, "plus one");
    EXPECT_EQ(listed[1].id, ct);
    for (const DicomSeries& s : listed) {
        EXPECT_EQ(s.modality, "CT");
        EXPECT_EQ(s.slices, 5);
        EXPECT_EQ(s.dims, glm::ivec3(16, 16, 5));
        expectNear(s.spacing, {0.488281, 0.488281, 2.5}, 1e-9, "listed spacing");
        EXPECT_EQ(s.problem, "");
    }
    EXPECT_THROW(openVolumeSource("gen:vessels:16", series(ct)), InputError);
}

TEST(Dicom, OneUidOfTwoOrientationsIsTwoSeries) {
    REQUIRE_PYDICOM();
    // pydicom's 98892001: CT2N holds one slice sagittal and one coronal under one UID.
    const std::string folder = pydicomData() + "/dicomdirtests/98892001";
    const std::vector<DicomSeries> listed = listDicomSeries(folder);
    ASSERT_EQ(listed.size(), 3u);
    const std::string uid = "1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.2";
    EXPECT_EQ(listed[0].id, uid + "/1");
    EXPECT_EQ(listed[1].id, uid + "/2");
    EXPECT_EQ(listed[2].slices, 5);
    EXPECT_TRUE(isDicomInput(folder));
    EXPECT_FALSE(isDicomInput(path("ct5.f32")));
    std::unique_ptr<VolumeSource> sagittal = openVolumeSource(folder, series(uid + "/1"));
    EXPECT_EQ(sagittal->desc().dims.z, 1);
    // IOP (0,-1,0; 0,0,-1): x runs to the anterior, y to the feet, z along their cross product.
    expectNear(sagittal->desc().direction[0], {0, -1, 0}, 1e-12, "row");
    expectNear(sagittal->desc().direction[1], {0, 0, -1}, 1e-12, "column");
    expectNear(sagittal->desc().direction[2], {1, 0, 0}, 1e-12, "normal");
}

}  // namespace
}  // namespace brickray
