// Known volumes and file encoders for the reader tests.
#include "reader_test_files.h"

#include <unistd.h>

#include <cmath>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <zlib.h>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>

namespace brickray::test {
namespace {

template <typename T>
void appendValue(std::string& out, T value, bool bigEndian) {
    auto raw = std::bit_cast<std::array<char, sizeof(T)>>(value);
    if (bigEndian != (std::endian::native == std::endian::big))
        std::reverse(raw.begin(), raw.end());
    out.append(raw.data(), raw.size());
}

/// A NIfTI header under construction, written field by field at the format's offsets.
class HeaderWriter {
  public:
    HeaderWriter(size_t bytes, bool bigEndian) : bytes_(bytes, '\0'), bigEndian_(bigEndian) {}
    template <typename T>
    void put(size_t offset, T value) {
        std::string encoded;
        appendValue(encoded, value, bigEndian_);
        bytes_.replace(offset, encoded.size(), encoded);
    }
    void text(size_t offset, std::string_view s) { bytes_.replace(offset, s.size(), s); }
    const std::string& bytes() const { return bytes_; }

  private:
    std::string bytes_;
    bool bigEndian_;
};

/// Column c of the sform's 3x3 part: the spec's axes, else pixdim on the diagonal.
glm::dvec3 sformAxis(const NiftiSpec& s, int c) {
    if (s.sformAxes) return (*s.sformAxes)[c];
    glm::dvec3 axis(0.0);
    axis[c] = s.pixdim[c];
    return axis;
}

std::string nifti1Header(const NiftiSpec& s) {
    HeaderWriter h(352, s.bigEndian);  // 348 + the 4-byte extension flag
    h.put<int32_t>(0, 348);
    std::array<int16_t, 8> dim = {
        3, int16_t(s.dims.x), int16_t(s.dims.y), int16_t(s.dims.z), 1, 1, 1, 1};
    for (size_t i = 0; i < 8; ++i) h.put<int16_t>(40 + 2 * i, dim[i]);
    h.put<int16_t>(70, int16_t(s.datatype));
    for (int i = 0; i < 3; ++i) h.put<float>(80 + 4 * size_t(i), float(s.pixdim[i]));
    h.put<float>(108, 352.0f);
    h.put<float>(112, s.slope);
    h.put<float>(116, s.intercept);
    h.put<int16_t>(252, int16_t(s.qformCode));
    h.put<int16_t>(254, int16_t(s.sformCode));
    h.put<float>(76, float(s.qfac));
    for (int i = 0; i < 3; ++i) h.put<float>(256 + 4 * size_t(i), float(s.quatern[i]));
    for (int i = 0; i < 3; ++i) h.put<float>(268 + 4 * size_t(i), float(s.qoffset[i]));
    for (size_t row = 0; row < 3; ++row) {
        for (size_t c = 0; c < 3; ++c)
            h.put<float>(280 + 16 * row + 4 * c, float(sformAxis(s, int(c))[int(row)]));
        h.put<float>(280 + 16 * row + 12, float(s.srowTranslation[int(row)]));
    }
    h.text(344, std::string_view("n+1\0", 4));
    return h.bytes();
}

std::string nifti2Header(const NiftiSpec& s) {
    HeaderWriter h(544, s.bigEndian);  // 540 + the 4-byte extension flag
    h.put<int32_t>(0, 540);
    h.text(4, std::string_view("n+2\0\r\n\032\n", 8));
    h.put<int16_t>(12, int16_t(s.datatype));
    std::array<int64_t, 8> dim = {3, s.dims.x, s.dims.y, s.dims.z, 1, 1, 1, 1};
    for (size_t i = 0; i < 8; ++i) h.put<int64_t>(16 + 8 * i, dim[i]);
    for (int i = 0; i < 3; ++i) h.put<double>(112 + 8 * size_t(i), s.pixdim[i]);
    h.put<int64_t>(168, 544);
    h.put<double>(176, s.slope);
    h.put<double>(184, s.intercept);
    h.put<int32_t>(344, s.qformCode);
    h.put<int32_t>(348, s.sformCode);
    h.put<double>(104, s.qfac);
    for (int i = 0; i < 3; ++i) h.put<double>(352 + 8 * size_t(i), s.quatern[i]);
    for (int i = 0; i < 3; ++i) h.put<double>(376 + 8 * size_t(i), s.qoffset[i]);
    for (size_t row = 0; row < 3; ++row) {
        for (size_t c = 0; c < 3; ++c)
            h.put<double>(400 + 32 * row + 8 * c, sformAxis(s, int(c))[int(row)]);
        h.put<double>(400 + 32 * row + 24, s.srowTranslation[int(row)]);
    }
    return h.bytes();
}

/// Slab patterns covering `depth` planes: whole, planes, and uneven 2,3,1 repeating.
std::vector<std::vector<int>> slabPatterns(int depth) {
    std::vector<std::vector<int>> patterns = {{depth}, std::vector<int>(size_t(depth), 1), {}};
    const int uneven[] = {2, 3, 1};
    for (int z = 0, i = 0; z < depth; ++i) {
        int count = std::min(uneven[i % 3], depth - z);
        patterns.back().push_back(count);
        z += count;
    }
    return patterns;
}

}  // namespace

size_t kindSize(StoredKind kind) {
    switch (kind) {
        case StoredKind::U8:
            return 1;
        case StoredKind::U16:
        case StoredKind::I16:
            return 2;
        case StoredKind::F32:
            return 4;
        case StoredKind::F64:
            return 8;
    }
    return 1;
}

const char* kindName(StoredKind kind) {
    const char* names[] = {"u8", "u16", "i16", "f32", "f64"};
    return names[int(kind)];
}

VoxelType deliveredKind(StoredKind kind) {
    const VoxelType types[] = {VoxelType::U8, VoxelType::U16, VoxelType::I16, VoxelType::F32,
                               VoxelType::F32};
    return types[int(kind)];
}

double knownValue(StoredKind kind, int x, int y, int z) {
    int k = x + 3 * y + 7 * z;
    switch (kind) {
        case StoredKind::U8:
            return k % 251;
        case StoredKind::U16:
            return (k * 997) % 65521;
        case StoredKind::I16:
            return (k * 331) % 60000 - 30000;
        case StoredKind::F32:
            return double(float(k) * 0.375f - 40.0f + 1.0f / 3.0f);
        case StoredKind::F64:
            return k * 0.1 - 3.3;
    }
    return 0.0;
}

std::vector<float> knownValues(StoredKind kind, glm::ivec3 dims) {
    std::vector<float> values;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) values.push_back(float(knownValue(kind, x, y, z)));
    return values;
}

