// Speed against accuracy: GPU frame time of every skipping method x step x early-termination
// threshold against the PSNR of its image to the CPU reference renderer at a fine step (0.125
// voxel by default). Timings are interleaved: each round renders every configuration once, and
// a configuration's figure is the median over rounds (round 0 compiles and warms up).
//
//   bench_accuracy VOLUME TF OUTDIR [--name N] [--size S] [--rounds R] [--orbit AZ,EL,DIST]
//                  [--methods a,b] [--steps 0.25,0.5] [--erts 1,0.99] [--ref-step 0.125]
//                  [--export] [--images] [--no-reference] [--csv NAME]
//
// OUTDIR/accuracy.csv: one row per configuration. OUTDIR/reference.png: the CPU reference.
// --export also writes what a peer renderer needs to draw the same frame: OUTDIR/volume.raw
// (u8 when the volume is u8, else f32, x fastest) and OUTDIR/peer.json (dims, spacing, origin,
// transfer-function control points and the data range they map to, camera, image size).
// --images writes each configuration's GPU image as OUTDIR/gpu_METHOD_sSTEP_eERT.png.
// --no-reference skips the CPU reference (timing only: PSNR 0); --csv names the CSV (accuracy.csv).
// PNGs are composited over black.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>

using namespace brickray;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    size_t start = 0;
    while (start <= text.size()) {
        size_t comma = text.find(',', start);
        if (comma == std::string::npos) comma = text.size();
        if (comma > start) out.push_back(text.substr(start, comma - start));
        start = comma + 1;
    }
    return out;
}

std::vector<double> parseNumbers(const std::string& text) {
    std::vector<double> out;
    for (const std::string& item : splitList(text)) out.push_back(std::atof(item.c_str()));
    return out;
}

/// PSNR over the premultiplied RGBA channels (as tests/test_util.cpp compareImages computes it),
/// and the fraction of channels more than 2/255 apart.
struct Accuracy {
    double psnrDb = 0.0, fractionOver2 = 0.0;
};

Accuracy compare(const Image& a, const Image& b) {
    BR_CHECK_EQ(a.pixels.size(), b.pixels.size());
    double sumSq = 0.0;
    size_t over = 0, n = a.pixels.size() * 4;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 4; ++c) {
            double e = std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c])) * 255.0;
            sumSq += e * e;
            over += e > 2.0;
        }
    double mse = sumSq / double(n);
    return {mse == 0.0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / mse),
            double(over) / double(n)};
}

struct Options {
    std::string volume, tf, outDir, name;
    int size = 256, rounds = 3;
    std::string orbit = "30,20,2.2";
    std::vector<std::string> methods{"none",      "bricks",          "occupancy",
                                     "chebyshev", "chebyshev-aniso", "voxel-classified"};
    std::vector<double> steps{0.25, 0.5, 1.0, 2.0}, erts{1.0, 0.99, 0.95};
    double refStep = 0.125;
    bool exportPeer = false, images = false, reference = true;
    std::string csvName = "accuracy.csv";
};

Options parseOptions(int argc, char** argv) {
    if (argc < 4)
        throw InputError(
            "usage: bench_accuracy VOLUME TF OUTDIR [--name N] [--size S] [--rounds R] "
            "[--orbit AZ,EL,DIST] [--methods ...] [--steps ...] [--erts ...] "
            "[--ref-step S] [--export] [--images] [--no-reference] [--csv NAME]");
    Options o;
    o.volume = argv[1], o.tf = argv[2], o.outDir = argv[3], o.name = o.volume;
    for (int i = 4; i < argc; ++i) {
        std::string key = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw InputError(key + " needs a value");
            return argv[++i];
        };
        if (key == "--name")
            o.name = value();
        else if (key == "--size")
            o.size = std::atoi(value().c_str());
        else if (key == "--rounds")
            o.rounds = std::atoi(value().c_str());
        else if (key == "--orbit")
            o.orbit = value();
        else if (key == "--methods")
            o.methods = splitList(value());
        else if (key == "--steps")
            o.steps = parseNumbers(value());
        else if (key == "--erts")
            o.erts = parseNumbers(value());
        else if (key == "--ref-step")
            o.refStep = std::atof(value().c_str());
        else if (key == "--export")
            o.exportPeer = true;
        else if (key == "--images")
            o.images = true;
        else if (key == "--no-reference")
            o.reference = false;
        else if (key == "--csv")
            o.csvName = value();
        else
            throw InputError("unknown option " + key);
    }
    return o;
}

