// The CPU oracle. Each step mirrors shaders/br_raycast_common.glsl and raycast.comp, in double
// precision and with no skipping: ray set-up, the lattice t_i = i * dt, the table lookup and
// front-to-back compositing. Differences from the GPU image are then precision alone (float
// arithmetic and about 8 fractional bits of hardware filter weights).
#include <brickray/raycast/reference_renderer.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>

#include <br_shared.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/core/error.h>
#include <brickray/raycast/adaptive_step.h>
#include <brickray/raycast/preintegration.h>

namespace brickray {
namespace {

struct Ray {
    glm::dvec3 o, d;
};

bool intersectBox(const Ray& r, glm::dvec3 hi, double& tEnter, double& tExit) {
    tEnter = -1e300;
    tExit = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (r.d[a] == 0.0) {
            if (r.o[a] < 0.0 || r.o[a] > hi[a]) return false;
            continue;
        }
        double t0 = (0.0 - r.o[a]) / r.d[a], t1 = (hi[a] - r.o[a]) / r.d[a];
        tEnter = std::max(tEnter, std::min(t0, t1));
        tExit = std::min(tExit, std::max(t0, t1));
    }
    return tExit >= std::max(tEnter, 0.0);
}

double trilinear(const VoxelSource& v, glm::dvec3 u) {
    glm::dvec3 p = u - 0.5;
    glm::dvec3 base = glm::floor(p);
    glm::dvec3 f = p - base;
    float corner[8];
    v.corners(glm::ivec3(base), corner);
    double sum = 0.0;
    for (int c = 0; c < 8; ++c) {
        glm::ivec3 off(c & 1, (c >> 1) & 1, (c >> 2) & 1);
        double w =
            (off.x ? f.x : 1.0 - f.x) * (off.y ? f.y : 1.0 - f.y) * (off.z ? f.z : 1.0 - f.z);
        sum += w * double(corner[c]);
    }
    return sum;
}

double sampleValue(const VoxelSource& v, glm::dvec3 u, Interpolation interp) {
    return interp == Interpolation::Nearest ? double(v.clampedAt(glm::ivec3(glm::floor(u))))
                                            : trilinear(v, u);
}

/// Tetrahedron gradient in box units from `sample` (a value at a box point), as br_gradient().
template <class Sample>
glm::dvec3 tetrahedronGradient(const Sample& sample, glm::dvec3 u, glm::dvec3 box) {
    const double h = shared::BR_GRADIENT_OFFSET;
    const glm::dvec3 k[4] = {{1, -1, -1}, {-1, -1, 1}, {-1, 1, -1}, {1, 1, 1}};
    glm::dvec3 g(0.0);
    for (const glm::dvec3& kk : k) g += kk * sample(glm::clamp(u + h * kk, glm::dvec3(0.0), box));
    return g / (4.0 * h);
}

class Renderer {
  public:
    Renderer(const VoxelSource& v, const Camera& camera, const RenderSettings& s,
             const RegionGrid* adaptiveRegions)
        : volume_(v), settings_(s), basis_(boxCameraBasis(camera, v.desc())) {
        const VolumeDesc& desc = v.desc();
        for (glm::vec4 e : s.transferFunction.sampleTable())
            table_.push_back({e.r, e.g, e.b,
                              s.mode == RenderMode::Dvr
                                  ? 1.0 - std::pow(1.0 - double(e.a), s.stepVoxels)
                                  : e.a});
        range_ = transferRange(s.transferFunction, desc);
        if (s.transferFunction2D) initTable2D(*s.transferFunction2D, desc);
        if (usesPreintegration(s)) preint_.emplace(s.transferFunction.sampleTable(), s.stepVoxels);
        eyeBox_ = desc.toBox(camera.eye);
        dt_ = s.stepVoxels * std::min(desc.spacing.x, std::min(desc.spacing.y, desc.spacing.z));
        if (usesAdaptiveStep(s)) initAdaptive(adaptiveRegions);
    }

