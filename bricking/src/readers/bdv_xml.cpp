/// @file bdv_xml.cpp
/// BigDataViewer XML: a small XML reader (elements, attributes, character data, comments,
/// CDATA; no DTDs, which SpimData files do not use) and what SpimData says of the views.
///
/// A view's transform is its ViewRegistration's list of ViewTransforms composed as BDV does
/// (ViewRegistration.updateModel: the first listed is applied last), each "m00 m01 m02 m03 m10
/// ... m23" row by row, mapping the voxel index (centres at whole numbers) to world.
#include "bdv_xml.h"

#include <cctype>
#include <filesystem>
#include <string_view>
#include <utility>

#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

constexpr uint64_t kMaxXmlBytes = uint64_t(64) << 20;
constexpr int kMaxXmlDepth = 64;

struct XmlElement {
    std::string name;
    std::vector<std::pair<std::string, std::string>> attributes;
    std::string text;  ///< the character data directly inside, entities decoded
    std::vector<XmlElement> children;

    const XmlElement* child(std::string_view wanted) const {
        for (const XmlElement& c : children)
            if (c.name == wanted) return &c;
        return nullptr;
    }
    std::vector<const XmlElement*> all(std::string_view wanted) const {
        std::vector<const XmlElement*> found;
        for (const XmlElement& c : children)
            if (c.name == wanted) found.push_back(&c);
        return found;
    }
    const std::string* attribute(std::string_view wanted) const {
        for (const auto& [key, value] : attributes)
            if (key == wanted) return &value;
        return nullptr;
    }
};

/// Recursive descent over the text, failing with the byte offset of the problem.
class XmlParser {
  public:
    XmlParser(const std::string& path, std::string_view text) : path_(path), text_(text) {}

    XmlElement document() {
        skipMisc();
        XmlElement root = element(0);
        skipMisc();
        if (pos_ != text_.size()) fail("content after the root element");
        return root;
    }

  private:
    [[noreturn]] void fail(const std::string& what) const {
        throw IoError(path_, "XML: " + what + " at byte " + std::to_string(pos_));
    }
    bool startsWith(std::string_view prefix) const {
        return text_.substr(pos_).starts_with(prefix);
    }
    void skipSpace() {
        while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    }
    void skipPast(std::string_view end) {
        const size_t at = text_.find(end, pos_);
        if (at == std::string_view::npos) fail("no " + std::string(end) + " to end a markup");
        pos_ = at + end.size();
    }
    /// Whitespace, comments, processing instructions and a DOCTYPE (without an internal subset)
    /// outside the root element.
    void skipMisc() {
        for (;;) {
            skipSpace();
            if (startsWith("<!--"))
                skipPast("-->");
            else if (startsWith("<?"))
                skipPast("?>");
            else if (startsWith("<!DOCTYPE"))
                skipPast(">");
            else
                return;
        }
    }
    std::string name() {
        const size_t begin = pos_;
        auto isNameChar = [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' ||
                   c == '-' || c == '.';
        };
        while (pos_ < text_.size() && isNameChar(text_[pos_])) ++pos_;
        if (pos_ == begin) fail("expected a name");
        return std::string(text_.substr(begin, pos_ - begin));
    }
    std::string decode(std::string_view raw) const {
        std::string out;
        for (size_t i = 0; i < raw.size(); ++i) {
            if (raw[i] != '&') {
                out += raw[i];
                continue;
            }
            const size_t semicolon = raw.find(';', i);
            if (semicolon == std::string_view::npos) fail("an entity without its ';'");
            const std::string_view entity = raw.substr(i + 1, semicolon - i - 1);
            const std::pair<std::string_view, char> named[] = {
                {"lt", '<'}, {"gt", '>'}, {"amp", '&'}, {"quot", '"'}, {"apos", '\''}};
            bool known = false;
            for (const auto& [key, c] : named)
                if (entity == key) out += c, known = true;
            // Character references: kept where ASCII (numbers and names need no more).
            if (!known && entity.starts_with('#')) out += '?', known = true;
            if (!known) fail("unknown entity &" + printable(entity) + ";");
            i = semicolon;
        }
        return out;
    }
    void attributes(XmlElement& e) {
        std::string key = name();
        skipSpace();
        if (!startsWith("=")) fail("expected '=' after attribute " + key);
        ++pos_;
        skipSpace();
        if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\''))
            fail("expected a quoted value for attribute " + key);
        const char quote = text_[pos_++];
        const size_t end = text_.find(quote, pos_);
        if (end == std::string_view::npos) fail("unterminated value of attribute " + key);
        e.attributes.emplace_back(std::move(key), decode(text_.substr(pos_, end - pos_)));
        pos_ = end + 1;
    }
    XmlElement element(int depth) {
        if (depth > kMaxXmlDepth) fail("elements nested deeper than 64");
        if (!startsWith("<")) fail("expected an element");
        ++pos_;
        XmlElement e;
        e.name = name();
        for (;;) {
            skipSpace();
            if (startsWith("/>")) {
                pos_ += 2;
                return e;
            }
            if (startsWith(">")) break;
            attributes(e);
        }
        ++pos_;
        for (;;) {
            const size_t open = text_.find('<', pos_);
            if (open == std::string_view::npos) fail("<" + e.name + "> is not closed");
            e.text += decode(text_.substr(pos_, open - pos_));
            pos_ = open;
            if (startsWith("</")) {
                pos_ += 2;
                if (name() != e.name) fail("a closing tag that does not close <" + e.name + ">");
                skipSpace();
                if (!startsWith(">")) fail("expected '>'");
                ++pos_;
                return e;
            }
            if (startsWith("<!--")) {
                skipPast("-->");
            } else if (startsWith("<![CDATA[")) {
                const size_t begin = pos_ + 9;
                skipPast("]]>");
                e.text += text_.substr(begin, pos_ - 3 - begin);
            } else if (startsWith("<?")) {
                skipPast("?>");
            } else {
                e.children.push_back(element(depth + 1));
            }
        }
    }

    const std::string& path_;
    std::string_view text_;
    size_t pos_ = 0;
};

