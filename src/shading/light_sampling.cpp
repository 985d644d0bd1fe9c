// Light sampling (include/shade/light_sampling.h): the lecture's delta lights, spherical lights,
// and emissive triangles and spheres as area lights with solid-angle densities
// (docs/theory.md#light-sampling).
#include "shade/light_sampling.h"

namespace shade {

namespace {
// Area density -> solid-angle density at p for a point at distance d whose normal makes
// cos_l with the direction back to p.
float to_solid_angle(float pdf_area, float d, float cos_l) {
    return cos_l > 0 && pdf_area > 0 ? pdf_area * d * d / cos_l : 0.0f;
}
// |det M| |M^-T n_o|: how much the transform stretches surface area at object normal n_o.
float area_stretch(const EmissiveSphere& s, Vec3 n_o) {
    return std::abs(determinant(s.world_from_object)) * length(transform_vector(s.normal_from_object, n_o));
}
} // namespace

Vec3 sample_sphere_light_point(Vec3 c, float r, Vec3 p, Vec2 u) {
    const Vec3 to_c = c - p;
    const float dc = length(to_c);
    if (dc <= r) return c + sample_uniform_sphere(u) * r;
    const float sin2_max = r * r / (dc * dc);
    const float cos_max = std::sqrt(std::max(0.0f, 1 - sin2_max));
    const Vec3 local = sample_uniform_cone(u, cos_max);
    const Frame f(to_c / dc);
    const Vec3 dir = f.to_world(local);
    const float cos_t = local.z, sin2_t = std::max(0.0f, 1 - cos_t * cos_t);
    const float s = dc * cos_t - std::sqrt(std::max(0.0f, r * r - dc * dc * sin2_t));
    return p + dir * s;
}

LightSample sample_light(const Light& light, Vec3 p, Vec2 u, MathMode math) {
    LightSample s;
    s.delta = true;
    s.pdf = 1;
    const float radius = light_radius(light);
    LightIncidence inc;
    if (radius > 0) {
        s.point = sample_sphere_light_point(light_position(light), radius, p, u);
        inc = light_incidence(light, p, s.point, math);
    } else {
        inc = light_incidence(light, p, math);
        if (std::isfinite(inc.distance)) s.point = p + inc.l * inc.distance; // none for a directional light
    }
    s.wi = inc.l;
    s.distance = inc.distance;
    s.radiance = light_color(light).diffuse * (kLightUnitScale * inc.attenuation * inc.spot);
    return s;
}

LightSample sample_emissive_triangle(const EmissiveTriangle& t, Vec3 p, Vec2 u) {
    LightSample s;
    const Vec2 b = sample_triangle(u);
    s.barycentric = b;
    s.point = t.p0 * (1 - b.x - b.y) + t.p1 * b.x + t.p2 * b.y;
    s.normal = t.normal;
    const Vec3 d = s.point - p;
    s.distance = length(d);
    if (!(s.distance > 0) || !(t.area > 0)) return s;
    s.wi = d / s.distance;
    const float cos_l = dot(t.normal, -s.wi);
    s.pdf = to_solid_angle(1 / t.area, s.distance, std::abs(cos_l));
    return s;
}

float emissive_triangle_pdf(const EmissiveTriangle& t, Vec3 p, Vec3 x) {
    const Vec3 d = x - p;
    const float dist = length(d);
    if (!(dist > 0) || !(t.area > 0)) return 0;
    const float cos_l = dot(t.normal, -d / dist);
    return to_solid_angle(1 / t.area, dist, std::abs(cos_l));
}

namespace {
// The object-space cap of the sphere visible from object-space point po: its axis and the
// cosine of its half-angle (-1: the whole sphere, from inside).
float visible_cap(const EmissiveSphere& s, Vec3 po, Vec3& axis) {
    const float d = length(po);
    if (d <= s.radius) {
        axis = {0, 0, 1};
        return -1;
    }
    axis = po / d;
    return s.radius / d;
}
} // namespace

LightSample sample_emissive_sphere(const EmissiveSphere& s, Vec3 p, Vec2 u) {
    LightSample ls;
    const Vec3 po = transform_point(s.object_from_world, p);
    Vec3 axis;
    const float cos_max = visible_cap(s, po, axis);
    const Vec3 n_o = Frame(axis).to_world(sample_uniform_cone(u, cos_max));
    const float pdf_area_o = 1 / (2 * kPi * (1 - cos_max) * s.radius * s.radius);
    ls.point = transform_point(s.world_from_object, n_o * s.radius);
    ls.normal = normalize(transform_vector(s.normal_from_object, n_o));
    const Vec3 d = ls.point - p;
    ls.distance = length(d);
    if (!(ls.distance > 0)) return ls;
    ls.wi = d / ls.distance;
    const float cos_l = dot(ls.normal, -ls.wi);
    ls.pdf = to_solid_angle(pdf_area_o / area_stretch(s, n_o), ls.distance, std::abs(cos_l));
    return ls;
}

float emissive_sphere_pdf(const EmissiveSphere& s, Vec3 p, Vec3 x) {
    const Vec3 po = transform_point(s.object_from_world, p);
    Vec3 n_o = transform_point(s.object_from_world, x);
    n_o = n_o / length(n_o);
    Vec3 axis;
    const float cos_max = visible_cap(s, po, axis);
    if (dot(n_o, axis) < cos_max) return 0; // not in the sampled cap
    const float pdf_area_o = 1 / (2 * kPi * (1 - cos_max) * s.radius * s.radius);
    const Vec3 normal = normalize(transform_vector(s.normal_from_object, n_o));
    const Vec3 d = x - p;
    const float dist = length(d);
    if (!(dist > 0)) return 0;
    const float cos_l = dot(normal, -d / dist);
    return to_solid_angle(pdf_area_o / area_stretch(s, n_o), dist, std::abs(cos_l));
}

float emissive_sphere_area(const EmissiveSphere& s) {
    // Exact for uniform scale; the mean stretch over the six axis points otherwise.
    float stretch = 0;
    for (int i = 0; i < 3; ++i) {
        Vec3 n{0, 0, 0};
        n[i] = 1;
        stretch += area_stretch(s, n) / 3;
    }
    return 4 * kPi * s.radius * s.radius * stretch;
}

} // namespace shade
