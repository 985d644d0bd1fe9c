// Renders a lit sphere through the installed library and checks the centre pixel against the
// Lambert closed form (kd * max(n.l, 0) with n = l at the centre: kd).
#include <cmath>
#include <cstdio>

#include <shade/raster.h>
#include <shade/version.h>

int main() {
    shade::Scene s;
    s.camera.type = shade::Camera::Type::orthographic;
    s.camera.height = 3;
    shade::Material m;
    m.model = shade::ReflectionModel::lambert;
    m.diffuse = {0.5f, 0.25f, 0.125f};
    s.materials.push_back(m);
    s.meshes.push_back(shade::make_sphere(1, 64));
    s.objects.push_back({"ball", 0, 0, {}});
    s.lights.push_back(shade::DirectionalLight{{0, 0, -1}, {}});
    shade::RenderOptions o;
    o.width = o.height = 33;
    const shade::Film f = shade::render_raster(s, o);
    const shade::Rgb c = f.at(16, 16);
    std::printf("shade %s: centre (%g, %g, %g)\n", SHADE_VERSION, c.x, c.y, c.z);
    return std::abs(c.x - 0.5f) < 1e-3f && std::abs(c.z - 0.125f) < 1e-3f ? 0 : 1;
}
