// `shade info`: what a scene holds (triangles, lights, materials, bounds) and its problems.
#include <cstdio>
#include <variant>

#include "cli.h"

namespace shade::app {

namespace {

std::string describe(const shade::Light& l) {
    char buf[256];
    std::visit(
        Overload{
            [&](const shade::DirectionalLight& d) {
                std::snprintf(buf, sizeof buf, "directional  direction (%g, %g, %g)", d.direction.x, d.direction.y,
                              d.direction.z);
            },
            [&](const shade::PointLight& p) {
                std::snprintf(buf, sizeof buf,
                              "point        position (%g, %g, %g), attenuation [%g, %g, %g], radius %g", p.position.x,
                              p.position.y, p.position.z, p.attenuation.constant, p.attenuation.linear,
                              p.attenuation.quadratic, p.radius);
            },
            [&](const shade::SpotLight& s) {
                std::snprintf(
                    buf, sizeof buf,
                    "spot         position (%g, %g, %g), direction (%g, %g, %g), cutoff %g deg, exponent %g, radius %g",
                    s.position.x, s.position.y, s.position.z, s.direction.x, s.direction.y, s.direction.z,
                    shade::degrees(s.cutoff), s.exponent, s.radius);
            },
        },
        l);
    return buf;
}

int run_info(const std::string& path, const std::vector<shade::SceneOverride>& overrides) {
    shade::RenderOptions options;
    shade::Warnings warnings;
    const shade::Scene scene = shade::load_scene(path, options, &warnings, overrides);
    const shade::Bounds3 b = scene.bounds();
    std::printf("scene      %s\n", path.c_str());
    std::printf("image      %d x %d, renderer %s, shading %s, lighting %s, %d spp\n", options.width, options.height,
                std::string(shade::kRendererNames[static_cast<int>(options.renderer)]).c_str(),
                std::string(shade::kShadingNames[static_cast<int>(options.shading)]).c_str(),
                std::string(shade::kLightingNames[static_cast<int>(options.lighting)]).c_str(), options.spp);
    std::printf("camera     %s at (%g, %g, %g) looking at (%g, %g, %g)\n",
                scene.camera.type == shade::Camera::Type::perspective ? "perspective" : "orthographic",
                scene.camera.position.x, scene.camera.position.y, scene.camera.position.z, scene.camera.look_at.x,
                scene.camera.look_at.y, scene.camera.look_at.z);
    std::printf("objects    %zu (%zu meshes), %zu triangles\n", scene.objects.size(), scene.meshes.size(),
                scene.triangle_count());
    if (!b.empty())
        std::printf("bounds     (%g, %g, %g) - (%g, %g, %g)\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
    std::printf("ambient    (%g, %g, %g)\n", scene.ambient.x, scene.ambient.y, scene.ambient.z);
    if (scene.environment.image)
        std::printf("environment %d x %d image, intensity %g\n", scene.environment.image->width,
                    scene.environment.image->height, scene.environment.intensity);
    else if (shade::has_environment(scene.environment))
        std::printf("environment uniform (%g, %g, %g)\n", scene.environment.color.x, scene.environment.color.y,
                    scene.environment.color.z);
    std::printf("lights     %zu\n", scene.lights.size());
    for (const auto& l : scene.lights) std::printf("  %s\n", describe(l).c_str());
    std::printf("materials  %zu\n", scene.materials.size());
    static constexpr const char* kFresnel[] = {"none", "schlick", "dielectric", "conductor", "conductor-approx"};
    for (const auto& m : scene.materials) {
        if (m.model == shade::ReflectionModel::pbr)
            std::printf("  %-12s pbr, base (%g, %g, %g), metallic %g, roughness %g, emission (%g, %g, %g)\n",
                        m.name.c_str(), m.base_color.x, m.base_color.y, m.base_color.z, m.metallic, m.roughness,
                        m.emission.x, m.emission.y, m.emission.z);
        else
            std::printf("  %-12s %s, diffuse (%g, %g, %g), specular (%g, %g, %g), shininess %g, fresnel %s\n",
                        m.name.c_str(), std::string(shade::kReflectionModelNames[static_cast<int>(m.model)]).c_str(),
                        m.diffuse.x, m.diffuse.y, m.diffuse.z, m.specular.x, m.specular.y, m.specular.z, m.shininess,
                        kFresnel[static_cast<int>(m.fresnel)]);
    }
    if (scene.lights.empty() && scene.ambient == shade::Rgb{0, 0, 0} && !shade::has_environment(scene.environment))
        warnings.push_back({path, 0, 0, "no lights, no ambient and no environment: only emission will show"});
    std::printf("problems   %zu\n", warnings.size());
    for (const auto& w : warnings) std::printf("  %s\n", w.to_string().c_str());
    return kExitOk;
}

class InfoCommand final : public Command {
  public:
    CLI::App* bind(CLI::App& app) override {
        auto* info = app.add_subcommand("info", "describe a scene: triangles, lights, materials, bounds, problems");
        info->add_option("scene", info_path, "scene file")->required();
        info->add_option("--set", info_sets, "change a scene field before loading: PATH=VALUE")
            ->allow_extra_args(false);
        return info;
    }
    int run() override { return run_info(info_path, RenderFlags::parse_assignments(info_sets, "--set")); }

  private:
    std::string info_path;
    std::vector<std::string> info_sets;
};

} // namespace

std::unique_ptr<Command> make_info_command() { return std::make_unique<InfoCommand>(); }

} // namespace shade::app
