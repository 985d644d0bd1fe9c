// The path tracer's light set (lights.h): emissive triangles and spheres and the environment,
// chosen by power; their densities for multiple importance sampling.
#include "lights.h"

#include <array>

namespace shade::detail {

EnvironmentLight::EnvironmentLight(const Environment& env) : m_env(&env) {
    if (!env.image) return;
    const EnvironmentImage& img = *env.image;
    // Weight each texel by the largest luminance in its 3x3 neighbourhood (so every direction the
    // bilinear lookup can make bright has density) times sin(theta) (its solid angle).
    std::vector<float> w(img.texels.size());
    for (int y = 0; y < img.height; ++y) {
        const float sin_t = std::sin(kPi * (static_cast<float>(y) + 0.5f) / static_cast<float>(img.height));
        for (int x = 0; x < img.width; ++x) {
            float m = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int yy = std::clamp(y + dy, 0, img.height - 1);
                    const int xx = (x + dx + img.width) % img.width;
                    m = std::max(m, luminance(img.texels[static_cast<std::size_t>(yy) * img.width + xx]));
                }
            w[static_cast<std::size_t>(y) * img.width + x] = m * sin_t;
        }
    }
    m_distribution = Distribution2D(w, img.width, img.height);
}

Vec3 EnvironmentLight::sample(Vec2 u, float& pdf) const {
    if (m_distribution.empty()) {
        pdf = kUniformSpherePdf;
        return sample_uniform_sphere(u);
    }
    float pdf_uv;
    const Vec2 uv = m_distribution.sample(u, pdf_uv);
    const float sin_t = std::sin(uv.y * kPi);
    (void)pdf_uv;
    const Vec3 d = environment_from_image(*m_env, environment_direction(uv));
    // The density of the direction as `pdf` computes it, so that a sample on a texel border
    // that rounds into the neighbour reports the same density a BSDF ray would find.
    pdf = sin_t > 0 ? this->pdf(d) : 0.0f;
    return d;
}

float EnvironmentLight::pdf(Vec3 d) const {
    if (m_distribution.empty()) return kUniformSpherePdf;
    const Vec2 uv = environment_uv(environment_to_image(*m_env, d));
    const float sin_t = std::sin(uv.y * kPi);
    return sin_t > 0 ? m_distribution.pdf(uv) / (2 * kPi * kPi * sin_t) : 0.0f;
}

LightSet::LightSet(const Scene& scene) : m_scene(scene), m_first(scene.objects.size(), -1) {
    std::vector<float> power;
    const Bounds3 b = scene.bounds();
    for (std::uint32_t o = 0; o < scene.objects.size(); ++o) {
        const Object& obj = scene.objects[o];
        const Material& m = scene.materials[obj.material];
        if (max_component(m.emission) <= 0) continue;
        const float sides = m.two_sided_emission ? 2.0f : 1.0f;
        m_first[o] = static_cast<std::int64_t>(m_emitters.size());
        if (obj.sphere_radius > 0) {
            const Mat4 inv = inverse(obj.world_from_object);
            m_spheres.push_back({obj.sphere_radius, obj.world_from_object, inv, transpose(inv)});
            m_emitters.push_back({o, 0, -1, static_cast<std::int32_t>(m_spheres.size() - 1)});
            power.push_back(luminance(m.emission) * kPi * sides * emissive_sphere_area(m_spheres.back()));
            continue;
        }
        const Mesh& mesh = scene.meshes[obj.mesh];
        const Mat4 n_from_o = transpose(inverse(obj.world_from_object));
        for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) {
            const std::uint32_t* i = &mesh.indices[3 * t];
            EmissiveTriangle tri;
            tri.p0 = transform_point(obj.world_from_object, mesh.positions[i[0]]);
            tri.p1 = transform_point(obj.world_from_object, mesh.positions[i[1]]);
            tri.p2 = transform_point(obj.world_from_object, mesh.positions[i[2]]);
            const Vec3 c = cross(tri.p1 - tri.p0, tri.p2 - tri.p0);
            tri.area = 0.5f * length(c);
            tri.normal = tri.area > 0 ? normalize(c) : Vec3{0, 0, 1};
            m_triangles.push_back(tri);
            std::array<Vec3, 3> vn{};
            if (!mesh.normals.empty())
                for (int k = 0; k < 3; ++k) vn[k] = normalize(transform_vector(n_from_o, mesh.normals[i[k]]));
            m_vertex_normals.push_back(vn);
            m_emitters.push_back({o, t, static_cast<std::int32_t>(m_triangles.size() - 1), -1});
            power.push_back(luminance(m.emission) * kPi * sides * tri.area);
        }
    }
    if (has_environment(scene.environment)) {
        m_environment = true;
        m_env = EnvironmentLight(scene.environment);
        // The power an environment of mean radiance L sends through a disc the size of the
        // scene: pi L x pi r^2 (PBR 4th ed., 12.5).
        const float r = b.empty() ? 1.0f : std::max(0.5f * length(b.hi - b.lo), 1e-3f);
        power.push_back(kPi * luminance(environment_mean(scene.environment)) * kPi * r * r);
    }
    m_choice = Distribution1D(power);
}

