// Wavefront OBJ geometry reader: v, vn, vt, f (with negative indices and polygons), and the
// grouping statements, which it accepts and ignores for now (materials come with the MTL
// loader). Strict where libraries are lax: a number that does not parse completely, a NaN or
// infinity, index 0 or an index out of range is an error with file:line:col. All errors of
// the file are collected (up to 50) before failing.
#include <algorithm>
#include <map>
#include <charconv>
#include <cmath>
#include <optional>
#include <set>

#include <tbb/parallel_for.h>

#include "io/obj_data.h"
#include "shade/io.h"
#include "value_ranges.h"

namespace shade {

using obj::parse_float;
using obj::parse_int;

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

// Calls fn(line_number, line, tokens) for every line that holds a statement (comments after '#'
// removed), while fn returns true: the line loop the OBJ and MTL readers share.
template <class F> void for_each_statement(std::string_view text, F&& fn) {
    int line_no = 0;
    std::size_t pos = 0;
    while (pos <= text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
        const std::vector<Token> tok = split(line);
        if (tok.empty()) continue;
        if (!fn(line_no, line, tok)) return;
    }
}

// The statement's numbers (min..max of them, each finite), or nothing after reporting the first
// problem to error(column, message). `expected` describes them for the message.
template <class E>
std::optional<std::vector<float>> statement_numbers(const std::vector<Token>& tok, std::size_t min, std::size_t max,
                                                    const std::string& expected, E&& error) {
    if (tok.size() - 1 < min || tok.size() - 1 > max) {
        error(tok[0].column, "expected " + expected + " after '" + std::string(tok[0].text) + "', found " +
                                 std::to_string(tok.size() - 1) + " values");
        return std::nullopt;
    }
    std::vector<float> v;
    for (std::size_t k = 1; k < tok.size(); ++k) {
        const auto f = parse_float(tok[k].text);
        if (!f) {
            error(tok[k].column, "expected a finite number, found '" + std::string(tok[k].text) + "'");
            return std::nullopt;
        }
        v.push_back(*f);
    }
    return v;
}

} // namespace

namespace {

// The statement's text after its keyword, trimmed (names may contain spaces).
std::string rest_of_line(std::string_view line, const Token& keyword) {
    std::string_view r = line.substr(static_cast<std::size_t>(keyword.column - 1) + keyword.text.size());
    while (!r.empty() && (r.front() == ' ' || r.front() == '\t')) r.remove_prefix(1);
    while (!r.empty() && (r.back() == ' ' || r.back() == '\t' || r.back() == '\r')) r.remove_suffix(1);
    return std::string(r);
}

// Smoothing groups (`s N`, `s off`): corners without a `vn` get the angle-weighted mean of the
// normals of the faces around their position in the same group; faces in group 0 stay flat.
// Returns the corners of `g` by value, for build_mesh.
std::vector<MeshCorner> smoothed_corners(const obj::Data& d, const obj::Group& g) {
    const auto& positions = d.positions;
    // Sums over every group of the file, so smoothing crosses material boundaries.
    std::map<std::pair<std::uint32_t, long>, Vec3> sums;
    const auto face_normal = [&](const IndexedCorner* c, int k, Vec3& n, float& angle) {
        const Vec3 p = positions[c[k].position], a = positions[c[(k + 1) % 3].position],
                   b = positions[c[(k + 2) % 3].position];
        n = normalize(cross(positions[c[1].position] - positions[c[0].position],
                            positions[c[2].position] - positions[c[0].position]));
        const Vec3 e1 = normalize(a - p), e2 = normalize(b - p);
        angle = std::acos(std::clamp(dot(e1, e2), -1.0f, 1.0f));
    };
    for (const obj::Group& o : d.groups)
        for (std::size_t t = 0; t < o.smoothing.size(); ++t) {
            if (o.smoothing[t] == 0) continue;
            for (int k = 0; k < 3; ++k) {
                Vec3 n;
                float angle;
                face_normal(&o.corners[3 * t], k, n, angle);
                sums[{o.corners[3 * t + k].position, o.smoothing[t]}] += n * angle;
            }
        }
    std::vector<MeshCorner> out(g.corners.size());
    for (std::size_t t = 0; t < g.smoothing.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            const IndexedCorner& c = g.corners[3 * t + k];
            MeshCorner& m = out[3 * t + k];
            m.position = c.position;
            if (c.uv >= 0) m.uv = d.uvs[c.uv];
            if (c.normal >= 0) {
                m.normal = d.normals[c.normal];
                continue;
            }
            Vec3 n;
            float angle;
            face_normal(&g.corners[3 * t], k, n, angle);
            if (g.smoothing[t] != 0) n = normalize(sums[{c.position, g.smoothing[t]}]);
            if (dot(n, n) > 0) m.normal = n;
        }
    return out;
}

// The mesh of one group: smoothing groups decide the missing normals when the file has them,
// the crease angle otherwise.
Mesh group_mesh(const obj::Data& d, const obj::Group& g, float crease_angle) {
    const bool all_normals =
        std::all_of(g.corners.begin(), g.corners.end(), [](const IndexedCorner& c) { return c.normal >= 0; });
    if (d.smoothing_groups && !all_normals) return build_mesh(d.positions, smoothed_corners(d, g), crease_angle);
    return build_mesh(d.positions, d.normals, d.uvs, g.corners, crease_angle);
}

} // namespace