    /// Colour of pixel (x, y); `depth` receives the world distance of the first hit.
    glm::dvec4 pixel(int x, int y, RenderStats& stats, float& depth) const {
        const RenderSettings& s = settings_;
        double aspect = double(s.width) / double(s.height);
        double px = (2.0 * (x + 0.5) / s.width - 1.0) * basis_.tanHalfFov * aspect;
        double py = (1.0 - 2.0 * (y + 0.5) / s.height) * basis_.tanHalfFov;
        glm::dvec3 dir = glm::normalize(basis_.forward + px * basis_.right + py * basis_.up);
        Ray ray{eyeBox_, dir / volume_.desc().spacing};
        // Jitter as raycast.comp does it: the origin moves along the ray, depth stays from the eye.
        const double start =
            s.jitter ? shared::br_jitter(uint32_t(x), uint32_t(y), s.frame % 0x7fffffffu) * dt_
                     : 0.0;
        ray.o += start * ray.d;
        return trace(ray, start, dir, stats, depth);
    }

  private:
    /// The lattice walk of pixel() along `ray` (samples at ray.o + i dt ray.d, ray.o `start`
    /// from the eye); `depth` receives the world distance from the eye.
    glm::dvec4 trace(const Ray& ray, double start, glm::dvec3 dir, RenderStats& stats,
                     float& depth) const {
        const RenderSettings& s = settings_;
        glm::dvec4 acc(0.0);
        depth = std::numeric_limits<float>::infinity();
        double tEnter, tExit;
        if (!intersectBox(ray, glm::dvec3(volume_.desc().dims), tEnter, tExit)) return acc;
        ++stats.raysHit;
        int64_t first = std::max<int64_t>(0, int64_t(std::ceil(tEnter / dt_)));
        int64_t last = int64_t(std::floor(tExit / dt_));
        double mipMax = -std::numeric_limits<double>::infinity(), mipT = 0.0, prev = 0.0;
        bool havePrev = false;
        for (int64_t i = first; i <= last; ++i) {
            double t = double(i) * dt_;
            glm::dvec3 u = ray.o + t * ray.d;
            // Adaptive steps: sample i only at multiples of its region's 2^s (adaptive_step.h).
            const int shift = shifts_.empty() ? 0 : shiftAt(u);
            if ((i & ((int64_t(1) << shift) - 1)) != 0) continue;
            ++stats.samples;
            double v = value(u);
            if (std::isnan(v)) {
                havePrev = false;  // a NaN ends an iso pair or a segment, as on the GPU
                continue;
            }
            if (s.mode == RenderMode::Mip) {
                if (v > mipMax) mipMax = v, mipT = t;
                continue;
            }
            if (s.mode == RenderMode::Iso) {
                // As the GPU does after a skip: compare with the lattice sample just before.
                if (!havePrev && i > first) {
                    glm::dvec3 up = ray.o + (double(i - 1) * dt_) * ray.d;
                    havePrev = !std::isnan(prev = value(up));
                }
                if (havePrev && (prev < s.isoValue) != (v < s.isoValue)) {
                    double th = refineCrossing(ray, t - dt_, t, prev - s.isoValue);
                    depth = float(start + th);
                    return shade(ray.o + th * ray.d, dir);
                }
                prev = v;
                havePrev = true;
                continue;
            }
            glm::dvec4 c;
            if (preint_) {
                // The segment from the previous sample (a ray's first sample is its own front).
                c = preint_->segment(coordinate(havePrev ? prev : v), coordinate(v));
                prev = v, havePrev = true;
            } else {
                c = table2d_.empty() ? classify(v) : classify2D(v, u);
            }
            if (shift > 0) c.a = 1.0 - std::pow(1.0 - c.a, double(int64_t(1) << shift));
            if (c.a > 0.0 && s.shade) c = glm::dvec4(lit(gradient(u), dir, glm::dvec3(c)), c.a);
            if (c.a > 0.0 && std::isinf(depth)) depth = float(start + t);
            composite(acc, c);
            if (acc.a >= s.earlyTermination) break;
        }
        if (s.mode == RenderMode::Mip && mipMax > -std::numeric_limits<double>::infinity()) {
            glm::dvec4 c = classify(mipMax);
            depth = float(start + mipT);
            return {glm::dvec3(c) * c.a, c.a};
        }
        return acc;
    }

    /// The sample at box point u (clamp-to-edge outside the box).
    double value(glm::dvec3 u) const { return sampleValue(volume_, u, settings_.interpolation); }

