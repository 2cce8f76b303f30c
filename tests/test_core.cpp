// core/: the camera model and image output.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <OpenImageIO/imageio.h>

#include <brickray/core/camera.h>
#include <brickray/core/error.h>
#include <brickray/core/image.h>

#include "test_util.h"

namespace brickray {
namespace {

VolumeDesc box(glm::ivec3 dims, glm::dvec3 spacing = glm::dvec3(1.0)) {
    VolumeDesc d;
    d.dims = dims;
    d.spacing = spacing;
    return d;
}

TEST(Camera, OrbitDistanceIsInUnitsOfTheLargestExtent) {
    VolumeDesc d = box({100, 50, 20}, {1.0, 1.0, 2.0});
    Camera c = Camera::orbit(d, 0, 0, 2.0);
    EXPECT_NEAR(glm::length(c.eye - d.center()), 200.0, 1e-9);
    EXPECT_NEAR(c.eye.x, d.center().x + 200.0, 1e-9);  // azimuth 0, elevation 0: on +x
    Camera above = Camera::orbit(d, 0, 90, 1.0);
    EXPECT_NEAR(above.eye.z, d.center().z + 100.0, 1e-9);
    EXPECT_NO_THROW(cameraBasis(above));  // up switches to +y when looking along z
}

TEST(Camera, CentrePixelOfAnOddImageLooksAtTheCentre) {
    VolumeDesc d = box({64, 64, 64});
    Camera c = Camera::orbit(d, 30, 20, 2.0);
    glm::dvec3 dir = c.rayDirection(50, 40, 101, 81);
    glm::dvec3 toCentre = glm::normalize(c.center - c.eye);
    EXPECT_NEAR(glm::length(dir - toCentre), 0.0, 1e-12);
}

TEST(Camera, FieldOfViewSpansTheImage) {
    Camera c;
    c.eye = {0, 0, 10};
    c.center = {0, 0, 0};
    c.up = {0, 1, 0};
    c.fovDegrees = 90;
    // The top edge of the image is at 45 degrees; the centre of the top row is half a pixel in.
    glm::dvec3 top = c.rayDirection(50, 0, 101, 100);
    double angle = std::atan2(top.y, -top.z) * 180.0 / 3.14159265358979323846;
    EXPECT_NEAR(angle, std::atan(0.99) * 180.0 / 3.14159265358979323846, 1e-9);
    EXPECT_GT(top.y, 0.0);  // row 0 is the top
}

TEST(Camera, ParsesKeysInAnyOrder) {
    VolumeDesc d = box({10, 10, 10});
    Camera c = Camera::parse("fov=45,center=1,2,3,eye=4,5,6,up=0,0,1", d);
    EXPECT_EQ(c.eye, glm::dvec3(4, 5, 6));
    EXPECT_EQ(c.center, glm::dvec3(1, 2, 3));
    EXPECT_EQ(c.up, glm::dvec3(0, 0, 1));
    EXPECT_EQ(c.fovDegrees, 45.0);
    Camera o = Camera::parseOrbit("90,0,1.5", d);
    EXPECT_NEAR(o.eye.y, d.center().y + 15.0, 1e-9);
}

TEST(Camera, RejectsBadSpecs) {
    VolumeDesc d = box({10, 10, 10});
    for (const char* spec : {"eye=1,2", "eye=1,2,3,center=1,2,3", "up=0,0,0", "zoom=2", "eye",
                             "fov=200", "eye=a,b,c", "eye=1,2,3,up=0,0,1,center=1,2,8"})
        EXPECT_THROW(Camera::parse(spec, d), InputError) << spec;
    for (const char* spec : {"1,2", "1,2,0", "1,2,-3", "a,b,c", "1,2,3,4"})
        EXPECT_THROW(Camera::parseOrbit(spec, d), InputError) << spec;
}

CameraPath::Keyframe keyframe(double time, glm::dvec3 eye, glm::dvec3 center, glm::dvec3 up,
                              double fov) {
    Camera c;
    c.eye = eye, c.center = center, c.up = up, c.fovDegrees = fov;
    return {time, c};
}

void expectSameCamera(const Camera& a, const Camera& b) {
    EXPECT_EQ(a.eye, b.eye);
    EXPECT_EQ(a.center, b.center);
    EXPECT_EQ(a.up, b.up);
    EXPECT_EQ(a.fovDegrees, b.fovDegrees);
}

TEST(CameraPath, PassesThroughEveryKeyframeExactly) {
    CameraPath path({keyframe(0, {10, 0, 0}, {0, 0, 0}, {0, 0, 1}, 30),
                     keyframe(0.3, {0, 10, 0}, {1, 1, 1}, {0, 0, 1}, 40),
                     keyframe(2, {-10, 0, 3}, {0, 2, 0}, {0, 0, 1}, 20)});
    for (const CameraPath::Keyframe& k : path.keyframes())
        expectSameCamera(path.at(k.time), k.camera);
    // Outside the span: the first and the last keyframe.
    expectSameCamera(path.at(-5), path.keyframes().front().camera);
    expectSameCamera(path.at(7), path.keyframes().back().camera);
}

TEST(CameraPath, InterpolatesLinearlyBetweenKeyframes) {
    CameraPath path({keyframe(1, {10, 0, 0}, {0, 0, 0}, {0, 0, 2}, 30),
                     keyframe(3, {0, 10, 4}, {2, 2, 2}, {0, 1, 1}, 50)});
    Camera mid = path.at(2);
    EXPECT_NEAR(glm::length(mid.eye - glm::dvec3(5, 5, 2)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(mid.center - glm::dvec3(1, 1, 1)), 0.0, 1e-12);
    EXPECT_NEAR(mid.fovDegrees, 40.0, 1e-12);
    // Up: the mean of the two unit ups, normalised.
    glm::dvec3 up = glm::normalize(glm::dvec3(0, 0, 1) + glm::normalize(glm::dvec3(0, 1, 1)));
    EXPECT_NEAR(glm::length(mid.up - up), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(path.at(1.5).eye - glm::dvec3(7.5, 2.5, 1)), 0.0, 1e-12);
}

TEST(CameraPath, SamplesFramesEvenlyFromFirstToLastTime) {
    CameraPath path({keyframe(2, {10, 0, 0}, {0, 0, 0}, {0, 0, 1}, 30),
                     keyframe(6, {0, 10, 0}, {0, 0, 0}, {0, 0, 1}, 30)});
    std::vector<Camera> frames = path.sample(5);
    ASSERT_EQ(frames.size(), 5u);
    expectSameCamera(frames.front(), path.at(2));
    expectSameCamera(frames.back(), path.at(6));
    for (int i = 0; i < 5; ++i)
        EXPECT_NEAR(glm::length(frames[size_t(i)].eye - path.at(2 + i).eye), 0.0, 1e-12) << i;
    ASSERT_EQ(path.sample(1).size(), 1u);
    expectSameCamera(path.sample(1)[0], path.at(2));
    EXPECT_THROW(path.sample(0), InputError);
    CameraPath still({keyframe(0, {10, 0, 0}, {0, 0, 0}, {0, 0, 1}, 30)});
    for (const Camera& c : still.sample(3)) expectSameCamera(c, still.keyframes()[0].camera);
}

/// Writes `json` to a file of its own and returns the error message reading it gives.
std::string cameraPathError(const std::string& name, const std::string& json) {
    std::string dir = test::outputDir() + "/camera-path";
    std::filesystem::create_directories(dir);
    std::string path = dir + "/" + name + ".json";
    std::ofstream(path) << json;
    try {
        CameraPath::readJson(path);
    } catch (const InputError& e) {
        std::string message = e.what();
        EXPECT_NE(message.find(path), std::string::npos) << message;
        return message;
    }
    ADD_FAILURE() << name << ": no InputError";
    return "";
}

TEST(CameraPath, ReadsJsonAndNamesTheFileAndTheProblem) {
    std::string dir = test::outputDir() + "/camera-path";
    std::filesystem::create_directories(dir);
    std::string good = dir + "/good.json";
    std::ofstream(good) << R"({"keyframes":[
        {"time":0,"eye":[10,0,0],"center":[0,0,0],"up":[0,0,1],"fov":30},
        {"time":1,"eye":[0,10,0],"center":[0,0,0],"up":[0,0,1]}]})";
    CameraPath path = CameraPath::readJson(good);
    ASSERT_EQ(path.keyframes().size(), 2u);
    EXPECT_EQ(path.keyframes()[1].camera.eye, glm::dvec3(0, 10, 0));
    EXPECT_EQ(path.keyframes()[1].camera.fovDegrees, 30.0);  // the default
    const std::string k0 = R"("time":0,"eye":[10,0,0],"center":[0,0,0],"up":[0,0,1])";
    struct Case {
        const char* name;
        std::string json, expected;
    } cases[] = {
        {"no-keyframes", R"({"frames":[]})", "missing \"keyframes\""},
        {"empty", R"({"keyframes":[]})", "at least 1 keyframe"},
        {"missing-eye", R"({"keyframes":[{"time":0,"center":[0,0,0],"up":[0,0,1]}]})",
         "keyframe 0: missing \"eye\""},
        {"missing-time",
         "{\"keyframes\":[{" + k0 + "},{\"eye\":[1,1,1],\"center\":[0,0,0],\"up\":[0,0,1]}]}",
         "keyframe 1: missing \"time\""},
        {"not-increasing", "{\"keyframes\":[{" + k0 + "},{" + k0 + "}]}", "times must increase"},
        {"zero-up", R"({"keyframes":[{"time":0,"eye":[10,0,0],"center":[0,0,0],"up":[0,0,0]}]})",
         "degenerate \"up\""},
        {"parallel-up",
         R"({"keyframes":[{"time":0,"eye":[10,0,0],"center":[0,0,0],"up":[1,0,0]}]})",
         "keyframe 0: camera up vector is parallel"},
        {"opposite-up",
         "{\"keyframes\":[{" + k0 +
             R"(},{"time":1,"eye":[10,0,0],"center":[0,0,0],"up":[0,0,-1]}]})",
         "keyframe 1: degenerate \"up\""},
        {"short-eye", R"({"keyframes":[{"time":0,"eye":[10,0],"center":[0,0,0],"up":[0,0,1]}]})",
         "\"eye\": expected an array of 3 numbers"},
        {"bad-fov", "{\"keyframes\":[{" + k0 + ",\"fov\":\"wide\"}]}",
         "\"fov\": expected a finite number"},
    };
    for (const Case& c : cases) {
        std::string message = cameraPathError(c.name, c.json);
        EXPECT_NE(message.find(c.expected), std::string::npos) << c.name << ": " << message;
    }
    EXPECT_THROW(CameraPath::readJson(dir + "/no-such-file.json"), IoError);
    // A folder: libstdc++ throws std::ios_base::failure from the read, not an Error.
    EXPECT_THROW(CameraPath::readJson(dir), IoError);
}

