// Newell's teapot as bicubic Bezier patches: evaluation, exact normals and tessellation.
// Normals are the normalised cross product of the partial derivatives (do Carmo 1976, §2-4);
// where a patch is degenerate (the lid's tip, the bottom's centre) the derivative vanishes and
// the normal is taken at a point nudged into the patch, its limit along the surface.
#include <cmath>
#include <map>
#include <tuple>

#include "shade/geometry.h"
#include "teapot_data.h"

namespace shade {

namespace {
struct Basis {
    float b[4], d[4]; // cubic Bernstein polynomials and their derivatives at t
};
Basis bernstein(float t) {
    const float s = 1 - t;
    return {{s * s * s, 3 * t * s * s, 3 * t * t * s, t * t * t},
            {-3 * s * s, 3 * s * s - 6 * t * s, 6 * t * s - 3 * t * t, 3 * t * t}};
}
struct PatchPoint {
    Vec3 p, du, dv;
};
PatchPoint eval_patch(const Vec3 (&cp)[4][4], float u, float v) {
    const Basis bu = bernstein(u), bv = bernstein(v);
    PatchPoint r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            r.p += cp[i][j] * (bu.b[i] * bv.b[j]);
            r.du += cp[i][j] * (bu.d[i] * bv.b[j]);
            r.dv += cp[i][j] * (bu.b[i] * bv.d[j]);
        }
    return r;
}
} // namespace

Mesh make_teapot(int subdivisions) {
    const int n = std::max(subdivisions, 1);
    std::vector<Vec3> positions;
    std::vector<MeshCorner> corners;
    // Patch borders are evaluated from different control rows; weld equal points (to 1e-5 of
    // the teapot's size) so shared edges are bit-identical and the rasterizer stays watertight.
    std::map<std::tuple<long, long, long>, std::uint32_t> welded;
    auto weld = [&](Vec3 p) {
        const auto key = std::make_tuple(std::lround(p.x * 1e5f), std::lround(p.y * 1e5f), std::lround(p.z * 1e5f));
        auto [it, inserted] = welded.try_emplace(key, static_cast<std::uint32_t>(positions.size()));
        if (inserted) positions.push_back(p);
        return it->second;
    };
    std::vector<std::uint32_t> grid_pos((n + 1) * (n + 1));
    std::vector<Vec3> grid_n((n + 1) * (n + 1));
    for (const auto& patch : detail::kTeapotPatches) {
        Vec3 cp[4][4];
        for (int k = 0; k < 16; ++k) {
            const auto& q = detail::kTeapotPoints[patch[k]];
            cp[k / 4][k % 4] = {q[0], q[2], -q[1]}; // z-up to y-up: rotate -90 degrees about x
        }
        for (int i = 0; i <= n; ++i)
            for (int j = 0; j <= n; ++j) {
                const float u = static_cast<float>(i) / n, v = static_cast<float>(j) / n;
                const PatchPoint pp = eval_patch(cp, u, v);
                Vec3 nrm = cross(pp.du, pp.dv);
                const float ldu = length(pp.du), ldv = length(pp.dv);
                if (!(std::min(ldu, ldv) > 1e-4f * std::max(ldu, ldv)) || !(dot(nrm, nrm) > 0)) {
                    // Degenerate corner: take the limit from inside the patch.
                    const float e = 1e-3f;
                    const PatchPoint q = eval_patch(cp, std::clamp(u, e, 1 - e), std::clamp(v, e, 1 - e));
                    nrm = cross(q.du, q.dv);
                }
                // The data's (u, v) order gives inward normals; the surface faces outwards.
                grid_n[i * (n + 1) + j] = -normalize(nrm);
                grid_pos[i * (n + 1) + j] = weld(pp.p);
            }
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const int a = i * (n + 1) + j, b = a + (n + 1), c = b + 1, d = a + 1;
                // Counter-clockwise about the outward normal -(du x dv).
                for (int k : {a, c, b, a, d, c}) corners.push_back({grid_pos[k], grid_n[k], std::nullopt});
            }
    }
    return build_mesh(positions, corners, 0.0f);
}

} // namespace shade
