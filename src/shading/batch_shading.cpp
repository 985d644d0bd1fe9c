// The batch kernel: the shared equations of lighting_kernel.h instantiated for eight lanes,
// compiled for AVX2+FMA and for baseline x86-64 (SHADE_SIMD_KERNEL).
#include "shading/batch_shading.h"

namespace shade {

namespace detail {
SHADE_SIMD_KERNEL void shade_batch_kernel(const Material& m, const kernel::LightParams* lights, std::size_t nlights,
                                          const Rgb& global_ambient, LightingEquation eq, const Viewer& viewer,
                                          const ShadeLanes& b) {
    using F = simd::f32x8;
    using kernel::V3;
    constexpr MathMode kFast = MathMode::fast;
    const V3<F> p{simd::load(b.px), simd::load(b.py), simd::load(b.pz)};
    const V3<F> n = kernel::normalize(V3<F>{simd::load(b.nx), simd::load(b.ny), simd::load(b.nz)}, kFast);
    const V3<F> v = kernel::normalize(
        viewer.perspective ? kernel::splat3<F>(viewer.eye) - p : kernel::splat3<F>(viewer.to_viewer), kFast);
    V3<F> ambient = kernel::splat3<F>(m.ambient * global_ambient), diffuse{F{}, F{}, F{}}, specular{F{}, F{}, F{}};
    for (std::size_t k = 0; k < nlights; ++k) {
        const kernel::LightParams& lp = lights[k];
        const kernel::Incidence<F> inc = kernel::incidence<F>(lp, p, kFast);
        kernel::ambient(ambient, m, lp.color, inc.attenuation, inc.spot, eq);
        const kernel::Direct<F> d =
            kernel::direct<F>(m, lp.color, inc.l, inc.attenuation * inc.spot * 1.0f, n, v, kFast);
        diffuse = diffuse + d.diffuse;
        specular = specular + d.specular;
    }
    const simd::i32x8 emits = m.two_sided_emission ? simd::splat_i(-1) : simd::load(b.back) == 0;
    const V3<F> emission = kernel::select3(emits, kernel::splat3<F>(m.emission), V3<F>{F{}, F{}, F{}});
    const V3<F> total = emission + ambient + diffuse + specular; // ShadingTerms::total's order
    simd::store(b.r, total.x);
    simd::store(b.g, total.y);
    simd::store(b.b, total.z);
}
} // namespace detail

void BatchShader::reset(const LightingEnvironment& env, const Viewer& viewer) {
    m_ambient = env.ambient;
    m_equation = env.equation;
    m_viewer = viewer;
    m_lights.clear();
    for (const Light& l : env.lights) m_lights.push_back(kernel::light_params(l));
}

bool BatchShader::accepts(const Material& m) {
    const bool classic = m.model == ReflectionModel::lambert || m.model == ReflectionModel::phong ||
                         m.model == ReflectionModel::blinn_phong;
    return classic && !has_textures(m) && !(m.fresnel_specular && m.model != ReflectionModel::lambert);
}

void BatchShader::shade(const Material& m, const ShadeLanes& lanes) const {
    detail::shade_batch_kernel(m, m_lights.data(), m_lights.size(), m_ambient, m_equation, m_viewer, lanes);
}

} // namespace shade