TEST(Image, PngAndExrRoundTrip) {
    Image image(7, 5);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x)
            image.at(x, y) =
                glm::vec4(float(x) / 8.0f, float(y) / 8.0f, 0.25f, 0.5f + float(x) / 16.0f);
    std::string dir = test::outputDir();
    writeImage(image, dir + "/roundtrip.exr");
    Image exr = readImage(dir + "/roundtrip.exr");
    ASSERT_EQ(exr.width, 7);
    ASSERT_EQ(exr.height, 5);
    for (size_t i = 0; i < image.pixels.size(); ++i)
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(exr.pixels[i][c], image.pixels[i][c], 1e-3);  // half floats

    glm::vec3 background(0.1f, 0.2f, 0.3f);
    writeImage(image, dir + "/roundtrip.png", background);
    Image png = readImage(dir + "/roundtrip.png");
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        glm::u8vec4 expected = toRgba8(image.pixels[i], background);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(png.pixels[i][c] * 255.0f, float(expected[c]), 1e-3);
    }
    // Row 0 of the file is row 0 of the image (the top).
    EXPECT_NEAR(png.pixels[6][0] * 255.0f, float(toRgba8(image.at(6, 0), background).r), 1e-3);
}

TEST(Image, ExrWithDepthHasAZChannel) {
    Image image(3, 2);
    image.at(1, 0) = glm::vec4(0.5f, 0.25f, 0.125f, 1.0f);
    std::vector<float> depth = {1.5f, 2.25f, std::numeric_limits<float>::infinity(),
                                4.0f, 5.0f,  6.5f};
    std::string path = test::outputDir() + "/depth.exr";
    writeImageWithDepth(image, depth, path);
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    ASSERT_EQ(spec.nchannels, 5);
    EXPECT_EQ(spec.channelnames[4], "Z");
    std::vector<float> data(6 * 5);
    ASSERT_TRUE(in->read_image(0, 0, 0, 5, OIIO::TypeDesc::FLOAT, data.data()));
    for (size_t i = 0; i < 6; ++i) EXPECT_EQ(data[5 * i + 4], depth[i]) << i;
    EXPECT_EQ(data[5 * 1 + 0], 0.5f);
    EXPECT_THROW(writeImageWithDepth(image, depth, test::outputDir() + "/depth.png"), IoError);
    EXPECT_THROW(writeImageWithDepth(image, {1.0f}, path), IoError);
}

