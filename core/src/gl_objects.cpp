#include <brickray/core/gl.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

#include <epoxy/gl.h>

#include <brickray/core/error.h>

namespace brickray::gl {
namespace {

struct FormatInfo {
    GLenum internal, format, type;
    size_t bytes;
};

FormatInfo info(Format f) {
    switch (f) {
        case Format::R8:
            return {GL_R8, GL_RED, GL_UNSIGNED_BYTE, 1};
        case Format::R16:
            return {GL_R16, GL_RED, GL_UNSIGNED_SHORT, 2};
        case Format::R16Snorm:
            return {GL_R16_SNORM, GL_RED, GL_SHORT, 2};
        case Format::R32F:
            return {GL_R32F, GL_RED, GL_FLOAT, 4};
        case Format::R32UI:
            return {GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, 4};
        case Format::RGBA32F:
            return {GL_RGBA32F, GL_RGBA, GL_FLOAT, 16};
        case Format::R8UI:
            return {GL_R8UI, GL_RED_INTEGER, GL_UNSIGNED_BYTE, 1};
        case Format::RG32F:
            return {GL_RG32F, GL_RG, GL_FLOAT, 8};
    }
    return {GL_R8, GL_RED, GL_UNSIGNED_BYTE, 1};
}

void deleteBuffer(uint32_t n) {
    glDeleteBuffers(1, &n);
}
void deleteTexture(uint32_t n) {
    glDeleteTextures(1, &n);
}
void deleteProgram(uint32_t n) {
    glDeleteProgram(n);
}

/// Rewrites driver messages "0:L(3): error: ..." (Mesa) or "0(L) : error ..." (NVIDIA) as
/// "file:line: error: ..." by decoding L = file * kLinesPerFile + line.
/// Parses the location prefix "S:L(C):" or "S(L) :" of a driver message; returns the encoded
/// line L and leaves `rest` at the message, or returns false.
bool parseLocation(const std::string& line, size_t& encodedLine, std::string& rest) {
    size_t i = line.find_first_not_of(" \t");
    auto number = [&](size_t& value) {
        size_t start = i;
        value = 0;
        while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i])))
            value = value * 10 + size_t(line[i++] - '0');
        return i > start;
    };
    size_t source = 0;
    if (i == std::string::npos || !number(source) || i >= line.size()) return false;
    if (line[i] == ':') {  // Mesa: S:L(C): message
        ++i;
        if (!number(encodedLine)) return false;
        i = line.find("):", i);
        if (i == std::string::npos) return false;
        i += 2;
    } else if (line[i] == '(') {  // NVIDIA: S(L) : message
        ++i;
        if (!number(encodedLine) || i >= line.size() || line[i] != ')') return false;
        i = line.find(':', i);
        if (i == std::string::npos) return false;
        ++i;
    } else {
        return false;
    }
    size_t start = line.find_first_not_of(" \t", i);
    rest = start == std::string::npos ? std::string() : line.substr(start);
    return true;
}

std::string mapLog(const std::string& log, const std::vector<std::string>& names) {
    std::istringstream in(log);
    std::ostringstream out;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        size_t encoded = 0;
        std::string message;
        if (parseLocation(line, encoded, message)) {
            size_t file = encoded / kLinesPerFile;
            std::string name =
                file < names.size() ? names[file] : "<source " + std::to_string(file) + ">";
            out << name << ":" << encoded % kLinesPerFile << ": " << message << "\n";
        } else {
            out << (names.empty() ? "<shader>" : names[0]) << ": " << line << "\n";
        }
    }
    std::string s = out.str();
    if (!s.empty()) s.pop_back();
    return s;
}

}  // namespace

size_t formatSize(Format format) {
    return info(format).bytes;
}

void finish() {
    glFinish();
}

void copyTexture(const Texture& src, const Texture& dst, glm::ivec3 o) {
    glm::ivec3 n = src.size();
    GLenum target = n.z == 0 ? GL_TEXTURE_2D : GL_TEXTURE_3D;
    glCopyImageSubData(src.name(), target, 0, 0, 0, 0, dst.name(), target, 0, o.x, o.y, o.z, n.x,
                       n.y, std::max(n.z, 1));
}

int max3DTextureSize() {
    GLint n = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &n);
    return n;
}

bool hasExtension(const char* name) {
    return epoxy_has_gl_extension(name);
}