std::string vec3Json(glm::dvec3 v) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "[%.17g, %.17g, %.17g]", v.x, v.y, v.z);
    return buf;
}

/// The volume as raw voxels and the frame's description, for a peer renderer (bench/peer_vtk.py).
void exportForPeer(const Options& o, const DenseVolume& volume, const Camera& camera,
                   const RenderSettings& s) {
    const VolumeDesc& d = volume.desc();
    bool u8 = d.type == VoxelType::U8;
    std::ofstream raw(o.outDir + "/volume.raw", std::ios::binary);
    if (u8) {
        std::vector<uint8_t> bytes(volume.values().size());
        for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t(volume.values()[i]);
        raw.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    } else {
        raw.write(reinterpret_cast<const char*>(volume.values().data()),
                  std::streamsize(volume.values().size() * sizeof(float)));
    }
    if (!raw) throw IoError(o.outDir + "/volume.raw", "cannot write");
    glm::dvec2 range = transferRange(s.transferFunction, d);
    std::string colors, opacities;
    for (const ColorPoint& c : s.transferFunction.colors)
        colors += std::string(colors.empty() ? "" : ", ") + "[" + std::to_string(c.x) + ", " +
                  std::to_string(c.rgb.r) + ", " + std::to_string(c.rgb.g) + ", " +
                  std::to_string(c.rgb.b) + "]";
    for (const OpacityPoint& p : s.transferFunction.opacities)
        opacities += (opacities.empty() ? "" : ", ") + std::string("[") + std::to_string(p.x) +
                     ", " + std::to_string(p.alpha) + "]";
    std::ofstream json(o.outDir + "/peer.json");
    json << "{\n  \"name\": \"" << o.name << "\",\n  \"raw\": \"volume.raw\",\n  \"type\": \""
         << (u8 ? "u8" : "f32") << "\",\n  \"dims\": [" << d.dims.x << ", " << d.dims.y << ", "
         << d.dims.z << "],\n  \"spacing\": " << vec3Json(d.spacing)
         << ",\n  \"origin\": " << vec3Json(d.origin) << ",\n  \"value_range\": [" << d.valueMin
         << ", " << d.valueMax << "],\n  \"tf_range\": [" << range.x << ", " << range.y
         << "],\n  \"tf_colors\": [" << colors << "],\n  \"tf_opacities\": [" << opacities
         << "],\n  \"eye\": " << vec3Json(camera.eye)
         << ",\n  \"center\": " << vec3Json(camera.center) << ",\n  \"up\": " << vec3Json(camera.up)
         << ",\n  \"fov\": " << camera.fovDegrees << ",\n  \"size\": [" << s.width << ", "
         << s.height
         << "],\n  \"min_spacing\": " << std::min({d.spacing.x, d.spacing.y, d.spacing.z})
         << "\n}\n";
    if (!json) throw IoError(o.outDir + "/peer.json", "cannot write");
}

struct Config {
    SkipMethod method;
    double step, ert;
    std::vector<double> ms;
    RenderStats stats;
    Accuracy accuracy;
};

std::string imageName(const Config& c) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "gpu_%s_s%g_e%g.png",
                  std::string(skipMethodName(c.method)).c_str(), c.step, c.ert);
    return buf;
}

}  // namespace