std::string knownBytes(StoredKind kind, glm::ivec3 dims, bool bigEndian) {
    std::string out;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                double v = knownValue(kind, x, y, z);
                switch (kind) {
                    case StoredKind::U8:
                        appendValue(out, uint8_t(v), bigEndian);
                        break;
                    case StoredKind::U16:
                        appendValue(out, uint16_t(v), bigEndian);
                        break;
                    case StoredKind::I16:
                        appendValue(out, int16_t(v), bigEndian);
                        break;
                    case StoredKind::F32:
                        appendValue(out, float(v), bigEndian);
                        break;
                    case StoredKind::F64:
                        appendValue(out, v, bigEndian);
                        break;
                }
            }
    return out;
}

std::string testFolder() {
    const char* env = std::getenv("BRICKRAY_TEST_OUT");
    std::filesystem::path root = env && *env ? env : ::testing::TempDir();
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::filesystem::path folder = root / "readers" / info->name();
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder);
    return folder.string();
}

void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    if (!out) ADD_FAILURE() << "cannot write " << path;
}

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

std::string gzipBytes(const std::string& bytes) {
    // deflateInit2 with windowBits 15 + 16 writes a gzip wrapper.
    z_stream stream{};
    deflateInit2(&stream, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
    std::string out(deflateBound(&stream, uLong(bytes.size())) + 64, '\0');
    stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    stream.avail_in = uInt(bytes.size());
    stream.next_out = reinterpret_cast<Bytef*>(out.data());
    stream.avail_out = uInt(out.size());
    EXPECT_EQ(deflate(&stream, Z_FINISH), Z_STREAM_END);
    out.resize(stream.total_out);
    deflateEnd(&stream);
    return out;
}

void writeGzip(const std::string& path, const std::string& bytes) {
    writeFile(path, gzipBytes(bytes));
}

std::string zlibBytes(const std::string& bytes) {
    uLongf size = compressBound(uLong(bytes.size()));
    std::string out(size, '\0');
    EXPECT_EQ(compress(reinterpret_cast<Bytef*>(out.data()), &size,
                       reinterpret_cast<const Bytef*>(bytes.data()), uLong(bytes.size())),
              Z_OK);
    out.resize(size);
    return out;
}

void expectSlabsEqual(VolumeSource& source, const std::vector<float>& expected) {
    const VolumeDesc desc = source.desc();
    const size_t plane = size_t(desc.dims.x) * size_t(desc.dims.y);
    ASSERT_EQ(expected.size(), desc.voxelCount()) << desc.source;
    for (const std::vector<int>& pattern : slabPatterns(desc.dims.z)) {
        std::vector<float> values(expected.size(), -12345.0f);
        int z = 0;
        for (int count : pattern) {
            source.readSlab(z, count, values.data() + size_t(z) * plane, nullptr);
            z += count;
        }
        size_t wrong = 0;
        for (size_t i = 0; i < values.size(); ++i) {
            if (std::memcmp(&values[i], &expected[i], sizeof(float)) == 0) continue;
            if (wrong++ == 0)
                ADD_FAILURE() << desc.source << ": voxel " << i % desc.dims.x << ","
                              << i / desc.dims.x % desc.dims.y << "," << i / plane << " is "
                              << values[i] << ", expected " << expected[i] << " (slabs of "
                              << pattern.front() << "...)";
        }
        EXPECT_EQ(wrong, 0u) << desc.source;
    }
    expectBrickRoundTrip(source, expected);
}

void expectBrickRoundTrip(VolumeSource& source, const std::vector<float>& expected) {
    static int counter = 0;
    std::filesystem::path path = std::filesystem::temp_directory_path() /
                                 ("brickray-roundtrip-" + std::to_string(::getpid()) + "-" +
                                  std::to_string(counter++) + ".brk");
    BrickingOptions options;
    options.brickSize = 8;  // several bricks, and dims that are not multiples of B
    options.regionSize = 4;
    options.overwrite = true;
    options.syncToDisk = false;
    brickVolumeToFile(source, path.string(), options);
    DenseVolume back = BrkFile(path.string()).readDense(0);
    std::filesystem::remove(path);
    ASSERT_EQ(back.values().size(), expected.size()) << source.desc().source;
    size_t wrong = 0;
    for (size_t i = 0; i < expected.size(); ++i) {
        float a = back.values()[i], b = expected[i];
        if (a == b || (std::isnan(a) && std::isnan(b))) continue;
        if (wrong++ == 0)
            ADD_FAILURE() << source.desc().source << ": bricked voxel " << i << " is " << a
                          << ", expected " << b;
    }
    EXPECT_EQ(wrong, 0u) << source.desc().source << " through brick and back";
}

void writeNifti(const std::string& path, const NiftiSpec& spec, const std::string& data) {
    std::string bytes = (spec.version == 1 ? nifti1Header(spec) : nifti2Header(spec)) + data;
    if (path.ends_with(".gz"))
        writeGzip(path, bytes);
    else
        writeFile(path, bytes);
}

int niftiDatatype(StoredKind kind) {
    const int codes[] = {2, 512, 4, 16, 64};
    return codes[int(kind)];
}

}  // namespace brickray::test