size_t maxStorageBlockBytes() {
    GLint64 n = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &n);
    return size_t(n);
}

namespace {
/// Textures at least this large have their allocation checked (every brick pool of a real
/// budget; no per-frame image).
constexpr size_t kCheckedTextureBytes = size_t(64) << 20;
}  // namespace

size_t maxTextureBytes() {
    const char* mib = std::getenv("BRICKRAY_MAX_TEXTURE_MIB");
    if (mib && *mib) {
        char* end = nullptr;
        double v = std::strtod(mib, &end);
        if (end == mib || *end != 0 || !(v > 0.0) || v > 1e9)
            throw GlError("BRICKRAY_MAX_TEXTURE_MIB='" + std::string(mib) +
                          "': expected a positive number of MiB");
        return size_t(v * double(1 << 20));
    }
    return std::numeric_limits<size_t>::max();
}

Handle& Handle::operator=(Handle&& o) noexcept {
    if (this != &o) {
        reset();
        name_ = o.name_;
        deleter_ = o.deleter_;
        o.name_ = 0;
    }
    return *this;
}

void Handle::reset() {
    if (name_ && deleter_) deleter_(name_);
    name_ = 0;
}

Buffer::Buffer(size_t bytes, const void* data) : bytes_(bytes) {
    GLuint n = 0;
    glCreateBuffers(1, &n);
    handle_ = Handle(n, deleteBuffer);
    glNamedBufferStorage(n, GLsizeiptr(bytes), data, GL_DYNAMIC_STORAGE_BIT);
    if (!data) clear();
}

void Buffer::upload(size_t offset, size_t bytes, const void* data) {
    BR_CHECK_LE(offset + bytes, bytes_);
    glNamedBufferSubData(handle_.name(), GLintptr(offset), GLsizeiptr(bytes), data);
}

void Buffer::download(size_t offset, size_t bytes, void* data) const {
    BR_CHECK_LE(offset + bytes, bytes_);
    glGetNamedBufferSubData(handle_.name(), GLintptr(offset), GLsizeiptr(bytes), data);
}

void Buffer::clear() {
    glClearNamedBufferData(handle_.name(), GL_R8UI, GL_RED_INTEGER, GL_UNSIGNED_BYTE, nullptr);
}

void Buffer::bindStorage(uint32_t binding) const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, handle_.name());
}
void Buffer::bindUniform(uint32_t binding) const {
    glBindBufferBase(GL_UNIFORM_BUFFER, binding, handle_.name());
}

Texture::Texture(glm::ivec3 size, Format format, bool linearFilter) : size_(size), format_(format) {
    BR_CHECK(size.x > 0 && size.y > 0 && size.z >= 0);
    // Large allocations are the ones drivers refuse: an error still pending from earlier must not
    // be taken for this one's (small textures skip the check, and its read-back stall).
    const bool large = bytes() >= kCheckedTextureBytes;
    if (large)
        while (glGetError() != GL_NO_ERROR) {
        }
    GLuint n = 0;
    glCreateTextures(size.z == 0 ? GL_TEXTURE_2D : GL_TEXTURE_3D, 1, &n);
    handle_ = Handle(n, deleteTexture);
    FormatInfo fi = info(format);
    if (size.z == 0)
        glTextureStorage2D(n, 1, fi.internal, size.x, size.y);
    else
        glTextureStorage3D(n, 1, fi.internal, size.x, size.y, size.z);
    bool integer = format == Format::R32UI || format == Format::R8UI;
    GLint filter = linearFilter && !integer ? GL_LINEAR : GL_NEAREST;
    glTextureParameteri(n, GL_TEXTURE_MIN_FILTER, filter);
    glTextureParameteri(n, GL_TEXTURE_MAG_FILTER, filter);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(n, wrap, GL_CLAMP_TO_EDGE);
    checkAllocated(large);
}

