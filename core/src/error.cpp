#include <brickray/core/error.h>

#include <cstdio>
#include <cstdlib>

namespace brickray {

std::string printable(std::string_view text, size_t maxChars) {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    for (const char& c : text) {
        const auto byte = static_cast<unsigned char>(c);
        const char* named = c == '\n' ? "\\n" : c == '\r' ? "\\r" : c == '\t' ? "\\t" : nullptr;
        const char hex[] = {'\\', 'x', kHex[byte >> 4], kHex[byte & 15]};
        std::string_view piece = named                         ? std::string_view(named)
                                 : byte < 0x20 || byte >= 0x7f ? std::string_view(hex, 4)
                                                               : std::string_view(&c, 1);
        // Cut before an escape would cross the cap, never inside it.
        if (out.size() + piece.size() > maxChars) return out + "...";
        out += piece;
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