namespace obj {

Data read_reference(std::string_view text, const std::string& name, Warnings* warnings) {
    std::vector<Diagnostic> errors;
    Data data;
    auto& positions = data.positions;
    auto& normals = data.normals;
    auto& uvs = data.uvs; // OBJ's v points up; shade's (glTF's) down: stored as (u, 1 - v)
    data.groups.push_back({"", {}, {}});
    std::size_t current = 0;
    long smoothing = 0;
    std::set<std::string, std::less<>> ignored;
    int line_no = 0;
    constexpr std::size_t kMaxErrors = 50;
    auto error = [&](int col, std::string msg) {
        if (errors.size() < kMaxErrors) errors.push_back({name, line_no, col, std::move(msg)});
    };

    for_each_statement(text, [&](int number, std::string_view line, const std::vector<Token>& tok) {
        line_no = number;
        const std::string_view kw = tok[0].text;
        auto read_numbers = [&](std::size_t min_count, std::size_t max_count, const char* what) {
            return statement_numbers(tok, min_count, max_count, what, error).value_or(std::vector<float>{});
        };

        if (kw == "v") {
            // x y z [w] or x y z r g b (vertex colours, ignored)
            const auto v = read_numbers(3, 7, "3 to 7 numbers (x y z [w | r g b])");
            positions.push_back(v.size() >= 3 ? Vec3{v[0], v[1], v[2]} : Vec3{});
        } else if (kw == "vn") {
            const auto v = read_numbers(3, 3, "3 numbers (x y z)");
            normals.push_back(v.size() == 3 ? Vec3{v[0], v[1], v[2]} : Vec3{});
        } else if (kw == "vt") {
            const auto v = read_numbers(1, 3, "1 to 3 numbers (u [v [w]])");
            uvs.push_back(v.empty() ? Vec2{} : Vec2{v[0], 1 - (v.size() > 1 ? v[1] : 0.0f)});
        } else if (kw == "f") {
            if (tok.size() < 4) {
                error(tok[0].column, "a face needs at least 3 vertices, found " + std::to_string(tok.size() - 1));
                return true;
            }
            std::vector<IndexedCorner> poly;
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
                IndexedCorner c{*p};
                if (nparts >= 2 && !parts[1].empty()) {
                    const auto t = resolve(parts[1], uvs.size(), "texture");
                    if (!t) ok = false;
                    else c.uv = static_cast<std::int32_t>(*t);
                }
                if (nparts == 3 && !parts[2].empty()) {
                    const auto n = resolve(parts[2], normals.size(), "normal");
                    if (!n)
                        ok = false;
                    else
                        c.normal = static_cast<std::int32_t>(*n);
                }
                poly.push_back(c);
            }
            if (!ok) return true;
            auto& corners = data.groups[current].corners;
            for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
                corners.push_back(poly[0]);
                corners.push_back(poly[k]);
                corners.push_back(poly[k + 1]);
                data.groups[current].smoothing.push_back(smoothing);
            }
        } else if (kw == "usemtl") {
            const std::string m = rest_of_line(line, tok[0]);
            current = data.groups.size();
            for (std::size_t g = 0; g < data.groups.size(); ++g)
                if (data.groups[g].material == m) current = g;
            if (current == data.groups.size()) data.groups.push_back({m, {}, {}});
        } else if (kw == "mtllib") {
            data.mtllibs.push_back(rest_of_line(line, tok[0]));
        } else if (kw == "s") {
            data.smoothing_groups = true;
            if (tok.size() != 2) {
                error(tok[0].column, "expected 's N' or 's off'");
                return true;
            }
            if (tok[1].text == "off") {
                smoothing = 0;
            } else if (const auto v = parse_int(tok[1].text); v && *v >= 0) {
                smoothing = *v;
            } else {
                error(tok[1].column, "expected a smoothing group number or 'off', found '" + std::string(tok[1].text) + "'");
            }
        } else if (kw == "o" || kw == "g" || kw == "l" || kw == "p") {
            // Grouping, lines and points: not used.
        } else {
            ignored.emplace(kw);
        }
        return errors.size() < kMaxErrors;
    });
    if (errors.size() >= kMaxErrors)
        errors.push_back({name, 0, 0, "too many errors; stopped reading after line " + std::to_string(line_no)});
    if (!errors.empty()) throw InputError(std::move(errors));
    std::erase_if(data.groups, [](const Group& g) { return g.corners.empty(); });
    if (data.groups.empty()) throw InputError(Diagnostic{name, 0, 0, "no faces: expected at least one 'f' statement"});
    if (warnings)
        for (const auto& kw : ignored) warnings->push_back({name, 0, 0, "ignored unsupported statement '" + kw + "'"});
    if (!data.smoothing_groups)
        for (Group& g : data.groups) g.smoothing.clear();
    return data;
}

} // namespace obj

