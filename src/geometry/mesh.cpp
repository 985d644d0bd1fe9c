// Mesh assembly and normal generation (angle-weighted with a crease angle), and the simple
// built-in shapes. Vertices are shared only where position and normal agree, so flat faces and
// creases come from the data, not from a shading flag.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "geometry/huge_pages.h"
#include "shade/geometry.h"

namespace shade {

Bounds3 Mesh::bounds() const {
    Bounds3 b;
    for (const Vec3& p : positions) b.extend(p);
    return b;
}

namespace {
struct VertexKey {
    std::uint32_t position;
    std::uint32_t n[5]; // normal and texture coordinates, bit patterns
    bool operator==(const VertexKey&) const = default;
};
struct VertexKeyHash {
    std::size_t operator()(const VertexKey& k) const {
        std::uint64_t h = k.position * 0x9E3779B97F4A7C15ull;
        for (std::uint32_t v : k.n) h = (h ^ v) * 0x100000001B3ull;
        return static_cast<std::size_t>(h ^ (h >> 29));
    }
};
std::uint32_t bits(float f) {
    if (f == 0.0f) f = 0.0f; // -0 and +0 are one normal
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}
// atan2 of |sin| and cos, not acos of the dot product: exact for the thin triangles of a fan
// (acos loses every digit near 1 and weights them 0 or far too much).
float corner_angle(Vec3 p, Vec3 a, Vec3 b) {
    const Vec3 e1 = normalize(a - p), e2 = normalize(b - p);
    return std::atan2(length(cross(e1, e2)), dot(e1, e2));
}

// Around a position shared by more faces than this, the crease test compares groups of faces
// with similar normals instead of every pair of faces (which is quadratic in the faces).
constexpr std::uint32_t kExactValence = 64;
// The groups: cells of an octahedral map of the unit sphere, kCells x kCells (about 6 degrees).
constexpr int kCells = 32;
int normal_cell(Vec3 n) {
    const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    float u = n.x / l1, v = n.y / l1;
    if (n.z < 0) {
        const float su = u < 0 ? -1.0f : 1.0f, sv = v < 0 ? -1.0f : 1.0f;
        const float fu = (1 - std::abs(v)) * su, fv = (1 - std::abs(u)) * sv;
        u = fu, v = fv;
    }
    const auto cell = [](float x) { return std::clamp(static_cast<int>((x + 1) * 0.5f * kCells), 0, kCells - 1); };
    return cell(u) * kCells + cell(v);
}
} // namespace

namespace {
// Per-vertex tangents from the triangles' texture-space derivatives (Lengyel 2001, "Computing
// tangent space basis vectors for an arbitrary mesh"); cross(e1, e2)-sized sums weight by area.
void generate_tangents(Mesh& m) {
    std::vector<Vec3> tu(m.positions.size()), tv(m.positions.size());
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const std::uint32_t* i = &m.indices[3 * t];
        const Vec3 e1 = m.positions[i[1]] - m.positions[i[0]], e2 = m.positions[i[2]] - m.positions[i[0]];
        const Vec2 d1 = m.uvs[i[1]] - m.uvs[i[0]], d2 = m.uvs[i[2]] - m.uvs[i[0]];
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (!(std::abs(det) > 1e-20f)) continue;
        const float sign = det > 0 ? 1.0f : -1.0f; // |det| cancels: area weighting
        const Vec3 dpdu = (e1 * d2.y - e2 * d1.y) * sign, dpdv = (e2 * d1.x - e1 * d2.x) * sign;
        for (int k = 0; k < 3; ++k) {
            tu[i[k]] += dpdu;
            tv[i[k]] += dpdv;
        }
    }
    m.tangents.resize(m.positions.size());
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        const Vec3 n = m.normals[v];
        Vec3 t = normalize(tu[v] - n * dot(n, tu[v]));
        if (dot(t, t) == 0) { // no usable uv gradient: any tangent orthogonal to n
            t = normalize(std::abs(n.x) < 0.9f ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
        }
        // Texture "up" is -v (v grows downwards).
        const float w = dot(cross(n, t), -tv[v]) < 0 ? -1.0f : 1.0f;
        m.tangents[v] = {t.x, t.y, t.z, w};
    }
}
} // namespace

