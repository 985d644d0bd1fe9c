// Wavefront OBJ geometry reader: v, vn, vt, f (with negative indices and polygons), and the
// grouping statements, which it accepts and ignores for now (materials come with the MTL
// loader). Strict where libraries are lax: a number that does not parse completely, a NaN or
// infinity, index 0 or an index out of range is an error with file:line:col. All errors of
// the file are collected (up to 50) before failing.
#include <charconv>
#include <cmath>
#include <optional>
#include <set>

#include "shade/io.h"

namespace shade {

namespace {

struct Token {
    std::string_view text;
    int column;
};

std::vector<Token> split(std::string_view line) {
    std::vector<Token> out;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        const std::size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > start) out.push_back({line.substr(start, i - start), static_cast<int>(start) + 1});
    }
    return out;
}

std::optional<float> parse_float(std::string_view s) {
    float v = 0;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

std::optional<long> parse_int(std::string_view s) {
    long v = 0;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return std::nullopt;
    return v;
}

} // namespace

Mesh parse_obj(std::string_view text, const std::string& name, float crease_angle, Warnings* warnings) {
    std::vector<Diagnostic> errors;
    std::vector<Vec3> positions, normals;
    std::size_t uv_count = 0;
    std::vector<MeshCorner> corners;
    std::set<std::string, std::less<>> ignored;
    int line_no = 0;
    constexpr std::size_t kMaxErrors = 50;
    auto error = [&](int col, std::string msg) {
        if (errors.size() < kMaxErrors) errors.push_back({name, line_no, col, std::move(msg)});
    };

    std::size_t pos = 0;
    while (pos <= text.size() && errors.size() < kMaxErrors) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
        const std::vector<Token> tok = split(line);
        if (tok.empty()) continue;
        const std::string_view kw = tok[0].text;

        auto read_numbers = [&](std::size_t min_count, std::size_t max_count, const char* what) {
            std::vector<float> v;
            if (tok.size() - 1 < min_count || tok.size() - 1 > max_count) {
                error(tok[0].column, std::string("expected ") + what + " after '" + std::string(kw) + "', found " +
                                         std::to_string(tok.size() - 1) + " values");
                return v;
            }
            for (std::size_t k = 1; k < tok.size(); ++k) {
                const auto f = parse_float(tok[k].text);
                if (!f) {
                    error(tok[k].column, "expected a finite number, found '" + std::string(tok[k].text) + "'");
                    return std::vector<float>{};
                }
                v.push_back(*f);
            }
            return v;
        };

        if (kw == "v") {
            // x y z [w] or x y z r g b (vertex colours, ignored)
            const auto v = read_numbers(3, 7, "3 to 7 numbers (x y z [w | r g b])");
            positions.push_back(v.size() >= 3 ? Vec3{v[0], v[1], v[2]} : Vec3{});
        } else if (kw == "vn") {
            const auto v = read_numbers(3, 3, "3 numbers (x y z)");
            normals.push_back(v.size() == 3 ? Vec3{v[0], v[1], v[2]} : Vec3{});
        } else if (kw == "vt") {
            read_numbers(1, 3, "1 to 3 numbers (u [v [w]])");
            ++uv_count;
        } else if (kw == "f") {
            if (tok.size() < 4) {
                error(tok[0].column, "a face needs at least 3 vertices, found " + std::to_string(tok.size() - 1));
                continue;
            }
            std::vector<MeshCorner> poly;
            bool ok = true;
            for (std::size_t k = 1; k < tok.size() && ok; ++k) {
                // v, v/vt, v//vn or v/vt/vn; negative indices count back from the last element.
                std::string_view parts[3];
                int nparts = 0;
                std::string_view rest = tok[k].text;
                for (;;) {
                    const auto slash = rest.find('/');
                    if (nparts == 2 || slash == std::string_view::npos) {
                        parts[nparts++] = rest;
                        break;
                    }
                    parts[nparts++] = rest.substr(0, slash);
                    rest = rest.substr(slash + 1);
                }
                auto resolve = [&](std::string_view s, std::size_t count,
                                   const char* what) -> std::optional<std::uint32_t> {
                    const auto i = parse_int(s);
                    if (!i) {
                        error(tok[k].column,
                              std::string("expected an integer ") + what + " index, found '" + std::string(s) + "'");
                        return std::nullopt;
                    }
                    if (*i == 0) {
                        error(tok[k].column, std::string(what) + " index 0 is invalid (OBJ indices start at 1)");
                        return std::nullopt;
                    }
                    const long resolved = *i > 0 ? *i - 1 : static_cast<long>(count) + *i;
                    if (resolved < 0 || resolved >= static_cast<long>(count)) {
                        error(tok[k].column, std::string(what) + " index " + std::to_string(*i) + " is out of range (" +
                                                 std::to_string(count) + " defined so far)");
                        return std::nullopt;
                    }
                    return static_cast<std::uint32_t>(resolved);
                };
                const auto p = resolve(parts[0], positions.size(), "vertex");
                if (!p) {
                    ok = false;
                    break;
                }
                MeshCorner c{*p, std::nullopt};
                if (nparts >= 2 && !parts[1].empty() && !resolve(parts[1], uv_count, "texture")) ok = false;
                if (nparts == 3 && !parts[2].empty()) {
                    const auto n = resolve(parts[2], normals.size(), "normal");
                    if (!n)
                        ok = false;
                    else
                        c.normal = normals[*n];
                }
                poly.push_back(c);
            }
            if (!ok) continue;
            for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
                corners.push_back(poly[0]);
                corners.push_back(poly[k]);
                corners.push_back(poly[k + 1]);
            }
        } else if (kw == "o" || kw == "g" || kw == "s" || kw == "usemtl" || kw == "mtllib" || kw == "l" || kw == "p") {
            // Grouping, smoothing groups, materials, lines and points: not used by this loader.
        } else {
            ignored.emplace(kw);
        }
    }
    if (errors.size() >= kMaxErrors)
        errors.push_back({name, 0, 0, "too many errors; stopped reading after line " + std::to_string(line_no)});
    if (!errors.empty()) throw InputError(std::move(errors));
    if (corners.empty()) throw InputError(Diagnostic{name, 0, 0, "no faces: expected at least one 'f' statement"});
    if (warnings)
        for (const auto& kw : ignored) warnings->push_back({name, 0, 0, "ignored unsupported statement '" + kw + "'"});
    return build_mesh(positions, corners, crease_angle);
}

Mesh load_obj(const std::filesystem::path& path, float crease_angle, Warnings* warnings) {
    return parse_obj(read_text_file(path), path.string(), crease_angle, warnings);
}

} // namespace shade