Mesh parse_obj(std::string_view text, const std::string& name, float crease_angle, Warnings* warnings) {
    const obj::Data data = obj::read(text, name, warnings);
    obj::Group all;
    for (const obj::Group& g : data.groups) {
        all.corners.insert(all.corners.end(), g.corners.begin(), g.corners.end());
        all.smoothing.insert(all.smoothing.end(), g.smoothing.begin(), g.smoothing.end());
    }
    return group_mesh(data, all, crease_angle);
}

Mesh load_obj(const std::filesystem::path& path, float crease_angle, Warnings* warnings) {
    const MappedFile file(path);
    return parse_obj(file.view(), path.string(), crease_angle, warnings);
}

namespace {

// One MTL record, before it becomes a shade material (docs/models.md#mtl).
struct MtlRecord {
    std::string name;
    std::optional<Rgb> ka, kd, ks, ke, tf;
    std::optional<float> ns, ni, d, tr;
    int illum = 2;
    struct Map {
        std::string keyword, file;
        Vec2 offset{0, 0}, scale{1, 1};
        bool clamp = false;
        float bump = 1; // -bm multiplier
    };
    std::vector<Map> maps;
    std::filesystem::path dir; // the library's folder: map files are relative to it
};

// A texture statement: "map_Kd [-o u v w] [-s u v w] [-clamp on] ... file name" (MTL spec,
// "Texture map statements"). Options we do not use are skipped.
MtlRecord::Map read_map(std::string_view line, const std::vector<Token>& tok) {
    MtlRecord::Map m;
    m.keyword = std::string(tok[0].text);
    static const std::map<std::string_view, int> kArgs = {{"-bm", 1},     {"-blendu", 1}, {"-blendv", 1}, {"-boost", 1},
                                                          {"-cc", 1},     {"-clamp", 1},  {"-imfchan", 1}, {"-mm", 2},
                                                          {"-texres", 1}, {"-type", 1},   {"-o", 3},       {"-s", 3},
                                                          {"-t", 3}};
    std::size_t k = 1;
    while (k < tok.size() && tok[k].text.size() > 1 && tok[k].text[0] == '-') {
        const auto it = kArgs.find(tok[k].text);
        if (it == kArgs.end()) break;
        const std::string_view opt = tok[k].text;
        std::vector<float> nums;
        std::size_t taken = 0;
        for (++k; k < tok.size() && taken < static_cast<std::size_t>(it->second); ++k, ++taken) {
            const auto f = parse_float(tok[k].text);
            if (opt == "-o" || opt == "-s" || opt == "-t") {
                if (!f) break; // -o/-s/-t take 1 to 3 numbers
                nums.push_back(*f);
            } else if (opt == "-clamp") {
                m.clamp = tok[k].text == "on";
            } else if (opt == "-bm" && f) {
                m.bump = *f;
            }
        }
        if (opt == "-o" && !nums.empty()) m.offset = {nums[0], nums.size() > 1 ? nums[1] : 0.0f};
        if (opt == "-s" && !nums.empty()) m.scale = {nums[0], nums.size() > 1 ? nums[1] : nums[0]};
    }
    if (k < tok.size()) {
        // The file name is the rest of the line from token k (it may contain spaces).
        const std::size_t start = static_cast<std::size_t>(tok[k].column - 1);
        std::string_view r = line.substr(start);
        while (!r.empty() && (r.back() == ' ' || r.back() == '\t' || r.back() == '\r')) r.remove_suffix(1);
        m.file = std::string(r);
    }
    return m;
}

std::vector<MtlRecord> read_mtl(std::string_view text, const std::string& name, Warnings* warnings) {
    std::vector<Diagnostic> errors;
    std::vector<MtlRecord> out;
    std::set<std::string, std::less<>> ignored;
    int line_no = 0;
    auto error = [&](int col, std::string msg) { errors.push_back({name, line_no, col, std::move(msg)}); };
    for_each_statement(text, [&](int number, std::string_view line, const std::vector<Token>& tok) {
        line_no = number;
        const std::string_view kw = tok[0].text;
        auto numbers = [&](std::size_t n_min, std::size_t n_max) {
            return statement_numbers(
                tok, n_min, n_max,
                std::to_string(n_min) + (n_max > n_min ? " to " + std::to_string(n_max) : "") + " numbers", error);
        };
        auto color = [&]() -> std::optional<Rgb> {
            if (tok.size() > 1 && (tok[1].text == "spectral" || tok[1].text == "xyz")) {
                ignored.emplace(std::string(kw) + " " + std::string(tok[1].text));
                return std::nullopt;
            }
            const auto v = numbers(1, 3);
            if (!v) return std::nullopt;
            // The scene reader's colour range (value_ranges.h): a negative colour makes negative light.
            for (std::size_t i = 0; i < v->size(); ++i)
                if (!detail::kColorRange.contains((*v)[i])) {
                    error(tok[i + 1].column, detail::out_of_range(std::string(kw), (*v)[i], detail::kColorRange));
                    return std::nullopt;
                }
            return v->size() == 1 ? Rgb{(*v)[0], (*v)[0], (*v)[0]}
                                  : Rgb{(*v)[0], v->size() > 1 ? (*v)[1] : 0, v->size() > 2 ? (*v)[2] : 0};
        };
        auto scalar = [&]() -> std::optional<float> {
            const auto v = numbers(1, 1);
            return v ? std::optional((*v)[0]) : std::nullopt;
        };
        if (kw == "newmtl") {
            MtlRecord rec;
            rec.name = rest_of_line(line, tok[0]);
            out.push_back(std::move(rec));
            return true;
        }
        if (out.empty()) {
            error(tok[0].column, "'" + std::string(kw) + "' before any 'newmtl'");
            return true;
        }
        MtlRecord& m = out.back();
        if (kw == "Ka")
            m.ka = color();
        else if (kw == "Kd")
            m.kd = color();
        else if (kw == "Ks")
            m.ks = color();
        else if (kw == "Ke")
            m.ke = color();
        else if (kw == "Tf")
            m.tf = color();
        else if (kw == "Ns") {
            m.ns = scalar();
            if (m.ns && !detail::kShininessRange.contains(*m.ns)) {
                error(tok[1].column, detail::out_of_range("Ns", *m.ns, detail::kShininessRange));
                m.ns.reset();
            }
        }
        else if (kw == "Ni")
            m.ni = scalar();
        else if (kw == "d")
            m.d = tok.size() > 1 && tok[1].text == "-halo" ? std::nullopt : scalar();
        else if (kw == "Tr")
            m.tr = scalar();
        else if (kw == "illum") {
            const auto v = scalar();
            if (v && (*v < 0 || *v > 10 || std::floor(*v) != *v))
                error(tok[1].column, "illum must be a whole number from 0 to 10");
            else if (v)
                m.illum = static_cast<int>(*v);
        } else if (kw.substr(0, 4) == "map_" || kw == "bump" || kw == "disp" || kw == "decal" || kw == "refl" ||
                   kw == "norm") {
            m.maps.push_back(read_map(line, tok));
        } else {
            ignored.emplace(kw);
        }
        return errors.size() < 50;
    });
    if (!errors.empty()) throw InputError(std::move(errors));
    if (warnings)
        for (const auto& kw : ignored)
            warnings->push_back({name, 0, 0, "ignored unsupported MTL statement '" + kw + "'"});
    return out;
}

// The MTL illumination models mapped to shade's material (docs/models.md#mtl has the table).
Material material_from_mtl(const MtlRecord& r) {
    Material m;
    m.name = r.name;
    m.diffuse = r.kd.value_or(Rgb{0.8f, 0.8f, 0.8f});
    m.ambient = r.ka.value_or(m.diffuse);
    m.specular = r.ks.value_or(Rgb{0, 0, 0});
    m.emission = r.ke.value_or(Rgb{0, 0, 0});
    m.shininess = r.ns.value_or(32);
    m.ior = r.ni && *r.ni > 0 ? *r.ni : 1.5f;
    m.model = ReflectionModel::blinn_phong; // the MTL specification's specular term is (N.H)^Ns
    const float opacity = r.d ? *r.d : (r.tr ? 1 - *r.tr : 1.0f);
    const Rgb see_through = r.tf.value_or(Rgb{1, 1, 1} * (1 - std::clamp(opacity, 0.0f, 1.0f)));
    switch (r.illum) {
    case 0: // colour on, ambient off: the diffuse colour, unlit
        m.emission += m.diffuse;
        m.diffuse = m.ambient = m.specular = {0, 0, 0};
        m.model = ReflectionModel::lambert;
        break;
    case 1: // colour and ambient, no highlight
        m.model = ReflectionModel::lambert;
        m.specular = {0, 0, 0};
        break;
    case 2:
        break; // highlight on
    case 3:    // reflection on, ray trace on
    case 8:    // reflection on, ray trace off
        m.reflection = min(m.specular, Rgb{1, 1, 1});
        break;
    case 4: // transparency: glass on, reflection: ray trace on
    case 9: // transparency: glass on, reflection: ray trace off
        m.reflection = min(m.specular, Rgb{1, 1, 1});
        m.transmission = min(see_through, Rgb{1, 1, 1});
        m.ior = 1; // "glass" is a thin sheet in the MTL model: no bending
        break;
    case 5: // reflection: Fresnel on and ray trace on
        m.reflection = {1, 1, 1};
        m.fresnel = FresnelMode::schlick;
        m.f0 = min(m.specular, Rgb{1, 1, 1});
        break;
    case 6: // transparency: refraction on, reflection: Fresnel off and ray trace on
        m.reflection = min(m.specular, Rgb{1, 1, 1});
        m.transmission = min(see_through, Rgb{1, 1, 1});
        break;
    case 7: // transparency: refraction on, reflection: Fresnel on and ray trace on
        m.reflection = {1, 1, 1};
        m.transmission = min(see_through, Rgb{1, 1, 1});
        m.fresnel = FresnelMode::dielectric;
        break;
    case 10:
        break; // casts shadows onto invisible surfaces: shaded as illum 2
    }
    // Ns 0 with a non-zero Ks (3ds Max exports): Blender's importer takes roughness
    // 1 - sqrt(Ns / 1000) = 1, a highlight spread so wide it cannot be seen; the exponent 0 would
    // instead add Ks wherever the light reaches (a white blob). So: no highlight; the mirror
    // weights above keep Ks (docs/models.md#mtl).
    if (r.ns && *r.ns == 0) m.specular = {0, 0, 0};
    return m;
}

} // namespace

