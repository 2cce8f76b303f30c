// Moved out of render_command.cpp unchanged, so that `view` reads its inputs as `render` does
// (and `bench` writes its CSV as `render` writes its stats).
#include "render_inputs.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

namespace brickray::tools {
namespace {

bool isBrkFile(const std::string& path) {
    return std::filesystem::path(path).extension() == ".brk";
}

}  // namespace

double lodFactor(double levels) {
    if (!std::isfinite(levels) || std::abs(levels) > 16)
        throw InputError("--lod-bias " + std::to_string(levels) +
                         ": expected a number of levels in [-16, 16]");
    return std::exp2(levels);
}

glm::ivec2 parseSize(const std::string& s) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 1 || h < 1)
        throw InputError("--size '" + s + "': expected WxH, e.g. 512x512");
    return {w, h};
}

Camera parseCamera(const std::string& camera, const std::string& orbit, const VolumeDesc& volume) {
    if (!camera.empty()) return Camera::parse(camera, volume);
    if (!orbit.empty()) return Camera::parseOrbit(orbit, volume);
    return Camera::orbit(volume, 30.0, 20.0, 2.5);
}

glm::vec3 parseColor(const std::string& s) {
    float r, g, b;
    char extra = 0;
    if (std::sscanf(s.c_str(), "%f,%f,%f%c", &r, &g, &b, &extra) != 3)
        throw InputError("--background '" + s + "': expected R,G,B in [0,1]");
    return {r, g, b};
}

LoadedVolume loadVolume(const std::string& spec, int brickSize, int regionSize) {
    LoadedVolume v;
    if (isBrkFile(spec)) {
        // All bricks of level 0 resident (the residency manager streams them under a budget).
        BrkFile file(spec);
        v.desc = file.desc(0);
        v.bricked = file.readBrickedVolume(0);
        const RegionGrid& stored = file.regionGrid(0);
        v.regions =
            stored.regionSize == regionSize ? stored : computeRegionMinMax(v.bricked, regionSize);
        return v;
    }
    DenseVolume dense = readWholeVolume(spec);
    v.desc = dense.desc();
    v.bricked = brickVolume(dense, brickSize, 1);
    v.regions = computeRegionMinMax(v.bricked, regionSize);
    return v;
}

void writeTextFile(const std::string& path, const std::string& text) {
    std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        if (!(out << text << "\n")) {
            std::filesystem::remove(tmp);
            throw IoError(path, "cannot write file");
        }
    }
    std::filesystem::rename(tmp, path);
}

}  // namespace brickray::tools