Mesh build_mesh(std::span<const Vec3> positions, const std::vector<MeshCorner>& corners, float crease_angle) {
    const std::size_t tri_count = corners.size() / 3;
    std::vector<Vec3> face_normal;
    std::vector<std::uint32_t> faces; // indices of non-degenerate triangles
    face_normal.reserve(tri_count);
    faces.reserve(tri_count);
    for (std::size_t t = 0; t < tri_count; ++t) {
        const Vec3 a = positions[corners[3 * t].position], b = positions[corners[3 * t + 1].position],
                   c = positions[corners[3 * t + 2].position];
        const Vec3 n = cross(b - a, c - a);
        if (!(dot(n, n) > 0)) continue;
        faces.push_back(static_cast<std::uint32_t>(t));
        face_normal.push_back(normalize(n));
    }

    // Faces around each position (CSR), only needed when some corner lacks a normal.
    bool need_generated = false;
    for (std::uint32_t t : faces)
        for (int k = 0; k < 3; ++k) need_generated |= !corners[3 * t + k].normal.has_value();
    std::vector<std::uint32_t> start, around;
    if (need_generated) {
        start.assign(positions.size() + 1, 0);
        for (std::uint32_t t : faces)
            for (int k = 0; k < 3; ++k) ++start[corners[3 * t + k].position + 1];
        for (std::size_t i = 0; i < positions.size(); ++i) start[i + 1] += start[i];
        around.resize(start.back());
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::uint32_t f = 0; f < faces.size(); ++f)
            for (int k = 0; k < 3; ++k) around[fill[corners[3 * faces[f] + k].position]++] = f;
    }
    const float cos_crease = std::cos(crease_angle);
    // The angle of face `around[i]` at position `p`, times its normal.
    const auto weighted = [&](std::uint32_t p, std::uint32_t i) {
        const std::uint32_t g = around[i], t = faces[g];
        int at = 0;
        while (corners[3 * t + at].position != p) ++at;
        const Vec3 a = positions[corners[3 * t + (at + 1) % 3].position];
        const Vec3 b = positions[corners[3 * t + (at + 2) % 3].position];
        return face_normal[g] * corner_angle(positions[p], a, b);
    };
    // Positions of high valence: the normal of each face there from groups (see kExactValence):
    // the faces of one cell are summed once, and a face adds up the sums of the cells whose mean
    // normal lies within the crease angle of its own normal (its own cell always).
    std::vector<Vec3> grouped(need_generated ? around.size() : 0);
    for (std::uint32_t p = 0; need_generated && p < positions.size(); ++p) {
        if (start[p + 1] - start[p] <= kExactValence) continue;
        std::unordered_map<int, std::size_t> slot;
        std::vector<std::pair<Vec3, Vec3>> cells; // (sum of normals, then their mean; weighted sum)
        std::vector<std::uint32_t> cell_of(start[p + 1] - start[p]);
        for (std::uint32_t i = start[p]; i < start[p + 1]; ++i) {
            const auto [it, added] = slot.try_emplace(normal_cell(face_normal[around[i]]), cells.size());
            if (added) cells.push_back({});
            cells[it->second].first += face_normal[around[i]];
            cells[it->second].second += weighted(p, i);
            cell_of[i - start[p]] = static_cast<std::uint32_t>(it->second);
        }
        for (auto& c : cells) c.first = normalize(c.first);
        for (std::uint32_t i = start[p]; i < start[p + 1]; ++i) {
            const Vec3 nf = face_normal[around[i]];
            const std::uint32_t own = cell_of[i - start[p]];
            Vec3 n;
            for (std::size_t b = 0; b < cells.size(); ++b)
                if (b == own || dot(nf, cells[b].first) >= cos_crease) n += cells[b].second;
            grouped[i] = normalize(n);
        }
    }

    bool has_uvs = false;
    for (const MeshCorner& c : corners) has_uvs |= c.uv.has_value();
    Mesh mesh;
    mesh.indices.reserve(faces.size() * 3);
    std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> vertex_of;
    vertex_of.reserve(faces.size() * 2);
    for (std::uint32_t f = 0; f < faces.size(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const MeshCorner& c = corners[3 * faces[f] + k];
            Vec3 n;
            if (c.normal) {
                n = normalize(*c.normal);
                if (dot(n, n) == 0) n = face_normal[f];
            } else if (start[c.position + 1] - start[c.position] > kExactValence) {
                // `around` lists the faces of a position in increasing order: find f there.
                const auto first = around.begin() + start[c.position], last = around.begin() + start[c.position + 1];
                n = grouped[static_cast<std::size_t>(std::lower_bound(first, last, f) - around.begin())];
                if (dot(n, n) == 0) n = face_normal[f];
            } else {
                for (std::uint32_t i = start[c.position]; i < start[c.position + 1]; ++i) {
                    const std::uint32_t g = around[i];
                    if (g != f && dot(face_normal[g], face_normal[f]) < cos_crease) continue;
                    n += weighted(c.position, i); // the angle of face g at this position weights its normal
                }
                n = normalize(n);
                if (dot(n, n) == 0) n = face_normal[f];
            }
            const Vec2 uv = c.uv.value_or(Vec2{0, 0});
            const VertexKey key{c.position, {bits(n.x), bits(n.y), bits(n.z), bits(uv.x), bits(uv.y)}};
            auto [it, inserted] = vertex_of.try_emplace(key, static_cast<std::uint32_t>(mesh.positions.size()));
            if (inserted) {
                mesh.positions.push_back(positions[c.position]);
                mesh.normals.push_back(n);
                if (has_uvs) mesh.uvs.push_back(uv);
            }
            mesh.indices.push_back(it->second);
        }
    }
    if (has_uvs) generate_tangents(mesh);
    return mesh;
}

