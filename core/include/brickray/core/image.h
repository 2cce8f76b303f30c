/// @file image.h
/// Float RGBA images (premultiplied colour, alpha = accumulated opacity) and their output.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace brickray {

/// A width x height RGBA float image; row 0 is the top of the picture.
struct Image {
    int width = 0, height = 0;
    std::vector<glm::vec4> pixels;  ///< premultiplied RGB, alpha

    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h), glm::vec4(0.f)) {}
    glm::vec4& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
    const glm::vec4& at(int x, int y) const {
        return pixels[size_t(y) * size_t(width) + size_t(x)];
    }
};

/// The image box-filtered by factor x factor pixels (supersampling: an image rendered at
/// factor times the size, each output pixel the mean of its block of premultiplied RGBA).
/// Throws InputError unless both sizes are multiples of factor.
Image downsampleBox(const Image& image, int factor);
/// A depth buffer (per pixel, +inf where nothing was hit) reduced the same way: the nearest
/// hit of each block.
std::vector<float> downsampleDepth(const std::vector<float>& depth, int width, int height,
                                   int factor);

/// Writes an image. The format follows the extension: .png (8-bit RGB, composited over
/// `background`), .exr (half RGBA, premultiplied, no compositing). Writes to a temporary name
/// and renames, so a failed write never leaves a file that looks whole. Throws IoError.
void writeImage(const Image& image, const std::string& path,
                glm::vec3 background = glm::vec3(0.0f));

/// Writes an EXR with channels R, G, B, A (premultiplied) and Z (`depth`, one float per pixel,
/// world distance from the eye; infinity where nothing was hit). Throws IoError for a path that
/// is not .exr or a depth of the wrong size.
void writeImageWithDepth(const Image& image, const std::vector<float>& depth,
                         const std::string& path);

/// Reads an RGBA image (any format OpenImageIO reads) into floats. Throws IoError.
Image readImage(const std::string& path);

/// 8-bit value of a channel as writeImage() stores it in a PNG (composited over background).
glm::u8vec4 toRgba8(glm::vec4 premultiplied, glm::vec3 background);

}  // namespace brickray