TEST(Image, DownsampleBoxAveragesEachBlock) {
    Image big(4, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) big.at(x, y) = glm::vec4(float(x + 4 * y), 1.0f, 0.0f, 0.5f);
    Image small = downsampleBox(big, 2);
    ASSERT_EQ(small.width, 2);
    ASSERT_EQ(small.height, 1);
    EXPECT_EQ(small.at(0, 0), glm::vec4((0 + 1 + 4 + 5) / 4.0f, 1.0f, 0.0f, 0.5f));
    EXPECT_EQ(small.at(1, 0), glm::vec4((2 + 3 + 6 + 7) / 4.0f, 1.0f, 0.0f, 0.5f));
    EXPECT_THROW(downsampleBox(big, 3), InputError);
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> depth = {inf, 5, 2, inf, inf, 3, inf, inf};
    EXPECT_EQ(downsampleDepth(depth, 4, 2, 2), (std::vector<float>{3, 2}));
}

TEST(Image, FailedWriteLeavesNothing) {
    Image image(4, 4);
    std::string dir = test::outputDir() + "/failed-write";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    EXPECT_THROW(writeImage(image, dir + "/missing/x.png"), IoError);
    EXPECT_THROW(writeImage(image, dir + "/x.bmp"), IoError);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
    EXPECT_THROW(readImage(dir + "/none.png"), IoError);
}

}  // namespace
}  // namespace brickray