Rgb LightSet::emission(std::uint32_t object, std::uint32_t primitive, Vec2 b) const {
    const Object& obj = m_scene.objects[object];
    const Material& m = m_scene.materials[obj.material];
    if (!m.emission_map || obj.sphere_radius > 0) return m.emission;
    const Mesh& mesh = m_scene.meshes[obj.mesh];
    if (mesh.uvs.empty()) return m.emission;
    const std::uint32_t* i = &mesh.indices[3 * primitive];
    const Vec2 uv = mesh.uvs[i[0]] * (1 - b.x - b.y) + mesh.uvs[i[1]] * b.x + mesh.uvs[i[2]] * b.y;
    return textured(m, uv, 0).emission;
}

std::optional<LightSample> LightSet::sample(Vec3 p, float u_choose, Vec2 u) const {
    if (m_choice.empty()) return std::nullopt;
    float choice_pdf, u_rest;
    const std::size_t k = m_choice.sample(u_choose, choice_pdf, u_rest);
    LightSample s;
    if (k == m_emitters.size()) {
        float pdf;
        s.wi = m_env.sample(u, pdf);
        s.pdf = pdf * choice_pdf;
        s.radiance = m_env.radiance(s.wi);
    } else {
        const Emitter& e = m_emitters[k];
        const Material& m = m_scene.materials[m_scene.objects[e.object].material];
        Vec3 side; // the normal of the side that emits, by the rule a hit uses (trace.h, SurfaceHit::ng)
        if (e.triangle >= 0) {
            const auto t = static_cast<std::size_t>(e.triangle);
            s = sample_emissive_triangle(m_triangles[t], p, u);
            const std::array<Vec3, 3>& vn = m_vertex_normals[t];
            const Vec3 n =
                vn[0] * (1 - s.barycentric.x - s.barycentric.y) + vn[1] * s.barycentric.x + vn[2] * s.barycentric.y;
            side = dot(m_triangles[t].normal, n) < 0 ? -m_triangles[t].normal : m_triangles[t].normal;
            if (m.alpha_mask && alpha_at(e.object, e.primitive, s.barycentric) < m.alpha_cutoff) return std::nullopt;
        } else {
            s = sample_emissive_sphere(m_spheres[static_cast<std::size_t>(e.sphere)], p, u);
            side = s.normal;
        }
        s.pdf *= choice_pdf;
        if (s.pdf > 0 && emits_towards(m, side, -s.wi)) s.radiance = emission(e.object, e.primitive, s.barycentric);
    }
    if (!(s.pdf > 0) || !is_finite(s.radiance) || max_component(s.radiance) <= 0) return std::nullopt;
    return s;
}

float LightSet::alpha_at(std::uint32_t object, std::uint32_t primitive, Vec2 b) const {
    const Object& obj = m_scene.objects[object];
    const Mesh& mesh = m_scene.meshes[obj.mesh];
    if (mesh.uvs.empty()) return 1;
    const std::uint32_t* i = &mesh.indices[3 * primitive];
    const Vec2 uv = mesh.uvs[i[0]] * (1 - b.x - b.y) + mesh.uvs[i[1]] * b.x + mesh.uvs[i[2]] * b.y;
    return material_alpha(m_scene.materials[obj.material], uv, 0);
}

float LightSet::pdf_emitter(std::uint32_t object, std::uint32_t primitive, Vec3 p, Vec3 x) const {
    const std::int64_t first = m_first[object];
    if (first < 0) return 0;
    const bool sphere = m_scene.objects[object].sphere_radius > 0;
    const auto k = static_cast<std::size_t>(first) + (sphere ? 0 : primitive);
    const Emitter& e = m_emitters[k];
    const float pdf = e.triangle >= 0 ? emissive_triangle_pdf(m_triangles[static_cast<std::size_t>(e.triangle)], p, x)
                                      : emissive_sphere_pdf(m_spheres[static_cast<std::size_t>(e.sphere)], p, x);
    return pdf * m_choice.pmf(k);
}

float LightSet::pdf_environment(Vec3 d) const {
    if (!m_environment) return 0;
    return m_env.pdf(d) * m_choice.pmf(m_emitters.size());
}

} // namespace shade::detail
