#include <brickray/core/error.h>

#include <cstdio>
#include <cstdlib>

namespace brickray {

namespace {

/// The length of the well-formed UTF-8 sequence that starts `text` (RFC 3629: no overlong
/// forms, no surrogates, nothing past U+10FFFF), or 0 if there is none or it encodes a C1
/// control (U+0080 to U+009F), which a terminal may act on.
size_t utf8Length(std::string_view text) {
    const auto at = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
    const unsigned char lead = at(0);
    size_t length = lead >= 0xc2 && lead <= 0xdf   ? 2
                    : lead >= 0xe0 && lead <= 0xef ? 3
                    : lead >= 0xf0 && lead <= 0xf4 ? 4
                                                   : 0;
    if (length == 0 || text.size() < length) return 0;
    for (size_t i = 1; i < length; ++i)
        if ((at(i) & 0xc0) != 0x80) return 0;
    const unsigned char second = at(1);
    if (lead == 0xc2 && second < 0xa0) return 0;   // C1 controls
    if (lead == 0xe0 && second < 0xa0) return 0;   // overlong
    if (lead == 0xed && second >= 0xa0) return 0;  // surrogates
    if (lead == 0xf0 && second < 0x90) return 0;   // overlong
    if (lead == 0xf4 && second >= 0x90) return 0;  // past U+10FFFF
    return length;
}

}  // namespace

std::string printable(std::string_view text, size_t maxChars) {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    for (size_t i = 0; i < text.size();) {
        const char c = text[i];
        const auto byte = static_cast<unsigned char>(c);
        const char* named = c == '\n' ? "\\n" : c == '\r' ? "\\r" : c == '\t' ? "\\t" : nullptr;
        const char hex[] = {'\\', 'x', kHex[byte >> 4], kHex[byte & 15]};
        const size_t utf8 = byte >= 0x80 ? utf8Length(text.substr(i)) : 0;
        std::string_view piece = named                         ? std::string_view(named)
                                 : utf8 > 0                    ? text.substr(i, utf8)
                                 : byte < 0x20 || byte >= 0x7f ? std::string_view(hex, 4)
                                                               : text.substr(i, 1);
        // Cut before an escape or a character would cross the cap, never inside it.
        if (out.size() + piece.size() > maxChars) return out + "...";
        out += piece;
        i += utf8 > 0 ? utf8 : 1;
    }
    return out;
}

}  // namespace brickray

namespace brickray::detail {

void checkFailed(const char* file, int line, const std::string& message) {
    std::fprintf(stderr, "%s:%d: %s\n", file, line, message.c_str());
    std::fflush(stderr);
    std::abort();
}

}  // namespace brickray::detail
