/// @file generators.cpp
/// The built-in procedural volumes by name: the names, "gen:NAME[:SIZE]" specs and the dense
/// volume of a generator. The fields are in generator_shapes.cpp and generator_rock.cpp
/// (generator_fields.h says how every generator computes its voxels).
#include <brickray/bricking/generators.h>

#include <algorithm>
#include <array>
#include <charconv>

#include <brickray/core/error.h>

#include "generator_fields.h"

namespace brickray {
namespace {

constexpr std::array<std::string_view, 5> kGeneratorNames = {"shell", "rock", "vessels", "sphere",
                                                             "ramp"};
constexpr int kMaxAxisVoxels = 65536;

std::string namesList() {
    std::string list;
    for (std::string_view name : kGeneratorNames)
        list += (list.empty() ? "" : ", ") + std::string(name);
    return list;
}

bool isGeneratorName(std::string_view name) {
    return std::find(kGeneratorNames.begin(), kGeneratorNames.end(), name) != kGeneratorNames.end();
}

[[noreturn]] void throwSpecError(std::string_view spec, const std::string& problem) {
    throw InputError("generator spec '" + std::string(spec) + "': " + problem +
                     " (expected gen:NAME[:SIZE] with SIZE N or XxYxZ and NAME one of " +
                     namesList() + ")");
}

int parseAxisSize(std::string_view text, std::string_view spec) {
    const std::string quoted = "size '" + std::string(text) + "'";
    if (text.empty() || text.find_first_not_of("0123456789") != std::string_view::npos)
        throwSpecError(spec, quoted + " is not a positive integer");
    long long value = 0;
    auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error == std::errc::result_out_of_range || value > kMaxAxisVoxels)
        throwSpecError(spec, quoted + " is more than " + std::to_string(kMaxAxisVoxels));
    if (value == 0) throwSpecError(spec, quoted + " must be at least 1");
    return int(value);
}

glm::ivec3 parseSize(std::string_view text, std::string_view spec) {
    std::vector<int> axes;
    for (size_t start = 0, cross = 0; cross != std::string_view::npos; start = cross + 1) {
        cross = text.find('x', start);
        axes.push_back(parseAxisSize(text.substr(start, cross - start), spec));
    }
    if (axes.size() == 1) return glm::ivec3(axes[0]);
    if (axes.size() != 3)
        throwSpecError(spec, "size '" + std::string(text) + "' is not N or XxYxZ");
    return {axes[0], axes[1], axes[2]};
}

}  // namespace

std::vector<std::string> generatorNames() {
    return {kGeneratorNames.begin(), kGeneratorNames.end()};
}

std::unique_ptr<VolumeGenerator> makeGenerator(std::string_view name, glm::ivec3 dims) {
    if (!isGeneratorName(name))
        throw InputError("unknown generator '" + std::string(name) + "' (expected one of " +
                         namesList() + ")");
    if (dims.x < 1 || dims.y < 1 || dims.z < 1)
        throw InputError("generator '" + std::string(name) + "' needs at least 1 voxel per axis");
    if (name == "shell") return gen::makeShell(dims);
    if (name == "rock") return gen::makeRock(dims);
    if (name == "vessels") return gen::makeVessels(dims);
    if (name == "sphere") return gen::makeSphere(dims);
    return gen::makeRamp(dims);
}

std::unique_ptr<VolumeGenerator> makeGeneratorFromSpec(std::string_view spec) {
    constexpr std::string_view kPrefix = "gen:";
    if (!spec.starts_with(kPrefix)) throwSpecError(spec, "missing 'gen:' prefix");
    std::string_view rest = spec.substr(kPrefix.size());
    size_t colon = rest.find(':');
    std::string_view name = rest.substr(0, colon);
    if (!isGeneratorName(name))
        throwSpecError(spec, "unknown generator '" + std::string(name) + "'");
    glm::ivec3 dims(256);
    if (colon != std::string_view::npos) dims = parseSize(rest.substr(colon + 1), spec);
    return makeGenerator(name, dims);
}

DenseVolume generateDense(const VolumeGenerator& generator) {
    const VolumeDesc desc = generator.desc();
    DenseVolume volume(desc.dims, desc.type);
    volume.desc() = desc;  // keeps the nominal value range, not the voxels' actual one
    constexpr int kSlabPlanes = 16;
    for (int z0 = 0; z0 < desc.dims.z; z0 += kSlabPlanes) {
        int count = std::min(kSlabPlanes, desc.dims.z - z0);
        generator.fillSlab(z0, count, volume.values().data() + volume.index(0, 0, z0));
    }
    return volume;
}

}  // namespace brickray
