// The batch kernel: the shared equations of lighting_kernel.h instantiated for eight lanes,
// compiled for AVX-512, AVX2+FMA and baseline x86-64 (SHADE_SIMD_KERNEL).
#include "shading/batch_shading.h"

namespace shade {

namespace detail {
struct BatchJob {
    const Material* material;
    Rgb ambient; // k_a La
    const kernel::LightParams* lights;
    const kernel::LightTerms* terms; // the material's, one per light
    std::size_t nlights;
    LightingEquation equation;
    const Viewer* viewer;
    ShadeLanes lanes;
    std::size_t count; // vectors
};

SHADE_SIMD_KERNEL void shade_batch_kernel(const BatchJob* job) {
    using F = simd::f32x8;
    using kernel::V3;
    constexpr MathMode kFast = MathMode::fast;
    const Material& m = *job->material;
    const Viewer& viewer = *job->viewer;
    for (std::size_t j = 0, o = 0; j < job->count; ++j, o += simd::kLanes) {
        const ShadeLanes& b = job->lanes;
        const V3<F> p{simd::load(b.px + o), simd::load(b.py + o), simd::load(b.pz + o)};
        const V3<F> n = kernel::normalize(V3<F>{simd::load(b.nx + o), simd::load(b.ny + o), simd::load(b.nz + o)});
        const V3<F> v = kernel::normalize(viewer.perspective ? kernel::splat3<F>(viewer.eye) - p
                                                             : kernel::splat3<F>(viewer.to_viewer));
        V3<F> ambient = kernel::splat3<F>(job->ambient), diffuse{F{}, F{}, F{}}, specular{F{}, F{}, F{}};
        for (std::size_t k = 0; k < job->nlights; ++k) {
            const kernel::LightParams& lp = job->lights[k];
            const kernel::LightTerms& lt = job->terms[k];
            const kernel::Incidence<F> inc = kernel::incidence<F>(lp, p, kFast);
            kernel::ambient(ambient, lt.ambient, inc.attenuation, inc.spot, job->equation);
            const kernel::Direct<F> d = kernel::direct<F>(m, lt, inc.l, inc.attenuation * inc.spot * 1.0f, n, v, kFast);
            diffuse = diffuse + d.diffuse;
            specular = specular + d.specular;
        }
        const simd::i32x8 emits = m.two_sided_emission ? simd::splat_i(-1) : simd::load(b.back + o) == 0;
        const V3<F> emission = kernel::select3(emits, kernel::splat3<F>(m.emission), V3<F>{F{}, F{}, F{}});
        const V3<F> total = emission + ambient + diffuse + specular; // ShadingTerms::total's order
        simd::store(b.r + o, total.x);
        simd::store(b.g + o, total.y);
        simd::store(b.b + o, total.z);
    }
}
} // namespace detail

void BatchShader::reset(const LightingEnvironment& env, const Viewer& viewer, std::span<const Material> materials) {
    m_materials = materials;
    m_equation = env.equation;
    m_viewer = viewer;
    m_lights.clear();
    for (const Light& l : env.lights) m_lights.push_back(kernel::light_params(l));
    m_terms.clear();
    m_ambient.clear();
    for (const Material& m : materials) {
        m_ambient.push_back(m.ambient * env.ambient);
        for (const kernel::LightParams& lp : m_lights) m_terms.push_back(kernel::light_terms(m, lp.color));
    }
}

bool BatchShader::accepts(const Material& m) {
    const bool classic = m.model == ReflectionModel::lambert || m.model == ReflectionModel::phong ||
                         m.model == ReflectionModel::blinn_phong;
    return classic && !has_textures(m) && !(m.fresnel_specular && m.model != ReflectionModel::lambert);
}

void BatchShader::shade(std::uint32_t material, const ShadeLanes& lanes, std::size_t count) const {
    const std::size_t nlights = m_lights.size();
    const detail::BatchJob job{&m_materials[material],
                               m_ambient[material],
                               m_lights.data(),
                               m_terms.data() + material * nlights,
                               nlights,
                               m_equation,
                               &m_viewer,
                               lanes,
                               count};
    detail::shade_batch_kernel(&job);
}

} // namespace shade