int main(int argc, char** argv) try {
    Options o = parseOptions(argc, argv);
    auto context = gl::Context::createHeadless(false);
    DenseVolume volume = readWholeVolume(o.volume);
    BrickedVolume bricked = brickVolume(volume, 32, 1);
    GpuBrickedVolume gpu = uploadAll(bricked, {true, 0});
    GpuSkipMaps maps(ShaderLibrary(), computeRegionMinMax(bricked, 8), bricked.layout.gridDims(),
                     32);
    GpuRaycaster raycaster;
    RenderSettings s;
    s.width = s.height = o.size;
    s.transferFunction = TransferFunction::parse(o.tf);
    Camera camera = Camera::parseOrbit(o.orbit, volume.desc());

    RenderSettings ref = s;
    ref.stepVoxels = o.refStep;
    ref.earlyTermination = 1.0;
    RenderStats refStats;
    Image reference;
    if (o.reference) {
        reference = renderReference(volume, camera, ref, {}, &refStats);
        writeImage(reference, o.outDir + "/reference.png");
    }
    if (o.exportPeer) exportForPeer(o, volume, camera, s);

    std::vector<Config> configs;
    for (const std::string& m : o.methods)
        for (double step : o.steps)
            for (double ert : o.erts)
                configs.push_back({parseSkipMethod(m), step, ert, {}, {}, {}});
    for (int r = 0; r < o.rounds + 1; ++r)
        for (Config& c : configs) {
            s.method = c.method, s.stepVoxels = c.step, s.earlyTermination = c.ert;
            RenderStats st;
            Image image = raycaster.render(gpu, &maps, camera, s, &st);
            c.stats = st;
            if (r > 0) c.ms.push_back(st.frameMs);  // round 0 compiles and warms up
            if (r == 0) {
                if (o.reference)
                    c.accuracy =
                        compare(image, reference);  // llvmpipe is deterministic: once is enough
                if (o.images) writeImage(image, o.outDir + "/" + imageName(c));
            }
        }

    std::vector<uint8_t> occupancy = GpuSkipMaps::download(maps.occupancy());
    double occupied =
        double(std::count(occupancy.begin(), occupancy.end(), 1)) / double(occupancy.size());

    std::string csvPath = o.outDir + "/" + o.csvName;
    FILE* csv = std::fopen(csvPath.c_str(), "w");
    if (!csv) throw IoError(csvPath, "cannot write");
    std::fprintf(csv,
                 "# %s, %s (%dx%dx%d), tf %s, %dx%d, orbit %s, reference step %g (%.0f ms), %d "
                 "rounds, %.2f%% of regions occupied\n",
                 context->renderer().c_str(), o.volume.c_str(), volume.dims().x, volume.dims().y,
                 volume.dims().z, o.tf.c_str(), o.size, o.size, o.orbit.c_str(), o.refStep,
                 refStats.frameMs, o.rounds, 100.0 * occupied);
    std::fprintf(csv,
                 "dataset,method,step,ert,median_ms,min_ms,max_ms,samples_per_ray,psnr_db,fraction_"
                 "over_2\n");
    for (const Config& c : configs) {
        auto [lo, hi] = std::minmax_element(c.ms.begin(), c.ms.end());
        std::fprintf(csv, "%s,%s,%g,%g,%.2f,%.2f,%.2f,%.2f,%.3f,%.6f\n", o.name.c_str(),
                     std::string(skipMethodName(c.method)).c_str(), c.step, c.ert, median(c.ms),
                     *lo, *hi, double(c.stats.samples) / double(c.stats.rays), c.accuracy.psnrDb,
                     c.accuracy.fractionOver2);
    }
    std::fclose(csv);
    std::printf("%s: %zu configurations, %d rounds, reference %.0f ms -> %s\n", o.name.c_str(),
                configs.size(), o.rounds, refStats.frameMs, csvPath.c_str());
    return 0;
} catch (const Error& e) {
    std::fprintf(stderr, "bench_accuracy: %s\n", e.what());
    return 1;
}
