// What the OBJ geometry readers produce (src/io/obj.cpp, src/io/obj_fast.cpp): attribute
// arrays and triangle corners by index, grouped by material. Internal to the library.
#pragma once

#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shade/geometry.h"
#include "shade/io.h"

namespace shade::obj {

/// A number token of an OBJ or MTL file: the whole token, finite, an optional leading '+'.
inline std::optional<float> parse_float(std::string_view s) {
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
    std::vector<IndexedCorner> corners; ///< 3 per triangle (polygons fan-triangulated)
    std::vector<long> smoothing;        ///< per triangle, only when the file has `s` statements: 0 = off
    bool operator==(const Group&) const = default;
};

/// A whole OBJ file's geometry. `uvs` are stored as (u, 1 - v): OBJ's v points up, shade's down.
struct Data {
    std::vector<Vec3> positions, normals;
    std::vector<Vec2> uvs;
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
