// AtomicFile: the target is always the complete new file or the previous one, errors name the
// target, and no temporary outlives a failure. The real failures come from the kernel: a file
// size limit (RLIMIT_FSIZE) makes write(2) fail with EFBIG part way through.
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <brickray/core/atomic_file.h>
#include <brickray/core/error.h>
#include <brickray/core/image.h>

#include "test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

/// A fresh, empty folder per test under the test output folder.
fs::path freshFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    fs::path folder = fs::path(test::outputDir()) / "atomic_file" / info->name();
    fs::remove_all(folder);
    fs::create_directories(folder);
    return folder;
}

std::string readAll(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

/// Every name in `folder`, sorted: the test's oracle for "no temporary left behind".
std::vector<std::string> namesIn(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder))
        names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

/// Limits the size of files this process writes to `bytes` for its lifetime; write(2) past it
/// fails with EFBIG instead of raising SIGXFSZ.
class FileSizeLimit {
  public:
    explicit FileSizeLimit(rlim_t bytes) {
        ::getrlimit(RLIMIT_FSIZE, &saved_);
        previousHandler_ = ::signal(SIGXFSZ, SIG_IGN);
        rlimit limit = saved_;
        limit.rlim_cur = bytes;
        ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    ~FileSizeLimit() {
        ::setrlimit(RLIMIT_FSIZE, &saved_);
        ::signal(SIGXFSZ, previousHandler_);
    }

  private:
    rlimit saved_{};
    sighandler_t previousHandler_;
};

TEST(AtomicFile, WritesTheFileAndLeavesNothingElse) {
    fs::path folder = freshFolder();
    std::string target = (folder / "out.csv").string();
    writeFileAtomically(target, "a,b\n1,2\n");
    EXPECT_EQ(readAll(target), "a,b\n1,2\n");
    EXPECT_EQ(namesIn(folder), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFile, FailureMidWriteLeavesThePreviousFileAndNamesTheTarget) {
    fs::path folder = freshFolder();
    std::string target = (folder / "stats.json").string();
    writeFileAtomically(target, "previous\n");
    std::string big(1 << 20, 'x');
    try {
        FileSizeLimit limit(64 * 1024);
        writeFileAtomically(target, big);
        FAIL() << "a write past RLIMIT_FSIZE succeeded";
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), target);
        EXPECT_NE(std::string(e.what()).find(target), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("File too large"), std::string::npos) << e.what();
    }
    EXPECT_EQ(readAll(target), "previous\n");
    EXPECT_EQ(namesIn(folder), std::vector<std::string>{"stats.json"});
}

TEST(AtomicFile, ExceptionBeforeCommitRemovesTheTemporary) {
    fs::path folder = freshFolder();
    std::string target = (folder / "preset.json").string();
    writeFileAtomically(target, "old");
    std::string temporary;
    try {
        AtomicFile file(target);
        temporary = file.temporaryPath();
        file.write("half of a new fi");
        EXPECT_TRUE(fs::exists(temporary));
        throw std::runtime_error("the writer failed");
    } catch (const std::runtime_error&) {
    }
    EXPECT_FALSE(temporary.empty());
    EXPECT_FALSE(fs::exists(temporary));
    EXPECT_EQ(readAll(target), "old");
    EXPECT_EQ(namesIn(folder), std::vector<std::string>{"preset.json"});
}

TEST(AtomicFile, TwoWritersOfOneTargetUseTwoTemporaries) {
    fs::path folder = freshFolder();
    std::string target = (folder / "shot.png").string();
    AtomicFile first(target), second(target);
    EXPECT_NE(first.temporaryPath(), second.temporaryPath());
    for (const AtomicFile* file : {&first, &second})  // never taken for an image by *.png
        EXPECT_EQ(file->temporaryPath().rfind(target + ".tmp-", 0), 0u) << file->temporaryPath();
    first.write("first");
    second.write("second");
    second.commit();
    first.commit();
    EXPECT_EQ(readAll(target), "first");  // the last rename wins, whole
    EXPECT_EQ(namesIn(folder), std::vector<std::string>{"shot.png"});
}

TEST(AtomicFile, NoReplaceKeepsATargetThatAppeared) {
    fs::path folder = freshFolder();
    std::string target = (folder / "volume.brk").string();
    AtomicFile file(target, {.replace = false});
    file.write("new");
    writeFileAtomically(target, "appeared meanwhile");
    try {
        file.commit();
        FAIL() << "RENAME_NOREPLACE replaced a file";
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), target);
        EXPECT_NE(std::string(e.what()).find("appeared"), std::string::npos) << e.what();
    }
    EXPECT_EQ(readAll(target), "appeared meanwhile");
}

TEST(AtomicFile, AReplacedFileKeepsItsMode) {
    fs::path folder = freshFolder();
    std::string target = (folder / "tf.json").string();
    writeFileAtomically(target, "1");
    ::chmod(target.c_str(), 0640);
    writeFileAtomically(target, "2");
    struct stat st;
    ASSERT_EQ(::stat(target.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0640u);
    EXPECT_EQ(readAll(target), "2");
}

TEST(AtomicFile, BadTargetsAreErrorsThatNameThem) {
    fs::path folder = freshFolder();
    for (std::string target : {(folder / "missing" / "out.png").string(), folder.string()}) {
        try {
            writeFileAtomically(target, "x");
            ADD_FAILURE() << "wrote " << target;
        } catch (const IoError& e) {
            EXPECT_EQ(e.path(), target);
        }
    }
    EXPECT_TRUE(namesIn(folder).empty());
}

TEST(AtomicFile, AnImageThatFailsMidWriteLeavesThePreviousImage) {
    fs::path folder = freshFolder();
    std::string target = (folder / "frame.exr").string();
    Image image(256, 256);
    for (size_t i = 0; i < image.pixels.size(); ++i)
        image.pixels[i] = glm::vec4(float(i % 7) / 7.0f, float(i % 13) / 13.0f, 0.5f, 1.0f);
    writeImage(Image(4, 4), target);
    std::string previous = readAll(target);
    try {
        FileSizeLimit limit(4096);  // the 256x256 half-float EXR is far larger
        writeImage(image, target);
        FAIL() << "an image write past RLIMIT_FSIZE succeeded";
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), target);
    }
    EXPECT_EQ(readAll(target), previous);
    EXPECT_EQ(namesIn(folder), std::vector<std::string>{"frame.exr"});
}

}  // namespace
}  // namespace brickray