/// The text of child `name` of `e`, trimmed; IoError naming `where` when there is none.
std::string childText(const std::string& path, const XmlElement& e, std::string_view name,
                      const std::string& where) {
    const XmlElement* c = e.child(name);
    if (!c) throw IoError(path, where + " has no <" + std::string(name) + ">");
    return std::string(trim(c->text));
}

/// `count` numbers of a text; IoError naming `what` otherwise.
std::vector<double> numbers(const std::string& path, const std::string& text, size_t count,
                            const std::string& what) {
    std::vector<std::string> words = splitWords(text);
    if (words.size() != count)
        throw IoError(
            path, what + " '" + printable(text) + "' needs " + std::to_string(count) + " numbers");
    std::vector<double> values;
    for (const std::string& word : words) values.push_back(parseReal(path, what, word));
    return values;
}

/// The first time point and how many there are: `<Timepoints type="range">` (first, last),
/// "list" (Timepoint ids) or "pattern" (its first number).
std::pair<int, int> timepoints(const std::string& path, const XmlElement* list) {
    if (!list) return {0, 1};
    const std::string* type = list->attribute("type");
    if (type && *type == "range") {
        const int64_t first =
            parseInteger(path, "Timepoints first", childText(path, *list, "first", "Timepoints"));
        const int64_t last =
            parseInteger(path, "Timepoints last", childText(path, *list, "last", "Timepoints"));
        if (first < 0 || last < first || last > 99999)
            throw IoError(path, "bad Timepoints range " + std::to_string(first) + ".." +
                                    std::to_string(last));
        return {int(first), int(last - first + 1)};
    }
    if (type && *type == "list") {
        std::vector<const XmlElement*> points = list->all("Timepoint");
        if (points.empty()) return {0, 1};
        const int64_t first =
            parseInteger(path, "Timepoint id", childText(path, *points[0], "id", "Timepoint"));
        if (first < 0 || first > 99999)
            throw IoError(path, "bad Timepoint id " + std::to_string(first));
        return {int(first), int(points.size())};
    }
    if (const XmlElement* pattern = list->child("integerpattern")) {
        std::string text(trim(pattern->text));
        size_t digits = 0;
        while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits])))
            ++digits;
        if (digits > 0 && digits <= 5)
            return {int(parseInteger(path, "integerpattern", text.substr(0, digits))), 1};
    }
    return {0, 1};
}