namespace {
// A corner's vertex value (normal, uv) and whether its normal was its own (false: the normal had
// no length and the triangle's stands in).
struct Vertex {
    Vec3 n;
    Vec2 uv;
    bool own_normal;
};
// The normal and uv indices a vertex was made from ({-1, -1}: not its own normal).
struct Source {
    std::int32_t normal, uv;
    bool operator==(const Source&) const = default;
};
constexpr std::uint32_t kNone = 0xFFFFFFFFu;
constexpr std::size_t kPartTriangles = std::size_t{1} << 18;

// The vertices made so far: the first at each position (in the range lo..lo + range), the
// indices it was made from, and the others by value in a hash table.
// (Its arrays, and a part's position indices, on the pool of huge_pages.h: freed when the mesh is
// built, they are memory the first frame reuses.)
struct VertexTable {
    std::uint32_t lo = 0;
    detail::HugeVector<std::uint32_t> first;
    detail::HugeVector<Source> source;
    std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> others;
    bool has_uvs = false;
    VertexTable() = default;
    VertexTable(std::uint32_t lo_, std::size_t range, bool uvs) : lo(lo_), first(range, kNone), has_uvs(uvs) {}
};

// A mesh being built, with the position index of each of its vertices.
struct Part {
    VertexTable table;
    Mesh mesh;
    detail::HugeVector<std::uint32_t> position;
    void reserve(std::size_t n) {
        detail::reserve_huge(mesh.positions, n);
        detail::reserve_huge(mesh.normals, n);
        if (table.has_uvs) detail::reserve_huge(mesh.uvs, n);
        table.source.reserve(n);
        position.reserve(n);
    }
    // The vertex at position p with the value `value()` (called only when needed): the first
    // vertex at p when made from the same indices or of the same value, else the one of this
    // value from the hash table, else a new one.
    template <class Value>
    std::uint32_t vertex(std::uint32_t p, Source src, std::span<const Vec3> positions, const Value& value) {
        std::uint32_t& at = table.first[p - table.lo];
        if (at != kNone && src.normal >= 0 && table.source[at] == src) return at;
        const Vertex v = value();
        const std::array<std::uint32_t, 5> key{bits(v.n.x), bits(v.n.y), bits(v.n.z), bits(v.uv.x), bits(v.uv.y)};
        const auto next = static_cast<std::uint32_t>(mesh.positions.size());
        std::uint32_t id = next;
        if (at == kNone) {
            at = next;
        } else {
            const Vec3 n = mesh.normals[at];
            const Vec2 uv = table.has_uvs ? mesh.uvs[at] : Vec2{0, 0};
            if (std::array<std::uint32_t, 5>{bits(n.x), bits(n.y), bits(n.z), bits(uv.x), bits(uv.y)} == key) {
                id = at;
            } else {
                VertexKey full{p, {}};
                std::copy(key.begin(), key.end(), full.n);
                id = table.others.try_emplace(full, next).first->second;
            }
        }
        if (id == next) {
            mesh.positions.push_back(positions[p]);
            mesh.normals.push_back(v.n);
            if (table.has_uvs) mesh.uvs.push_back(v.uv);
            table.source.push_back(v.own_normal ? src : Source{-1, -1});
            position.push_back(p);
        }
        return id;
    }
};
} // namespace