Model parse_obj_model(std::string_view text, const std::string& name, const std::filesystem::path& base_dir,
                      float crease_angle, Warnings* warnings, bool allow_outside_paths) {
    const obj::Data data = obj::read(text, name, warnings);
    std::vector<MtlRecord> records;
    for (const std::string& lib : data.mtllibs) {
        // The whole rest of the line names the file; an older form lists several names.
        std::string note;
        std::optional<std::filesystem::path> found = find_reference(base_dir, lib, allow_outside_paths, name, &note);
        for (const Token& t : split(lib))
            if (!found && t.text != lib)
                found = find_reference(base_dir, std::string(t.text), allow_outside_paths, name, nullptr);
        if (found) {
            std::string mtl_text;
            try {
                mtl_text = read_text_file(*found);
            } catch (const InputError& e) { // not readable (a directory, FIFO, device...)
                note = "'" + found->string() + "' " + e.diagnostics()[0].message;
                found.reset();
            }
            if (found) {
                std::vector<MtlRecord> r = read_mtl(mtl_text, found->string(), warnings);
                for (MtlRecord& rec : r) rec.dir = found->parent_path();
                records.insert(records.end(), r.begin(), r.end());
                if (!note.empty() && warnings) warnings->push_back({name, 0, 0, "material library " + note});
                continue;
            }
        }
        if (warnings)
            warnings->push_back(
                {name, 0, 0,
                 "material library " + (note.empty() ? "'" + lib + "'" : note) + "; using the default material"});
    }
    // Texture maps, each file read once.
    std::map<std::pair<std::string, bool>, std::shared_ptr<const Texture>> textures;
    const auto texture = [&](const MtlRecord& rec, const MtlRecord::Map& map, bool srgb) {
        std::string note;
        const std::optional<std::filesystem::path> p =
            find_reference(rec.dir, map.file, allow_outside_paths, name, &note);
        auto& t = textures[{p ? p->lexically_normal().string() : "?" + map.file, srgb}];
        const Wrap w = map.clamp ? Wrap::clamp : Wrap::repeat;
        if (!t) {
            if (!note.empty() && warnings)
                warnings->push_back({name, 0, 0, "texture " + note + (p ? "" : "; using a checkerboard in its place")});
            t = p ? load_texture(*p, srgb, w, w, warnings) : fallback_texture();
        }
        TextureRef ref{t, map.offset, map.scale, 0};
        return ref;
    };
    Model model;
    std::vector<Mesh> meshes(data.groups.size());
    tbb::parallel_for(std::size_t{0}, meshes.size(),
                      [&](std::size_t i) { meshes[i] = group_mesh(data, data.groups[i], crease_angle); });
    for (std::size_t gi = 0; gi < data.groups.size(); ++gi) {
        const obj::Group& g = data.groups[gi];
        Mesh& mesh = meshes[gi];
        if (mesh.indices.empty()) continue;
        auto r = std::find_if(records.begin(), records.end(), [&](const MtlRecord& m) { return m.name == g.material; });
        Material mat;
        if (r != records.end()) {
            mat = material_from_mtl(*r);
            for (const MtlRecord::Map& map : r->maps) {
                if (map.file.empty()) continue;
                if (map.keyword == "map_Kd") mat.color_map = texture(*r, map, true);
                else if (map.keyword == "map_Ks") mat.specular_map = texture(*r, map, true);
                else if (map.keyword == "map_Ke") mat.emission_map = texture(*r, map, true);
                else if (map.keyword == "norm") mat.normal_map = texture(*r, map, false);
                else if (map.keyword == "map_Ns") mat.shininess_map = texture(*r, map, false);
                else if (map.keyword == "bump" || map.keyword == "map_bump") {
                    const TextureRef heights = texture(*r, map, false);
                    mat.normal_map = heights;
                    mat.normal_map.texture = normal_map_from_heights(*heights.texture, map.bump);
                }
                else if (map.keyword == "map_d") {
                    mat.opacity_map = texture(*r, map, false);
                    mat.alpha_mask = true;
                } else if (warnings) {
                    warnings->push_back({name, 0, 0, "material '" + r->name + "': '" + map.keyword +
                                                         "' is not supported (height and other maps); ignored"});
                }
            }
        } else if (!g.material.empty() && warnings) {
            warnings->push_back(
                {name, 0, 0, "no material named '" + g.material + "' in the material libraries; using the default"});
        }
        if (r == records.end()) mat.name = g.material.empty() ? "default" : g.material;
        const auto index = static_cast<std::uint32_t>(model.meshes.size());
        model.objects.push_back(Object{mat.name, index, index, Mat4{}, 0});
        model.materials.push_back(mat);
        model.meshes.push_back(std::move(mesh));
    }
    if (model.meshes.empty()) throw InputError(Diagnostic{name, 0, 0, "no faces with area"});
    return model;
}

Model load_obj_model(const std::filesystem::path& path, float crease_angle, Warnings* warnings,
                     bool allow_outside_paths) {
    const MappedFile file(path);
    return parse_obj_model(file.view(), path.string(), path.parent_path(), crease_angle, warnings,
                           allow_outside_paths);
}

} // namespace shade
