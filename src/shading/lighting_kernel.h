// The lighting equations of the classic reflection models (lambert, Phong, Blinn-Phong) for
// every light type, written once as templates over a lane type F: float for the scalar path
// (light_incidence, add_light_ambient, add_light_direct in shading.cpp) and simd::f32x8 for the
// batch kernels (batch_shading.cpp: eight samples or vertices at a time). A lane mask takes the
// place of each early return of the scalar code, so both compute the same terms
// (docs/theory.md#lighting-equations; the pow per MathMode, #fast-math).
#pragma once

#include <cmath>
#include <type_traits>

#include "math/fast_math.h"
#include "math/lanes.h"
#include "shade/shading.h"

namespace shade::kernel {

using fast::select;
// c (a constant colour) times s, added to `acc`.
template <class F> [[gnu::always_inline]] inline void add_scaled(V3<F>& acc, Vec3 c, F s) {
    acc.x += c.x * s;
    acc.y += c.y * s;
    acc.z += c.z * s;
}

// x^y for x >= 0 and an exponent y >= 0 of the scene (shininess, spot exponent) per MathMode:
// the C library's, or the fast one, which is square and multiply for an integer exponent up to
// fast::kMaxSquaringExponent (0 for x <= 0 and NaN, as fast::pow) and exp2(y log2 x) otherwise.
// The batch kernels run the fast one only (exact renders take the scalar path).
template <class F> [[gnu::always_inline]] inline F pow(F x, float y, MathMode m) {
    if constexpr (std::is_same_v<F, float>)
        if (m == MathMode::exact) return std::pow(x, y);
    if (y >= 1 && y <= fast::kMaxSquaringExponent && y == static_cast<float>(static_cast<unsigned>(y)))
        return select(x > 0.0f, fast::pow_int(x, static_cast<unsigned>(y)), F{});
    return fast::pow(x, fast::broadcast<F>(y));
}
// sqrt(x) and 1 / sqrt(x) for x > 0, in both MathModes: the square root and a division, each
// correctly rounded (one vector instruction each in the batch kernels, which is faster there than
// any series of our own: see docs/theory.md#fast-math).
template <class F> [[gnu::always_inline]] inline void sqrt_and_inverse(F x, F& root, F& inv) {
    root = simd::sqrt_exact(x);
    inv = 1.0f / root;
}

/// One light with what its incidence needs, flattened once per frame (or per call on the scalar
/// path): the variant's fields plus the cosines of the spot's cones.
struct LightParams {
    enum Type { directional, point, spot } type = directional;
    Vec3 position, direction;
    Attenuation attenuation;
    float cos_outer = -1, cos_inner = 1, exponent = 0;
    bool fade = false; // the spot has an inner cone (spot_cone_fade)
    LightColor color;
};
LightParams light_params(const Light& light);

/// distance_attenuation: 1 / (kc + kl d + kq d^2), 0 where the denominator is not positive.
template <class F> [[gnu::always_inline]] inline F distance_attenuation(const Attenuation& a, F d) {
    // Constant only: kc + 0 d + 0 d^2 is kc exactly for finite d, and no fall-off at all is also
    // the answer for an infinite (or NaN) distance, which the general form would make 0.
    if (a.linear == 0 && a.quadratic == 0) return fast::broadcast<F>(a.constant > 0 ? 1.0f / a.constant : 0.0f);
    const F denom = a.constant + a.linear * d + a.quadratic * d * d;
    return select(denom > 0.0f, 1.0f / select(denom > 0.0f, denom, F{} + 1.0f), F{});
}
/// spot_factor inside the cone: (cos theta_s)^alpha (the caller tests the cut-off).
template <class F> [[gnu::always_inline]] inline F spot_power(F cos_s, float exponent, MathMode m) {
    return pow(fast::max(cos_s, F{}), exponent, m);
}
/// spot_cone_fade: t^2, t = clamp((cos_s - cos_outer) / max(0.001, cos_inner - cos_outer), 0, 1).
template <class F> [[gnu::always_inline]] inline F spot_cone_fade(F cos_s, float cos_inner, float cos_outer) {
    const F t = fast::min(fast::max((cos_s - cos_outer) / std::max(0.001f, cos_inner - cos_outer), F{}), F{} + 1.0f);
    return t * t;
}
/// Phong's lobe max(r.v, 0)^alpha, r = 2 (n.l) n - l the mirror of l about n.
template <class F>
[[gnu::always_inline]] inline F phong_lobe(V3<F> n, V3<F> l, V3<F> v, F n_dot_l, float alpha, MathMode m) {
    const V3<F> r = n * (2.0f * n_dot_l) - l;
    return pow(fast::max(dot(r, v), F{}), alpha, m);
}
/// Blinn-Phong's lobe max(n.h, 0)^alpha, h = (l + v) / |l + v|; 0 where l = -v (no half vector).
template <class F>
[[gnu::always_inline]] inline F blinn_phong_lobe(V3<F> n, V3<F> l, V3<F> v, float alpha, MathMode m) {
    const V3<F> hv = l + v;
    const auto defined = dot(hv, hv) > 0.0f;
    return select(defined, pow(fast::max(dot(n, normalize(hv)), F{}), alpha, m), F{});
}

template <class F> struct Incidence {
    V3<F> l;       // unit, towards the light
    F distance;    // infinite for directional lights
    F attenuation; // distance_attenuation
    F spot;        // spot_factor (x spot_cone_fade)
};

/// light_incidence (lecture, "Point Light", "Spotlight"; theory.md#lights) at points p.
template <class F> [[gnu::always_inline]] inline Incidence<F> incidence(const LightParams& lp, V3<F> p, MathMode m) {
    Incidence<F> inc;
    if (lp.type == LightParams::directional) {
        inc.l = splat3<F>(-lp.direction);
        inc.distance = F{} + INFINITY;
        inc.attenuation = F{} + 1.0f;
        inc.spot = F{} + 1.0f;
        return inc;
    }
    const V3<F> to_light = splat3<F>(lp.position) - p;
    const F d2 = dot(to_light, to_light);
    const auto ok = d2 > 0.0f;
    F d, inv_d;
    sqrt_and_inverse(select(ok, d2, F{} + 1.0f), d, inv_d);
    inc.distance = select(ok, d, F{});
    inc.l = select3(ok, to_light * inv_d, V3<F>{F{}, F{}, F{}});
    inc.attenuation = distance_attenuation(lp.attenuation, inc.distance);
    inc.spot = F{} + 1.0f;
    if (lp.type == LightParams::spot) {
        // spot_factor: (cos theta_s)^alpha inside the cone (on the cut-off included), 0 outside.
        const F cos_s = -dot(inc.l, splat3<F>(lp.direction));
        const auto inside = cos_s >= lp.cos_outer;
        if (!fast::any(inside)) { // every lane outside the cone: no pow to take
            inc.spot = F{};
            return inc;
        }
        inc.spot = select(inside, spot_power(cos_s, lp.exponent, m), F{});
        if (lp.fade) inc.spot = inc.spot * spot_cone_fade(cos_s, lp.cos_inner, lp.cos_outer);
    }
    return inc;
}

/// The colour products of a material's terms for one light: formed once per frame and material
/// for the batch kernels (BatchShader), per call on the scalar path.
struct LightTerms {
    Rgb ambient;  // k_a L_a,k
    Rgb diffuse;  // k_d L_d,k
    Rgb specular; // k_s L_s,k
};
inline LightTerms light_terms(const Material& m, const LightColor& c) {
    return {m.ambient * c.ambient, m.diffuse * c.diffuse, m.specular * c.specular};
}

/// add_light_ambient: k_a L_a,k, outside attenuation and spot (lecture) or inside both (OpenGL).
template <class F>
[[gnu::always_inline]] inline void ambient(V3<F>& acc, const Rgb& ka_la, F attenuation, F spot, LightingEquation eq) {
    if (ka_la == Rgb{}) return; // (adds +0 to a sum that is not -0)
    if (eq == LightingEquation::opengl)
        add_scaled(acc, ka_la, attenuation * spot);
    else
        add_scaled(acc, ka_la, F{} + 1.0f);
}

/// Whether a light needs a shadow ray at a point: it lights the side the normal faces (n.l > 0,
/// or NaN, which is left to the shadow ray as lambert(n, l) leaves it) with a non-zero scale
/// (attenuation x spot). One point (a bool) or a lane mask.
template <class F> [[gnu::always_inline]] inline auto casts_shadow(F n_dot_l, F scale) {
    return ((n_dot_l <= 0.0f) == 0) & (scale != 0.0f);
}

template <class F> struct Direct { V3<F> diffuse, specular; };

/// The diffuse and specular terms of one light for the classic models (add_light_direct without
/// pbr and the Fresnel weight), `lt` the light's terms for `mat`: kd Ld scale max(n.l, 0) and
/// ks Ls scale lobe, only where n.l > 0
/// and scale != 0, scale = attenuation x spot x weight; the lobe is Phong's max(r.v, 0)^alpha or
/// Blinn-Phong's max(n.h, 0)^alpha (0 where l + v = 0), times pi N(alpha) n.l when normalised
/// (theory.md#reflection-models, #normalised-lobes). n, v unit.
template <class F>
[[gnu::always_inline]] inline Direct<F> direct(const Material& mat, const LightTerms& lt, V3<F> l, F scale, V3<F> n,
                                               V3<F> v, MathMode m) {
    const F n_dot_l = dot(n, l);
    const auto lit = (n_dot_l > 0.0f) & (scale != 0.0f);
    Direct<F> d{{F{}, F{}, F{}}, {F{}, F{}, F{}}};
    if (!fast::any(lit)) return d; // every lane unlit: nothing to add
    add_scaled(d.diffuse, lt.diffuse, select(lit, scale * n_dot_l, F{}));
    if (mat.model != ReflectionModel::phong && mat.model != ReflectionModel::blinn_phong) return d;
    F lobe = mat.model == ReflectionModel::phong ? phong_lobe(n, l, v, n_dot_l, mat.shininess, m)
                                                 : blinn_phong_lobe(n, l, v, mat.shininess, m);
    if (mat.normalized) lobe = lobe * (kPi * specular_normalization(mat.model, mat.shininess) * n_dot_l);
    add_scaled(d.specular, lt.specular, select(lit, scale * lobe, F{}));
    return d;
}

} // namespace shade::kernel