BdvSetup readSetup(const std::string& path, const XmlElement& e) {
    BdvSetup setup;
    const int64_t id = parseInteger(path, "ViewSetup id", childText(path, e, "id", "ViewSetup"));
    if (id < 0 || id > 99999)
        throw IoError(path, "ViewSetup id " + std::to_string(id) + " is not in 0..99999");
    setup.id = int(id);
    if (const XmlElement* name = e.child("name")) setup.name = std::string(trim(name->text));
    if (const XmlElement* size = e.child("size")) {
        std::vector<double> xyz = numbers(path, size->text, 3, "ViewSetup size");
        setup.size = glm::ivec3(int(xyz[0]), int(xyz[1]), int(xyz[2]));
    }
    const XmlElement* voxel = e.child("voxelSize");
    if (const XmlElement* size = voxel ? voxel->child("size") : nullptr) {
        std::vector<double> xyz = numbers(path, size->text, 3, "voxelSize size");
        for (int a = 0; a < 3; ++a) setup.axes[a][a] = xyz[size_t(a)];
    }
    return setup;
}

/// Composes the ViewTransforms of `registration` into `setup` (the first listed applied last).
void readRegistration(const std::string& path, const XmlElement& registration, BdvSetup& setup) {
    glm::dmat3 axes(1.0);
    glm::dvec3 translation(0.0);
    for (const XmlElement* transform : registration.all("ViewTransform")) {
        const std::string* type = transform->attribute("type");
        if (type && *type != "affine")
            throw IoError(path,
                          "ViewTransform type '" + printable(*type) + "' not supported (affine)");
        std::vector<double> m =
            numbers(path, childText(path, *transform, "affine", "ViewTransform"), 12,
                    "ViewTransform affine");
        glm::dmat3 a;
        glm::dvec3 t;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) a[c][r] = m[size_t(r * 4 + c)];
            t[r] = m[size_t(r * 4 + 3)];
        }
        translation += axes * t;
        axes = axes * a;
    }
    setup.axes = axes;
    setup.translation = translation;
    setup.registered = true;
}

}  // namespace

BdvXml readBdvXml(const std::string& path) {
    requireFile(path);
    const uint64_t bytes = fileSize(path);
    if (bytes > kMaxXmlBytes)
        throw IoError(path,
                      "BigDataViewer XML of " + std::to_string(bytes) + " bytes: more than 64 MiB");
    const std::string text = readHead(path, size_t(bytes), false);
    const XmlElement root = XmlParser(path, text).document();
    if (root.name != "SpimData")
        throw IoError(path, "not a BigDataViewer file: the root element is <" +
                                printable(root.name) + ">, not <SpimData>");
    const XmlElement* sequence = root.child("SequenceDescription");
    const XmlElement* loader = sequence ? sequence->child("ImageLoader") : nullptr;
    if (!loader) throw IoError(path, "BigDataViewer XML has no SequenceDescription/ImageLoader");
    const std::string* format = loader->attribute("format");
    if (!format || *format != "bdv.hdf5")
        throw IoError(path, "BigDataViewer image loader '" + printable(format ? *format : "") +
                                "' not supported (bdv.hdf5)");
    BdvXml xml;
    // The HDF5 file, relative to BasePath, itself relative to the XML's folder.
    std::string base = parentFolder(path);
    if (const XmlElement* basePath = root.child("BasePath"))
        if (!trim(basePath->text).empty())
            base = resolveRelative(base, std::string(trim(basePath->text)));
    const std::string file = childText(path, *loader, "hdf5", "ImageLoader");
    if (file.empty()) throw IoError(path, "BigDataViewer XML names no hdf5 file");
    xml.hdf5Path = std::filesystem::path(resolveRelative(base, file)).lexically_normal().string();
    std::tie(xml.timepoint, xml.timepoints) = timepoints(path, sequence->child("Timepoints"));

    const XmlElement* setups = sequence->child("ViewSetups");
    for (const XmlElement* e : setups ? setups->all("ViewSetup") : std::vector<const XmlElement*>())
        xml.setups.push_back(readSetup(path, *e));
    if (xml.setups.empty()) throw IoError(path, "BigDataViewer XML has no ViewSetup");
    const XmlElement* registrations = root.child("ViewRegistrations");
    for (const XmlElement* r : registrations ? registrations->all("ViewRegistration")
                                             : std::vector<const XmlElement*>()) {
        const std::string* timepoint = r->attribute("timepoint");
        const std::string* setup = r->attribute("setup");
        if (!timepoint || !setup ||
            parseInteger(path, "ViewRegistration timepoint", *timepoint) != xml.timepoint)
            continue;
        const int64_t id = parseInteger(path, "ViewRegistration setup", *setup);
        for (BdvSetup& s : xml.setups)
            if (s.id == id) readRegistration(path, *r, s);
    }
    return xml;
}

}  // namespace brickray::readers
