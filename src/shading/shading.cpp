// Light evaluation and the two lighting equations (the lecture's and OpenGL 2.1's). The
// per-light dispatch over the Light variant happens here and nowhere else.
#include "shade/shading.h"

namespace shade {

namespace {
template <class... F> struct Overload : F... { using F::operator()...; };
template <class... F> Overload(F...) -> Overload<F...>;

LightIncidence local_incidence(Vec3 light_pos, const Attenuation& att, Vec3 p) {
    const Vec3 to_light = light_pos - p;
    LightIncidence inc;
    inc.distance = length(to_light);
    inc.l = inc.distance > 0 ? to_light / inc.distance : Vec3{0, 0, 0};
    inc.attenuation = distance_attenuation(att, inc.distance);
    return inc;
}
} // namespace

LightIncidence light_incidence(const Light& light, Vec3 p) {
    return std::visit(Overload{
                          [](const DirectionalLight& d) {
                              LightIncidence inc;
                              inc.l = -d.direction;
                              return inc;
                          },
                          [&](const PointLight& pt) { return local_incidence(pt.position, pt.attenuation, p); },
                          [&](const SpotLight& s) {
                              LightIncidence inc = local_incidence(s.position, s.attenuation, p);
                              inc.spot = spot_factor(dot(-inc.l, s.direction), std::cos(s.cutoff), s.exponent);
                              return inc;
                          },
                      },
                      light);
}

const LightColor& light_color(const Light& light) {
    return std::visit([](const auto& l) -> const LightColor& { return l.color; }, light);
}

ShadingTerms shade_terms(const Material& m, Vec3 p, Vec3 n, Vec3 v, const LightingEnvironment& env) {
    ShadingTerms t{m.emission, m.ambient * env.ambient, {}, {}};
    for (const Light& light : env.lights) {
        const LightIncidence inc = light_incidence(light, p);
        const LightColor& c = light_color(light);
        const float scale = inc.attenuation * inc.spot;
        // Lecture: the per-light ambient k_a L_a,k is outside attenuation and spot;
        // OpenGL 2.1 (2.14.1): it is inside both.
        t.ambient += m.ambient * c.ambient * (env.equation == LightingEquation::opengl ? scale : 1.0f);
        const float n_dot_l = lambert(n, inc.l);
        if (n_dot_l <= 0 || scale == 0) continue;
        t.diffuse += m.diffuse * c.diffuse * (scale * n_dot_l);
        t.specular += m.specular * c.specular * (scale * specular_lobe(m.model, n, inc.l, v, m.shininess));
    }
    return t;
}

} // namespace shade