    /// The step-corrected 2D table and its maps, as GpuRaycaster builds them.
    void initTable2D(const TransferFunction2D& tf, const VolumeDesc& desc) {
        double gradientMax = gradientMax2D(tf, desc);
        for (glm::vec4 e : tf.sampleTable(gradientMax))
            table2d_.push_back(
                {e.r, e.g, e.b, 1.0 - std::pow(1.0 - double(e.a), settings_.stepVoxels)});
        range_ = transferRange2D(tf, desc);
        gradientCoord_ = 1.0 / gradientMax;
    }

    /// The box-unit tetrahedron gradient at u, as br_gradient() takes it.
    glm::dvec3 gradient(glm::dvec3 u) const {
        auto sample = [&](glm::dvec3 p) { return value(p); };
        return tetrahedronGradient(sample, u, glm::dvec3(volume_.desc().dims));
    }

    /// br_classify2D(): the gradient at u as the shader takes it, then the bilinear lookup.
    glm::dvec4 classify2D(double v, glm::dvec3 u) const {
        double g = glm::length(gradient(u)) * gradientCoord_;
        if (std::isnan(g)) g = 0.0;  // a NaN neighbour: the shader's clamp() returns 0
        return lookupTable2D(table2d_, (v - range_.x) / (range_.y - range_.x), g);
    }

    /// Each region's shift from its range, as br_regionShift() computes it (adaptive_step.h).
    void initAdaptive(const RegionGrid* regions) {
        if (!regions || regions->regionSize != settings_.regionSize ||
            regions->dims != RegionGrid::dimsFor(volume_.desc().dims, settings_.regionSize))
            throw InputError(
                "the CPU reference's --adaptive-step needs the regions of the volume "
                "at the settings' region size");
        std::vector<glm::vec4> table;
        for (const glm::dvec4& e : table_) table.push_back(glm::vec4(e));
        std::vector<uint32_t> prefix = adaptivePrefix(table, settings_.adaptiveStep);
        float scale = float(1.0 / (range_.y - range_.x)),
              offset = float(-range_.x / (range_.y - range_.x));
        regions_ = regions->dims;
        shifts_.resize(regions->minMax.size());
        for (size_t r = 0; r < shifts_.size(); ++r) {
            glm::vec2 mm = regions->minMax[r];
            shifts_[r] = uint8_t(adaptiveShift(prefix, int(table.size()), mm.x * scale + offset,
                                               mm.y * scale + offset));
        }
    }
    /// The shift of the region holding box point u (clamped, as br_regionOf()).
    int shiftAt(glm::dvec3 u) const {
        glm::ivec3 r = glm::clamp(glm::ivec3(glm::floor(u / double(settings_.regionSize))),
                                  glm::ivec3(0), regions_ - 1);
        return shifts_[(size_t(r.z) * size_t(regions_.y) + size_t(r.y)) * size_t(regions_.x) +
                       size_t(r.x)];
    }

    /// Bisection between lattice samples tA and tB, as br_refineCrossing() does.
    double refineCrossing(const Ray& ray, double tA, double tB, double fA) const {
        for (int k = 0; k < shared::BR_ISO_BISECTIONS; ++k) {
            double tM = 0.5 * (tA + tB);
            double fM = value(glm::clamp(ray.o + tM * ray.d, glm::dvec3(0.0),
                                         glm::dvec3(volume_.desc().dims))) -
                        settings_.isoValue;
            if ((fM < 0.0) == (fA < 0.0))
                tA = tM, fA = fM;
            else
                tB = tM;
        }
        return 0.5 * (tA + tB);
    }

    /// The isosurface's colour at u, as br_shade() gives it: lit(), opaque.
    glm::dvec4 shade(glm::dvec3 u, glm::dvec3 dirWorld) const {
        return {lit(gradient(u), dirWorld, glm::dvec3(classify(settings_.isoValue))), 1.0};
    }

