// Radiance HDR (RGBE) decoding with strict bounds. Debian's stb_image loops forever on some
// truncated files (found in issue 12), so shade reads the format itself: the header lines, the
// resolution line, then each scanline flat, in the old run-length form, or in the adaptive
// run-length form of Ward's `freadcolrs` (one run-length encoded plane per channel).
#include "radiance_hdr.h"

#include <cmath>
#include <cstdio>

namespace shade::detail {

namespace {

class Decoder {
  public:
    Decoder(std::string_view bytes, const std::string& name) : m_b(bytes), m_name(name) {}

    [[noreturn]] void fail(const std::string& what) const { throw InputError(Diagnostic{m_name, 0, 0, what}); }
    bool at_end() const { return m_i >= m_b.size(); }
    unsigned char byte() {
        if (m_i >= m_b.size()) fail("truncated Radiance HDR data");
        return static_cast<unsigned char>(m_b[m_i++]);
    }
    std::string_view line() {
        const std::size_t end = m_b.find('\n', m_i);
        if (end == std::string_view::npos || end - m_i > 4096) fail("truncated or malformed Radiance HDR header");
        const std::string_view l = m_b.substr(m_i, end - m_i);
        m_i = end + 1;
        return l;
    }
    std::size_t left() const { return m_b.size() - m_i; }

  private:
    std::string_view m_b;
    const std::string& m_name;
    std::size_t m_i = 0;
};

// RGBE to linear float, as the format defines it: mantissas scaled by 2^(e - 136).
Rgb from_rgbe(const unsigned char* p) {
    if (p[3] == 0) return {0, 0, 0};
    const float f = std::ldexp(1.0f, static_cast<int>(p[3]) - (128 + 8));
    return {p[0] * f, p[1] * f, p[2] * f};
}

} // namespace

RadianceImage decode_radiance_hdr(std::string_view bytes, const std::string& name, int max_width, int max_height) {
    Decoder d(bytes, name);
    const std::string_view magic = d.line();
    if (magic != "#?RADIANCE" && magic != "#?RGBE") d.fail("not a Radiance HDR file (expected '#?RADIANCE')");
    for (int lines = 0;; ++lines) {
        if (lines > 1024) d.fail("the Radiance HDR header has no end");
        const std::string_view l = d.line();
        if (l.empty()) break;
        if (l.substr(0, 7) == "FORMAT=" && l != "FORMAT=32-bit_rle_rgbe")
            d.fail("unsupported Radiance HDR format '" + std::string(l.substr(7)) + "' (expected 32-bit_rle_rgbe)");
    }
    const std::string res(d.line());
    long h = 0, w = 0;
    char tail = 0;
    if (std::sscanf(res.c_str(), "-Y %ld +X %ld%c", &h, &w, &tail) != 2)
        d.fail("unsupported Radiance HDR resolution line '" + res + "' (expected '-Y H +X W')");
    if (w <= 0 || h <= 0) d.fail("the Radiance HDR image is empty");
    if (w > max_width || h > max_height)
        d.fail("image of " + std::to_string(w) + " x " + std::to_string(h) + " is too large (at most " +
               std::to_string(max_width) + " x " + std::to_string(max_height) + ")");
    RadianceImage img;
    img.width = static_cast<int>(w);
    img.height = static_cast<int>(h);
    std::vector<unsigned char> row(static_cast<std::size_t>(w) * 4);
    for (long y = 0; y < h; ++y) {
        // Every encoding needs at least 4 bytes per row (adaptive) or per pixel run: a file too
        // short for the rows left ends here, before anything else is allocated.
        if (d.left() < static_cast<std::size_t>(h - y) * 4) d.fail("truncated Radiance HDR data");
        unsigned char first[4];
        for (unsigned char& b : first) b = d.byte();
        const bool adaptive = w >= 8 && w < 0x8000 && first[0] == 2 && first[1] == 2 && !(first[2] & 0x80);
        if (adaptive) {
            if ((first[2] << 8 | first[3]) != w) d.fail("a Radiance HDR scanline has the wrong width");
            for (int c = 0; c < 4; ++c)
                for (long x = 0; x < w;) {
                    unsigned count = d.byte();
                    if (count > 128) { // a run of one value
                        count -= 128;
                        if (count > static_cast<unsigned long>(w - x))
                            d.fail("a Radiance HDR run overflows its scanline");
                        const unsigned char v = d.byte();
                        for (unsigned k = 0; k < count; ++k) row[4 * (x++) + c] = v;
                    } else { // literal values
                        if (count == 0 || count > static_cast<unsigned long>(w - x))
                            d.fail("a Radiance HDR run overflows its scanline");
                        for (unsigned k = 0; k < count; ++k) row[4 * (x++) + c] = d.byte();
                    }
                }
        } else { // flat pixels, with the old repeat code (1, 1, 1, n << shift)
            if (first[0] == 1 && first[1] == 1 && first[2] == 1)
                d.fail("a Radiance HDR repeat code with nothing to repeat");
            std::copy(first, first + 4, row.begin());
            int shift = 0;
            for (long x = 1; x < w;) {
                unsigned char p[4];
                for (unsigned char& b : p) b = d.byte();
                if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
                    const unsigned long count = static_cast<unsigned long>(p[3]) << shift;
                    if (shift > 16 || count > static_cast<unsigned long>(w - x))
                        d.fail("a Radiance HDR run overflows its scanline");
                    for (unsigned long k = 0; k < count; ++k, ++x)
                        std::copy(&row[4 * (x - 1)], &row[4 * (x - 1)] + 4, &row[4 * x]);
                    shift += 8;
                } else {
                    std::copy(p, p + 4, &row[4 * x]);
                    ++x;
                    shift = 0;
                }
            }
        }
        for (long x = 0; x < w; ++x) img.pixels.push_back(from_rgbe(&row[4 * x]));
    }
    return img;
}

} // namespace shade::detail
