// Test files written by a Python library (h5py, python-zarr) and what each holds as float32, for
// the readers' suites (test_hdf5.cpp, test_zarr.cpp): the script runs once per process into a
// folder of its own, removed at exit where every test passed (a failure leaves it to look at),
// and every voxel a reader delivers is checked against the library's own float32 dump.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <brickray/bricking/volume_source.h>

#include "test_util.h"

namespace brickray::test {

/// The folder `script` wrote (run as `/usr/bin/python3 SCRIPT FOLDER`, once), or "" when
/// `/usr/bin/python3 -c "import MODULES"` fails (the library is not installed).
class PythonWrittenFiles {
  public:
    PythonWrittenFiles(std::string name, std::string modules, const char* script)
        : name_(std::move(name)), modules_(std::move(modules)), script_(script) {}
    ~PythonWrittenFiles() {
        std::error_code error;
        if (!folder_.empty() && ::testing::UnitTest::GetInstance()->Passed())
            std::filesystem::remove_all(folder_, error);
    }
    const std::string& folder() {
        if (written_) return folder_;
        written_ = true;
        const std::string probe = "/usr/bin/python3 -c 'import " + modules_ + "' >/dev/null 2>&1";
        if (std::system(probe.c_str()) != 0) return folder_;
        folder_ = outputDir() + "/" + name_ + "-" + std::to_string(::getpid());
        std::filesystem::create_directories(folder_);
        const std::string path = folder_ + "/write.py";
        std::ofstream(path) << script_;
        const std::string command = "/usr/bin/python3 " + path + " " + folder_;
        if (std::system(command.c_str()) != 0)
            ADD_FAILURE() << name_ << " script failed: " << command;
        return folder_;
    }

  private:
    std::string name_, modules_;
    const char* script_;
    std::string folder_;
    bool written_ = false;
};

/// The float32 values of a file the script wrote (x fastest).
inline std::vector<float> readFloat32(const std::string& path) {
    std::vector<float> values(std::filesystem::file_size(path) / sizeof(float));
    std::ifstream(path, std::ios::binary)
        .read(reinterpret_cast<char*>(values.data()),
              std::streamsize(values.size() * sizeof(float)));
    return values;
}

/// Every voxel of `source`, read in slabs of `slab` planes (the bricker's way), against
/// `truth` (NaN equals NaN); the stored-type read gives what readSlab() then encodeVoxels()
/// gives. `writer` names the library in messages.
inline void expectVoxelsEqual(VolumeSource& source, const std::vector<float>& truth,
                              const std::string& name, const char* writer, int slab) {
    const VolumeDesc desc = source.desc();
    ASSERT_EQ(truth.size(), desc.voxelCount()) << name;
    const size_t plane = size_t(desc.dims.x) * size_t(desc.dims.y);
    size_t wrong = 0;
    for (int z0 = 0; z0 < desc.dims.z; z0 += slab) {
        const int count = std::min(slab, desc.dims.z - z0);
        std::vector<float> values(plane * size_t(count));
        source.readSlab(z0, count, values.data(), nullptr);
        for (size_t i = 0; i < values.size(); ++i) {
            const float want = truth[size_t(z0) * plane + i];
            const bool same = values[i] == want || (std::isnan(values[i]) && std::isnan(want));
            if (!same && wrong++ < 5)
                ADD_FAILURE() << name << " voxel " << size_t(z0) * plane + i << ": read "
                              << values[i] << ", " << writer << " wrote " << want;
        }
        const size_t bytes = voxelTypeSize(desc.type) * values.size();
        std::vector<uint8_t> stored(bytes), encoded(bytes);
        ASSERT_TRUE(source.readStoredSlab(z0, count, stored.data()));
        encodeVoxels(desc.type, values.data(), values.size(), encoded.data());
        EXPECT_EQ(stored, encoded) << name << " planes from " << z0;
    }
    EXPECT_EQ(wrong, 0u) << name;
}

}  // namespace brickray::test