    /// Blinn-Phong of the box-unit gradient gBox with the headlight, as br_lit() does; the
    /// coefficients of br_shared.h are doubles here (BR_REAL), as the literals were.
    glm::dvec3 lit(glm::dvec3 gBox, glm::dvec3 dirWorld, glm::dvec3 albedo) const {
        glm::dvec3 g = gBox / volume_.desc().spacing;
        double len = glm::length(g);
        glm::dvec3 n = len > 0.0 ? g / len : -dirWorld;
        if (glm::dot(n, dirWorld) > 0.0) n = -n;
        glm::dvec3 l = shared::br_headlight(basis_.forward, basis_.up, basis_.right);
        glm::dvec3 half = glm::normalize(l - dirWorld);
        double diffuse = std::max(glm::dot(n, l), 0.0);
        double specular = std::pow(std::max(glm::dot(n, half), 0.0), shared::BR_SHADE_EXPONENT);
        return albedo * (shared::BR_SHADE_AMBIENT + shared::BR_SHADE_DIFFUSE * diffuse) +
               glm::dvec3(shared::BR_SHADE_SPECULAR * specular);
    }

    /// The table coordinate of value v, in [0, 1].
    double coordinate(double v) const {
        return std::clamp((v - range_.x) / (range_.y - range_.x), 0.0, 1.0);
    }

    glm::dvec4 classify(double v) const {
        double c = coordinate(v);
        int last = int(table_.size()) - 1;
        double x = c * last;
        int i = std::min(int(x), last - 1);
        double f = x - i;
        return table_[size_t(i)] * (1.0 - f) + table_[size_t(i) + 1] * f;
    }

    static void composite(glm::dvec4& acc, glm::dvec4 s) {
        double w = (1.0 - acc.a) * s.a;
        acc += glm::dvec4(w * glm::dvec3(s), w);
    }

    const VoxelSource& volume_;
    const RenderSettings& settings_;
    CameraBasis basis_;
    std::vector<glm::dvec4> table_;
    std::vector<glm::dvec4> table2d_;              ///< empty unless the settings have a 2D function
    std::optional<PreintegratedTransfer> preint_;  ///< pre-integrated DVR only
    std::vector<uint8_t> shifts_;                  ///< adaptive steps only: per region
    glm::ivec3 regions_{0};
    double gradientCoord_ = 0.0;  ///< gradient coordinate per data unit per voxel
    glm::dvec2 range_;
    glm::dvec3 eyeBox_;
    double dt_;
};

}  // namespace