Mesh build_mesh(std::span<const Vec3> positions, std::span<const Vec3> normals, std::span<const Vec2> uvs,
                std::span<const IndexedCorner> corners, float crease_angle) {
    const bool has_uvs = std::any_of(corners.begin(), corners.end(), [](const IndexedCorner& c) { return c.uv >= 0; });
    if (!std::all_of(corners.begin(), corners.end(), [](const IndexedCorner& c) { return c.normal >= 0; })) {
        std::vector<MeshCorner> values(corners.size());
        for (std::size_t i = 0; i < corners.size(); ++i) {
            const IndexedCorner& c = corners[i];
            values[i] = {c.position, c.normal >= 0 ? std::optional(normals[c.normal]) : std::nullopt,
                         c.uv >= 0 ? std::optional(uvs[c.uv]) : std::nullopt};
        }
        return build_mesh(positions, values, crease_angle);
    }
    // Positions are looked up in the range the corners use (a group of a large file uses a
    // small part of its positions).
    std::uint32_t lo = 0xFFFFFFFFu, hi = 0;
    for (const IndexedCorner& c : corners) lo = std::min(lo, c.position), hi = std::max(hi, c.position);
    // Large meshes are built in parts of kPartTriangles on their own threads, each with its own
    // vertices; the parts' vertices are then matched against the vertices before them in order,
    // which numbers them exactly as one pass over all corners does.
    const std::size_t tris = corners.size() / 3;
    const std::size_t nparts = std::max<std::size_t>(1, (tris + kPartTriangles / 2) / kPartTriangles);
    std::vector<Part> parts(nparts);
    tbb::parallel_for(std::size_t{0}, nparts, [&](std::size_t k) {
        Part& part = parts[k];
        const std::size_t t0 = tris * k / nparts, t1 = tris * (k + 1) / nparts;
        // Part 0 gathers the others, so its table spans every position the mesh uses; the
        // others look up only the positions of their own corners (a narrow range in a coherent
        // file), and drop their tables when done, so the memory held stays about one table per
        // thread, not one whole-mesh table per part.
        std::uint32_t plo = lo, phi = hi;
        if (k > 0) {
            plo = 0xFFFFFFFFu, phi = 0;
            for (std::size_t i = 3 * t0; i < 3 * t1; ++i)
                plo = std::min(plo, corners[i].position), phi = std::max(phi, corners[i].position);
        }
        const std::size_t prange = t1 > t0 ? std::size_t{phi} - plo + 1 : 0;
        part.table = VertexTable(plo, prange, has_uvs);
        const std::size_t expect = std::min(prange, 3 * (t1 - t0));
        detail::reserve_huge(part.mesh.indices, 3 * (k == 0 ? tris : t1 - t0)); // part 0 gathers them all
        part.reserve(expect);
        for (std::size_t t = t0; t < t1; ++t) {
            const IndexedCorner* c = &corners[3 * t];
            const Vec3 a = positions[c[0].position], b = positions[c[1].position], e = positions[c[2].position];
            const Vec3 ng = cross(b - a, e - a);
            if (!(dot(ng, ng) > 0)) continue;
            for (int k3 = 0; k3 < 3; ++k3) {
                const IndexedCorner& ck = c[k3];
                part.mesh.indices.push_back(part.vertex(ck.position, {ck.normal, ck.uv}, positions, [&] {
                    Vertex v{normalize(normals[static_cast<std::size_t>(ck.normal)]),
                             ck.uv >= 0 ? uvs[static_cast<std::size_t>(ck.uv)] : Vec2{0, 0}, true};
                    if (dot(v.n, v.n) == 0) v = {normalize(ng), v.uv, false};
                    return v;
                }));
            }
        }
        if (k > 0) { // the merge needs the parts' source and position only (freed: `= {}` would keep the memory)
            decltype(part.table.first)().swap(part.table.first);
            decltype(part.table.others)().swap(part.table.others);
        }
    });
    Part& whole = parts[0];
    for (std::size_t k = 1; k < nparts; ++k) {
        Part& part = parts[k];
        std::vector<std::uint32_t> id(part.mesh.positions.size());
        for (std::uint32_t v = 0; v < id.size(); ++v)
            id[v] = whole.vertex(part.position[v], part.table.source[v], positions, [&] {
                return Vertex{part.mesh.normals[v], has_uvs ? part.mesh.uvs[v] : Vec2{0, 0},
                              part.table.source[v].normal >= 0};
            });
        const std::size_t at = whole.mesh.indices.size();
        whole.mesh.indices.resize(at + part.mesh.indices.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, part.mesh.indices.size(), 1 << 16), [&](const auto& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) whole.mesh.indices[at + i] = id[part.mesh.indices[i]];
        });
        part = Part{};
    }
    Mesh mesh = std::move(whole.mesh);
    if (has_uvs) generate_tangents(mesh);
    return mesh;
}

