// What `brickray render` and `brickray view` read alike: the volume (a .brk file, level 0, every
// brick; any format the readers know; or a gen: volume), the options that say how to sample and
// classify it (registered once for both), and the --size and --background values; and how
// `render` and `bench` write their text outputs.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/readers.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/camera.h>
#include <brickray/core/volume.h>
#include <brickray/raycast/render_settings.h>

namespace CLI {
class App;
}

namespace brickray::tools {

/// The options `render` and `view` share, with their defaults (each command registers --volume
/// itself: `view` also takes it as a positional argument).
struct RenderInputOptions {
    std::string volume = "gen:vessels:256";
    std::string tf = "default";
    std::string method = "chebyshev";
    std::string mode = "dvr";
    std::string background = "0.08,0.08,0.1";
    double step = 0.5;
    double iso = 128.0;
    int region = 8;
    int brickSize = 32;
    double lodBias = 0.0;        ///< levels (the residency manager's factor is 2^lodBias)
    bool jitter = false;         ///< RenderSettings::jitter
    bool shade = false;          ///< RenderSettings::shade
    bool preintegrated = false;  ///< RenderSettings::preintegrated
    double adaptiveStep = 0.0;   ///< RenderSettings::adaptiveStep
    int channel = -1;            ///< ReaderOptions::channel, for files that are not .brk
    std::string dataset;         ///< ReaderOptions::dataset
    int level = 0;               ///< ReaderOptions::level
    std::string series;          ///< ReaderOptions::series
    /// How to read a volume that is not a .brk file.
    ReaderOptions readerOptions() const {
        ReaderOptions r;
        r.channel = channel;
        r.dataset = dataset;
        r.level = level;
        r.series = series;
        return r;
    }
};

/// Registers --tf, --step, --channel, --dataset, --level, --series, --method, --mode, --iso,
/// --region,
/// --brick-size, --lod-bias, --shade, --jitter, --preintegrated and --adaptive-step of `o` on
/// `cmd`, with the same meaning and help in every command that has them.
void addRenderInputOptions(CLI::App& cmd, RenderInputOptions& o);

/// Sets the step, transfer function, method, mode, iso value, region size, shading, jitter and
/// pre-integration of `settings` from `o`. Throws InputError; does not validate(), since the
/// caller sets the rest first.
void applyRenderInputs(const RenderInputOptions& o, RenderSettings& settings);

/// The volume as the GPU ray caster needs it: bricks and their regions. (The reference renderer
/// reads voxels through a VoxelSource instead.)
struct LoadedVolume {
    VolumeDesc desc;
    BrickedVolume bricked;
    RegionGrid regions;
};

/// Parses --size "WxH"; throws InputError.
glm::ivec2 parseSize(const std::string& s);
/// True when `path` names a .brk file (by its extension), read brick by brick.
bool isBrkFile(const std::string& path);
/// Parses --background "R,G,B"; throws InputError.
glm::vec3 parseColor(const std::string& s);
/// The residency manager's level-of-detail factor, 2^levels, of --lod-bias LEVELS (in levels,
/// as OpenGL's texture LOD bias, in every command). Throws InputError outside [-16, 16].
double lodFactor(double levels);

/// The camera of --camera SPEC, else --orbit AZ,EL,DIST, else the default view (orbit 30, 20,
/// 2.5) of `volume`. Throws InputError.
Camera parseCamera(const std::string& camera, const std::string& orbit, const VolumeDesc& volume);

/// Loads `spec`; bricks other sources at `brickSize` with a 1-voxel apron. Throws InputError or
/// IoError naming the file.
LoadedVolume loadVolume(const std::string& spec, int brickSize, int regionSize,
                        const ReaderOptions& reader = {});
/// loadVolume(), and throws InputError unless `regionSize` divides the volume's brick size (a .brk
/// file keeps its own, whatever --brick-size says).
LoadedVolume loadVolumeForRegion(const std::string& spec, int brickSize, int regionSize,
                                 const ReaderOptions& reader = {});

/// Writes `text` and a newline to `path` through writeFileAtomically (a unique temporary and a
/// rename), so that a failed or interrupted write never leaves a partial file under the real
/// name. Throws IoError.
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace brickray::tools
