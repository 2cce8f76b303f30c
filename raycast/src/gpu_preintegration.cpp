#include <brickray/raycast/gpu_preintegration.h>

#include <chrono>

#include <br_shared.h>

namespace brickray {

GpuPreintegration::GpuPreintegration(const ShaderLibrary& shaders)
    : prefixProgram_(shaders.compute("preintegrate.comp", {{"BR_PREINT_PASS", "0"}})),
      tableProgram_(shaders.compute("preintegrate.comp", {{"BR_PREINT_PASS", "1"}})) {}

size_t GpuPreintegration::bytes(int tableSize) {
    size_t n = size_t(tableSize);
    return n * n * sizeof(glm::vec4) + n * sizeof(glm::dvec4) + n * sizeof(glm::vec4);
}

double GpuPreintegration::ensure(const std::vector<glm::vec4>& table, double stepVoxels) {
    if (size_ > 0 && stepVoxels == lastStep_ && table == lastTable_) return 0.0;
    auto start = std::chrono::steady_clock::now();
    int n = int(table.size());
    if (n != size_) {
        input_ = gl::Buffer(size_t(n) * sizeof(glm::vec4));
        prefix_ = gl::Buffer(size_t(n) * sizeof(glm::dvec4));
        table_ = gl::Buffer(size_t(n) * size_t(n) * sizeof(glm::vec4));
    }
    input_.upload(0, table.size() * sizeof(glm::vec4), table.data());
    input_.bindStorage(shared::BR_BIND_TF);
    prefix_.bindStorage(shared::BR_BIND_PREINT_PREFIX);
    table_.bindStorage(shared::BR_BIND_PREINT);
    glm::vec4 build(float(stepVoxels), float(n), 0.0f, 0.0f);
    prefixProgram_.setUniform("br_build", build);
    prefixProgram_.dispatch({1, 1, 1});
    tableProgram_.setUniform("br_build", build);
    unsigned groups =
        (unsigned(n) + unsigned(shared::BR_PREINT_GROUP) - 1) / unsigned(shared::BR_PREINT_GROUP);
    tableProgram_.dispatch({groups, groups, 1});
    gl::finish();
    lastTable_ = table, lastStep_ = stepVoxels, size_ = n;
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

std::vector<glm::vec4> GpuPreintegration::download() const {
    std::vector<glm::vec4> out(table_.size() / sizeof(glm::vec4));
    table_.download(0, table_.size(), out.data());
    return out;
}

}  // namespace brickray
