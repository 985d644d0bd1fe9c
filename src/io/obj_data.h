// What the OBJ geometry readers produce (src/io/obj.cpp, src/io/obj_fast.cpp): attribute
// arrays and triangle corners by index, grouped by material. Internal to the library.
#pragma once

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/huge_pages.h"
#include "shade/geometry.h"
#include "shade/io.h"

namespace shade::obj {

namespace detail {

inline constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

inline constexpr float kPow10f[11] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f};

inline bool is_digit(char c) { return static_cast<unsigned char>(c - '0') < 10; }

inline constexpr std::uint64_t kPow10u[9] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};

/// Reads the decimal digits at `p` onto `v` (v = 10 v + digit for each, modulo 2^64) up to the
/// first non-digit or `end`: where they stop. Eight bytes at a time while eight are left, in one
/// 64-bit word (byte 0 the first in memory): the first non-digit is the lowest byte that
/// subtracting '0' or adding 0x46 sends past 0x7F (the borrows and carries only move upwards,
/// from non-digits), and the digits before it are combined in three multiplications (pairs,
/// quads, then eight).
inline const char* read_digits(const char* p, const char* end, std::uint64_t& v) {
    static_assert(std::endian::native == std::endian::little, "byte 0 of the word is the first in memory");
    while (end - p >= 8) {
        std::uint64_t x;
        std::memcpy(&x, p, 8);
        const std::uint64_t d = x - 0x3030303030303030u;
        const std::uint64_t non = (d | (x + 0x4646464646464646u)) & 0x8080808080808080u;
        const int n = non ? std::countr_zero(non) / 8 : 8;
        if (n == 0) return p;
        std::uint64_t t = d << (8 * (8 - n)); // the n digits in the top bytes, leading zeros below
        t = (t * 10 + (t >> 8)) & 0x00FF00FF00FF00FFu;
        t = (t * 100 + (t >> 16)) & 0x0000FFFF0000FFFFu;
        t = (t * 10000 + (t >> 32)) & 0xFFFFFFFFu;
        v = v * kPow10u[n] + t;
        p += n;
        if (n < 8) return p;
    }
    while (p != end && is_digit(*p)) v = v * 10 + static_cast<unsigned>(*p++ - '0');
    return p;
}

} // namespace detail

/// The common decimal forms of a number, `[-]digits[.digits][(e|E)[+|-]digits]`, read from `p`
/// up to the first character that cannot continue it: where it stopped, or nullptr when the
/// number is not one this path decides exactly (then from_chars must). The value is the
/// correctly rounded float, as from_chars gives it (Clinger 1990, "How to read floating point
/// numbers accurately"). A significand up to 2^24 and a power of ten up to 10^10 are exact
/// floats: one float multiplication or division rounds the decimal value once. Otherwise a
/// significand of at most 19 digits below 2^53 and a power of ten up to 10^22 are exact doubles:
/// one double operation rounds the value once to the nearest double, and rounding that to float
/// gives the float nearest to the decimal value unless the double lies exactly halfway between
/// two floats (the halfway points are doubles, and rounding is monotonic); that case, subnormal
/// results and anything longer go to from_chars. tests/test_obj.cpp compares the two on
/// millions of strings.
inline const char* parse_float_prefix(const char* p, const char* end, float& out) {
    const bool negative = p != end && *p == '-';
    p += negative;
    std::uint64_t m = 0;
    const char* const first = p;
    p = detail::read_digits(p, end, m);
    long digits = p - first, fraction = 0;
    if (p != end && *p == '.') {
        const char* const f = ++p;
        p = detail::read_digits(p, end, m);
        fraction = p - f;
        digits += fraction;
    }
    if (digits == 0 || digits > 19) return nullptr;
    long e = 0;
    if (p != end && (*p == 'e' || *p == 'E')) {
        ++p;
        const bool minus = p != end && *p == '-';
        p += p != end && (*p == '-' || *p == '+');
        const char* const s = p;
        while (p != end && detail::is_digit(*p) && p - s < 4) e = e * 10 + (*p++ - '0');
        if (p == s || (p != end && detail::is_digit(*p))) return nullptr;
        if (minus) e = -e;
    }
    e -= fraction;
    if (m <= (std::uint64_t{1} << 24) && e >= -10 && e <= 10) { // both exact floats: one rounding, in float
        const float f =
            e < 0 ? static_cast<float>(m) / detail::kPow10f[-e] : static_cast<float>(m) * detail::kPow10f[e];
        out = negative ? -f : f;
        return p;
    }
    double d = 0;
    if (m != 0) {
        if (m > (std::uint64_t{1} << 53) || e < -22 || e > 22) return nullptr;
        d = e < 0 ? static_cast<double>(m) / detail::kPow10[-e] : static_cast<double>(m) * detail::kPow10[e];
        std::uint64_t bits = 0;
        std::memcpy(&bits, &d, sizeof bits);
        constexpr std::uint64_t kBelowFloat = (std::uint64_t{1} << 29) - 1; // the 29 fraction bits a float drops
        if (d < 0x1p-126 || (bits & kBelowFloat) == (std::uint64_t{1} << 28)) return nullptr;
    }
    const auto f = static_cast<float>(d); // at most 2^53 * 1e22 < FLT_MAX: finite
    out = negative ? -f : f;
    return p;
}