void VoxelSource::corners(glm::ivec3 base, float out[8]) const {
    for (int c = 0; c < 8; ++c)
        out[c] = clampedAt(base + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
}

void DenseVoxels::corners(glm::ivec3 base, float out[8]) const {
    glm::ivec3 dims = volume_.dims();
    if (glm::any(glm::lessThan(base, glm::ivec3(0))) ||
        glm::any(glm::greaterThanEqual(base + 1, dims)))
        return VoxelSource::corners(base, out);
    size_t i = volume_.index(base.x, base.y, base.z), sy = size_t(dims.x), sz = sy * size_t(dims.y);
    const float* v = volume_.values().data();
    const size_t offsets[8] = {0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1};
    for (int c = 0; c < 8; ++c) out[c] = v[i + offsets[c]];
}

BrkLevelVoxels::BrkLevelVoxels(const BrkFile& file, int level)
    : file_(file), level_(level), desc_(file.desc(level)), layout_(file.layout(level)) {
    size_t count = layout_.brickCount();
    kinds_.resize(count), constants_.resize(count);
    for (size_t i = 0; i < count; ++i) {
        const brk::BrickRecord& r = file.record(level, i);
        kinds_[i] = r.kind, constants_[i] = r.constant;
    }
    loaded_ = std::make_unique<std::atomic<const std::vector<uint8_t>*>[]>(count);
    for (size_t i = 0; i < count; ++i) loaded_[i].store(nullptr);
}

BrkLevelVoxels::~BrkLevelVoxels() {
    for (size_t i = 0; i < kinds_.size(); ++i) delete loaded_[i].load();
}

const uint8_t* BrkLevelVoxels::payload(size_t brick) const {
    const std::vector<uint8_t>* p = loaded_[brick].load(std::memory_order_acquire);
    if (!p) {
        // Read outside the lock (bricks are read in parallel); the first to publish wins.
        auto read = std::make_unique<std::vector<uint8_t>>(file_.readBrick(level_, brick).payload);
        std::lock_guard<std::mutex> lock(loading_);
        p = loaded_[brick].load(std::memory_order_acquire);
        if (!p) {
            bricksRead_ += 1, bytesHeld_ += read->size();
            p = read.release();
            loaded_[brick].store(p, std::memory_order_release);
        }
    }
    return p->data();
}

float BrkLevelVoxels::clampedAt(glm::ivec3 p) const {
    p = glm::clamp(p, glm::ivec3(0), desc_.dims - 1);
    glm::ivec3 b = p / layout_.brickSize;
    size_t brick = layout_.brickIndex(b);
    if (kinds_[brick] != uint8_t(BrickKind::Data)) return constants_[brick];
    return decodeVoxel(desc_.type, payload(brick),
                       layout_.storedIndex(p - layout_.storedOrigin(b)));
}

void BrkLevelVoxels::corners(glm::ivec3 base, float out[8]) const {
    // With an apron of at least one voxel a Data brick stores base + 1 (clamped at the volume's
    // border, as the apron holds it) beside base: one brick serves all eight corners.
    glm::ivec3 b = glm::clamp(base, glm::ivec3(0), desc_.dims - 1) / layout_.brickSize;
    size_t brick = layout_.brickIndex(b);
    if (layout_.apron < 1 || kinds_[brick] != uint8_t(BrickKind::Data) ||
        glm::any(glm::lessThan(base, glm::ivec3(-1))) ||
        glm::any(glm::greaterThanEqual(base, desc_.dims)))
        return VoxelSource::corners(base, out);
    // base = -1 reads the low apron, which holds voxel 0; base + 1 = dims reads the high apron.
    const uint8_t* data = payload(brick);
    size_t e = size_t(layout_.storedEdge()),
           i = layout_.storedIndex(base - layout_.storedOrigin(b));
    const size_t offsets[8] = {0, 1, e, e + 1, e * e, e * e + 1, e * e + e, e * e + e + 1};
    for (int k = 0; k < 8; ++k) out[k] = decodeVoxel(desc_.type, data, i + offsets[k]);
}

double referenceSample(const DenseVolume& volume, glm::dvec3 u, Interpolation interpolation) {
    return sampleValue(DenseVoxels(volume), u, interpolation);
}

glm::dvec3 referenceGradient(const DenseVolume& volume, glm::dvec3 u, Interpolation interpolation) {
    DenseVoxels voxels(volume);
    auto sample = [&](glm::dvec3 p) { return sampleValue(voxels, p, interpolation); };
    return tetrahedronGradient(sample, u, glm::dvec3(volume.dims()));
}

Image renderReference(const DenseVolume& volume, const Camera& camera,
                      const RenderSettings& settings, const ReferenceOptions& options,
                      RenderStats* stats, std::vector<float>* depth) {
    return renderReference(DenseVoxels(volume), camera, settings, options, stats, depth);
}

Image renderReference(const VoxelSource& volume, const Camera& camera,
                      const RenderSettings& settings, const ReferenceOptions& options,
                      RenderStats* stats, std::vector<float>* depth) {
    validate(settings);
    auto start = std::chrono::steady_clock::now();
    Renderer renderer(volume, camera, settings, options.adaptiveRegions);
    Image image(settings.width, settings.height);
    int threads = options.threads > 0 ? options.threads
                                      : int(std::max(1u, std::thread::hardware_concurrency()));
    std::vector<RenderStats> perThread(static_cast<size_t>(threads));
    std::atomic<int> nextRow{0};
    std::vector<float> depthOut(size_t(settings.width) * size_t(settings.height));
    auto work = [&](int t) {
        for (int y; (y = nextRow++) < settings.height;)
            for (int x = 0; x < settings.width; ++x)
                image.at(x, y) = glm::vec4(
                    renderer.pixel(x, y, perThread[size_t(t)],
                                   depthOut[size_t(y) * size_t(settings.width) + size_t(x)]));
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
    if (depth) *depth = std::move(depthOut);
    if (stats) {
        *stats = RenderStats{};
        for (const RenderStats& p : perThread)
            stats->raysHit += p.raysHit, stats->samples += p.samples;
        stats->rays = uint64_t(settings.width) * uint64_t(settings.height);
        stats->frameMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
    }
    return image;
}

}  // namespace brickray
