// Image output through OpenImageIO. PNG is what people look at (8-bit, composited over a
// background); EXR keeps the premultiplied float RGBA for analysis.
#include <brickray/core/image.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <OpenImageIO/imageio.h>

#include <brickray/core/atomic_file.h>
#include <brickray/core/error.h>

namespace brickray {
namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

uint8_t quantize(float v) {
    return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

}  // namespace

glm::u8vec4 toRgba8(glm::vec4 p, glm::vec3 background) {
    glm::vec3 rgb = glm::vec3(p) + (1.0f - p.a) * background;
    return {quantize(rgb.r), quantize(rgb.g), quantize(rgb.b), 255};
}

namespace {

/// Opens the writer on an AtomicFile's temporary, runs `write`, then renames into place, so that
/// a failure never leaves a file that looks whole. The writer is chosen by the target's
/// extension: the temporary's name (`frame.png.tmp-XXXXXX`) must not look like an image.
template <typename Write>
void writeAtomically(const std::string& path, Write&& write) {
    AtomicFile file(path);
    const std::string& tmp = file.temporaryPath();
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw IoError(path, "cannot create an image writer: " + OIIO::geterror());
    bool ok = write(*out, tmp);
    std::string err = ok ? std::string() : out->geterror();
    ok = out->close() && ok;
    if (!ok) throw IoError(path, "cannot write image: " + (err.empty() ? out->geterror() : err));
    file.commit();
}

}  // namespace

void writeImageWithDepth(const Image& image, const std::vector<float>& depth,
                         const std::string& path) {
    if (lowerExtension(path) != ".exr") throw IoError(path, "a depth channel needs an .exr output");
    if (depth.size() != image.pixels.size())
        throw IoError(path, "depth has the wrong number of pixels");
    std::vector<float> rgbaz(image.pixels.size() * 5);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        for (int c = 0; c < 4; ++c) rgbaz[5 * i + size_t(c)] = image.pixels[i][c];
        rgbaz[5 * i + 4] = depth[i];
    }
    writeAtomically(path, [&](OIIO::ImageOutput& out, const std::string& tmp) {
        OIIO::ImageSpec spec(image.width, image.height, 5, OIIO::TypeDesc::FLOAT);
        spec.channelnames = {"R", "G", "B", "A", "Z"};
        spec.alpha_channel = 3;
        spec.z_channel = 4;
        return out.open(tmp, spec) && out.write_image(OIIO::TypeDesc::FLOAT, rgbaz.data());
    });
}

Image downsampleBox(const Image& image, int factor) {
    if (factor < 1 || image.width % factor != 0 || image.height % factor != 0)
        throw InputError("cannot box-filter a " + std::to_string(image.width) + "x" +
                         std::to_string(image.height) + " image by " + std::to_string(factor));
    Image out(image.width / factor, image.height / factor);
    const float weight = 1.0f / float(factor * factor);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            glm::vec4 sum(0.0f);
            for (int j = 0; j < factor; ++j)
                for (int i = 0; i < factor; ++i) sum += image.at(x * factor + i, y * factor + j);
            out.at(x, y) = sum * weight;
        }
    return out;
}

std::vector<float> downsampleDepth(const std::vector<float>& depth, int width, int height,
                                   int factor) {
    BR_CHECK_EQ(depth.size(), size_t(width) * size_t(height));
    int w = width / factor, h = height / factor;
    std::vector<float> out(size_t(w) * size_t(h), std::numeric_limits<float>::infinity());
    for (int y = 0; y < h * factor; ++y)
        for (int x = 0; x < w * factor; ++x) {
            float& d = out[size_t(y / factor) * size_t(w) + size_t(x / factor)];
            d = std::min(d, depth[size_t(y) * size_t(width) + size_t(x)]);
        }
    return out;
}

void writeImage(const Image& image, const std::string& path, glm::vec3 background) {
    std::string ext = lowerExtension(path);
    if (ext != ".exr" && ext != ".png")
        throw IoError(path, "unsupported image format (use .png or .exr)");
    if (ext == ".exr") {
        writeAtomically(path, [&](OIIO::ImageOutput& out, const std::string& tmp) {
            OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::HALF);
            return out.open(tmp, spec) &&
                   out.write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
        });
        return;
    }
    std::vector<uint8_t> rgb(size_t(image.width) * size_t(image.height) * 3);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        glm::u8vec4 c = toRgba8(image.pixels[i], background);
        rgb[3 * i + 0] = c.r, rgb[3 * i + 1] = c.g, rgb[3 * i + 2] = c.b;
    }
    writeAtomically(path, [&](OIIO::ImageOutput& out, const std::string& tmp) {
        OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
        return out.open(tmp, spec) && out.write_image(OIIO::TypeDesc::UINT8, rgb.data());
    });
}

Image readImage(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw IoError(path, "cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    Image image(spec.width, spec.height);
    std::vector<float> data(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
        throw IoError(path, "cannot read image: " + in->geterror());
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        const float* p = &data[i * size_t(spec.nchannels)];
        glm::vec4 c(p[0], spec.nchannels > 1 ? p[1] : p[0], spec.nchannels > 2 ? p[2] : p[0],
                    spec.nchannels > 3 ? p[3] : 1.0f);
        image.pixels[i] = c;
    }
    return image;
}

}  // namespace brickray