void Texture::checkAllocated(bool large) {
    auto fail = [&](const char* why) {
        char text[160];
        std::snprintf(text, sizeof text, "could not allocate a %dx%dx%d texture of %.1f MiB (%s)",
                      size_.x, size_.y, std::max(size_.z, 1), double(bytes()) / double(1 << 20),
                      why);
        throw GlError(text);
    };
    if (bytes() > maxTextureBytes()) fail("over BRICKRAY_MAX_TEXTURE_MIB");
    if (!large) return;
    if (glGetError() == GL_OUT_OF_MEMORY) fail("GL_OUT_OF_MEMORY");
    // The last texel, written and read back: a storage that did not take reads back nothing.
    FormatInfo fi = info(format_);
    const size_t texel = fi.bytes;
    std::array<uint8_t, 16> pattern{}, back{};
    for (size_t i = 0; i < texel; ++i) pattern[i] = uint8_t(0x5A + 17 * i);
    glm::ivec3 last = glm::max(size_ - 1, glm::ivec3(0));
    upload(last, glm::ivec3(1), pattern.data());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureSubImage(handle_.name(), 0, last.x, last.y, last.z, 1, 1, 1, fi.format, fi.type,
                         GLsizei(back.size()), back.data());
    if (glGetError() == GL_OUT_OF_MEMORY || std::memcmp(pattern.data(), back.data(), texel) != 0)
        fail("the driver did not keep its storage");
    std::array<uint8_t, 16> zero{};
    upload(last, glm::ivec3(1),
           zero.data());  // storage starts undefined; leave zeros, not a pattern
}

size_t Texture::bytes() const {
    return size_t(size_.x) * size_t(size_.y) * size_t(std::max(size_.z, 1)) * formatSize(format_);
}

void Texture::upload(glm::ivec3 offset, glm::ivec3 extent, const void* data) {
    FormatInfo fi = info(format_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (size_.z == 0)
        glTextureSubImage2D(handle_.name(), 0, offset.x, offset.y, extent.x, extent.y, fi.format,
                            fi.type, data);
    else
        glTextureSubImage3D(handle_.name(), 0, offset.x, offset.y, offset.z, extent.x, extent.y,
                            extent.z, fi.format, fi.type, data);
}

void Texture::download(void* data, size_t bytes) const {
    FormatInfo fi = info(format_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(handle_.name(), 0, fi.format, fi.type, GLsizei(bytes), data);
}

void Texture::download(glm::ivec3 offset, glm::ivec3 extent, void* data, size_t bytes) const {
    FormatInfo fi = info(format_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureSubImage(handle_.name(), 0, offset.x, offset.y, size_.z == 0 ? 0 : offset.z,
                         extent.x, extent.y, size_.z == 0 ? 1 : extent.z, fi.format, fi.type,
                         GLsizei(bytes), data);
}

void Texture::bindSampler(uint32_t unit) const {
    glBindTextureUnit(unit, handle_.name());
}

void Texture::bindImage(uint32_t unit, bool write) const {
    glBindImageTexture(unit, handle_.name(), 0, size_.z > 0 ? GL_TRUE : GL_FALSE, 0,
                       write ? GL_READ_WRITE : GL_READ_ONLY, info(format_).internal);
}

ComputeProgram::ComputeProgram(const std::string& source, const std::vector<std::string>& names) {
    GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0, length = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    if (!ok) {
        glDeleteShader(shader);
        throw ShaderError(mapLog(log.c_str(), names));
    }
    GLuint program = glCreateProgram();
    handle_ = Handle(program, deleteProgram);
    glAttachShader(program, shader);
    glLinkProgram(program);
    glDeleteShader(shader);
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
        log.assign(size_t(std::max(length, 1)), '\0');
        glGetProgramInfoLog(program, length, nullptr, log.data());
        throw ShaderError((names.empty() ? std::string("<shader>") : names[0]) +
                          ": link failed: " + log.c_str());
    }
}

void ComputeProgram::setUniform(const char* name, glm::ivec4 v) const {
    glProgramUniform4i(handle_.name(), glGetUniformLocation(handle_.name(), name), v.x, v.y, v.z,
                       v.w);
}

void ComputeProgram::setUniform(const char* name, glm::vec4 v) const {
    glProgramUniform4f(handle_.name(), glGetUniformLocation(handle_.name(), name), v.x, v.y, v.z,
                       v.w);
}

void ComputeProgram::use() const {
    glUseProgram(handle_.name());
}

void ComputeProgram::dispatch(glm::uvec3 groups) const {
    glUseProgram(handle_.name());
    glDispatchCompute(groups.x, groups.y, groups.z);
    glMemoryBarrier(GL_ALL_BARRIER_BITS);
}

}  // namespace brickray::gl