/// A number token of an OBJ or MTL file: the whole token, finite, an optional leading '+'.
/// std::from_chars decides; parse_float_prefix answers first where it can (the same value).
inline std::optional<float> parse_float(std::string_view s) {
    float v = 0;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    if (parse_float_prefix(s.data(), s.data() + s.size(), v) == s.data() + s.size()) return v;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

/// parse_float by std::from_chars alone: the reference the tests hold parse_float to.
inline std::optional<float> parse_float_reference(std::string_view s) {
    float v = 0;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

/// An integer token (indices, smoothing groups): the whole token, an optional leading '+'.
inline std::optional<long> parse_int(std::string_view s) {
    long v = 0;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return std::nullopt;
    return v;
}

/// The triangles that use one material, in file order ("" before any usemtl).
struct Group {
    std::string material;
    // (On huge pages from the pool, as are the normals and uvs: freed after the meshes are built,
    // they are what a first frame's buffers reuse, see geometry/huge_pages.h.)
    shade::detail::HugeVector<IndexedCorner> corners; ///< 3 per triangle (polygons fan-triangulated)
    shade::detail::HugeVector<long> smoothing;        ///< per triangle, only when the file has `s` statements: 0 = off
    bool operator==(const Group&) const = default;
};

/// A whole OBJ file's geometry. `uvs` are stored as (u, 1 - v): OBJ's v points up, shade's down.
struct Data {
    shade::detail::HugeVector<Vec3> positions, normals;
    shade::detail::HugeVector<Vec2> uvs;
    std::vector<Group> groups; ///< in order of first use, empty ones removed
    std::vector<std::string> mtllibs;
    bool smoothing_groups = false; ///< the file has `s` statements: they, not the crease angle, decide
    bool operator==(const Data&) const = default;
};

/// The reference reader: every statement checked, all errors of the file (up to 50) thrown as
/// one InputError with file:line:col, unsupported statements reported in `warnings`.
Data read_reference(std::string_view text, const std::string& name, Warnings* warnings);

/// The fast reader for well-formed files: the text cut into `chunks` pieces at line ends, each
/// parsed on its own thread, then joined. Returns nothing, having reported nothing, at the first
/// thing it does not accept (an error, an unsupported statement); the caller then runs the
/// reference reader, so messages stay the reference's. When it returns, the result equals
/// read_reference's.
std::optional<Data> read_fast(std::string_view text, std::size_t chunks);

/// read_fast with one chunk per ~1 MB (at least one per hardware thread when that is smaller), falling back to
/// read_reference.
Data read(std::string_view text, const std::string& name, Warnings* warnings);

} // namespace shade::obj