Mesh make_sphere(float radius, int segments) {
    segments = std::max(segments, 3);
    const int rings = std::max(segments / 2, 2);
    Mesh m;
    auto add = [&](Vec3 n) {
        m.positions.push_back(n * radius);
        m.normals.push_back(n);
    };
    add({0, 1, 0});
    for (int r = 1; r < rings; ++r) {
        const float theta = kPi * static_cast<float>(r) / static_cast<float>(rings);
        for (int s = 0; s < segments; ++s) {
            const float phi = 2 * kPi * static_cast<float>(s) / static_cast<float>(segments);
            add({std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)});
        }
    }
    add({0, -1, 0});
    const auto ring = [&](int r, int s) { return static_cast<std::uint32_t>(1 + (r - 1) * segments + s % segments); };
    const auto bottom = static_cast<std::uint32_t>(m.positions.size() - 1);
    for (int s = 0; s < segments; ++s) {
        m.indices.insert(m.indices.end(), {0u, ring(1, s), ring(1, s + 1)});
        for (int r = 1; r + 1 < rings; ++r) {
            m.indices.insert(m.indices.end(), {ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
            m.indices.insert(m.indices.end(), {ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
        }
        m.indices.insert(m.indices.end(), {ring(rings - 1, s), bottom, ring(rings - 1, s + 1)});
    }
    return m;
}

Mesh make_plane(float size, int squares, int parity) {
    squares = std::max(squares, 1);
    const float h = size / 2, step = size / static_cast<float>(squares);
    const auto coord = [&](int i) { return i == squares ? h : -h + step * static_cast<float>(i); };
    Mesh m;
    for (int j = 0; j < squares; ++j)
        for (int i = 0; i < squares; ++i) {
            if (parity >= 0 && (i + j) % 2 != parity) continue;
            const auto base = static_cast<std::uint32_t>(m.positions.size());
            const float x0 = coord(i), x1 = coord(i + 1), z0 = coord(j), z1 = coord(j + 1);
            m.positions.insert(m.positions.end(), {{x0, 0, z0}, {x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}});
            m.normals.insert(m.normals.end(), 4, Vec3{0, 1, 0});
            m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
    return m;
}

Mesh make_box(Vec3 size) {
    const Vec3 h = size * 0.5f;
    std::vector<Vec3> p;
    for (int i = 0; i < 8; ++i) p.push_back({(i & 1) ? h.x : -h.x, (i & 2) ? h.y : -h.y, (i & 4) ? h.z : -h.z});
    // Six faces, counter-clockwise seen from outside; flat normals by a zero crease angle.
    const std::uint32_t quads[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3},
                                       {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
    std::vector<MeshCorner> corners;
    for (const auto& q : quads)
        for (std::uint32_t k : {q[0], q[1], q[2], q[0], q[2], q[3]}) corners.push_back({k, std::nullopt, std::nullopt});
    return build_mesh(p, corners, 0.0f);
}

} // namespace shade
