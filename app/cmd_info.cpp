// `shade info`: what a scene holds (triangles, lights with their colours, materials with emission
// and textures, bounds) and its problems. Numbers print in their shortest exact form; names from
// files go through shade::printable, so no control byte of a file reaches the terminal.
#include <charconv>
#include <cstdio>
#include <variant>

#include "cli.h"
#include "shade/path.h"

namespace shade::app {

namespace {

std::string vec(Vec3 v) { return "(" + exact(v.x) + ", " + exact(v.y) + ", " + exact(v.z) + ")"; }

std::string colour(const shade::LightColor& c) {
    return "colour diffuse " + vec(c.diffuse) + ", specular " + vec(c.specular) + ", ambient " + vec(c.ambient);
}

std::string describe(const shade::Light& l) {
    return std::visit(Overload{
                          [&](const shade::DirectionalLight& d) {
                              return "directional  direction " + vec(d.direction) + ", " + colour(d.color);
                          },
                          [&](const shade::PointLight& p) {
                              return "point        position " + vec(p.position) + ", attenuation [" +
                                     exact(p.attenuation.constant) + ", " + exact(p.attenuation.linear) + ", " +
                                     exact(p.attenuation.quadratic) + "], radius " + exact(p.radius) + ", " +
                                     colour(p.color);
                          },
                          [&](const shade::SpotLight& s) {
                              return "spot         position " + vec(s.position) + ", direction " + vec(s.direction) +
                                     ", cutoff " + exact(shade::degrees(s.cutoff)) + " deg, exponent " +
                                     exact(s.exponent) + ", radius " + exact(s.radius) + ", " + colour(s.color);
                          },
                      },
                      l);
}

// The textures of a material, "colour 512x512, normal 256x256", or "" when it has none.
std::string textures(const shade::Material& m) {
    const std::pair<const char*, const shade::TextureRef*> maps[] = {{"colour", &m.color_map},
                                                                     {"specular", &m.specular_map},
                                                                     {"shininess", &m.shininess_map},
                                                                     {"emission", &m.emission_map},
                                                                     {"metallic-roughness", &m.metallic_roughness_map},
                                                                     {"opacity", &m.opacity_map},
                                                                     {"normal", &m.normal_map}};
    std::string out;
    for (const auto& [name, ref] : maps)
        if (*ref)
            out += std::string(out.empty() ? "" : ", ") + name + " " + std::to_string(ref->texture->width()) + "x" +
                   std::to_string(ref->texture->height());
    return out;
}

int run_info(const std::string& path, const std::vector<shade::SceneOverride>& overrides, bool allow_outside_paths) {
    shade::RenderOptions options;
    options.allow_outside_paths = allow_outside_paths;
    shade::Warnings warnings;
    const shade::Scene scene = shade::load_scene(path, options, &warnings, overrides);
    const shade::Bounds3 b = scene.bounds();
    std::printf("scene      %s\n", shade::printable(path).c_str());
    std::printf("image      %d x %d, renderer %s, shading %s, lighting %s, %d spp\n", options.width, options.height,
                std::string(shade::kRendererNames[static_cast<int>(options.renderer)]).c_str(),
                std::string(shade::kShadingNames[static_cast<int>(options.shading)]).c_str(),
                std::string(shade::kLightingNames[static_cast<int>(options.lighting)]).c_str(), options.spp);
    std::printf("camera     %s at %s looking at %s\n",
                scene.camera.type == shade::Camera::Type::perspective ? "perspective" : "orthographic",
                vec(scene.camera.position).c_str(), vec(scene.camera.look_at).c_str());
    std::printf("objects    %zu (%zu meshes), %zu triangles\n", scene.objects.size(), scene.meshes.size(),
                scene.triangle_count());
    if (!b.empty()) std::printf("bounds     %s - %s\n", vec(b.lo).c_str(), vec(b.hi).c_str());
    std::printf("ambient    %s\n", vec(scene.ambient).c_str());
    if (scene.environment.image)
        std::printf("environment %d x %d image, intensity %s\n", scene.environment.image->width,
                    scene.environment.image->height, exact(scene.environment.intensity).c_str());
    else if (shade::has_environment(scene.environment))
        std::printf("environment uniform %s\n", vec(scene.environment.color).c_str());
    std::printf("lights     %zu\n", scene.lights.size());
    for (const auto& l : scene.lights) std::printf("  %s\n", describe(l).c_str());
    std::printf("materials  %zu\n", scene.materials.size());
    static constexpr const char* kFresnel[] = {"none", "schlick", "dielectric", "conductor", "conductor-approx"};
    for (const auto& m : scene.materials) {
        std::string line;
        if (m.model == shade::ReflectionModel::pbr)
            line = "pbr, base " + vec(m.base_color) + ", metallic " + exact(m.metallic) + ", roughness " +
                   exact(m.roughness);
        else
            line = std::string(shade::kReflectionModelNames[static_cast<int>(m.model)]) + ", diffuse " +
                   vec(m.diffuse) + ", specular " + vec(m.specular) + ", shininess " + exact(m.shininess) +
                   ", fresnel " + kFresnel[static_cast<int>(m.fresnel)];
        line += ", emission " + vec(m.emission);
        if (const std::string t = textures(m); !t.empty()) line += ", textures: " + t;
        std::printf("  %-12s %s\n", shade::printable(m.name).c_str(), line.c_str());
    }
    for (const std::string& w : shade::scene_warnings(scene, options)) warnings.push_back({path, 0, 0, w});
    std::printf("problems   %zu\n", warnings.size());
    for (const auto& w : warnings) std::printf("  %s\n", shade::printable(w.to_string()).c_str());
    return kExitOk;
}

class InfoCommand final : public Command {
  public:
    CLI::App* bind(CLI::App& app) override {
        auto* info = app.add_subcommand("info", "describe a scene: triangles, lights, materials, bounds, problems");
        info->add_option("scene", info_path, "scene file")->required();
        info->add_option("--set", info_sets, "change a scene field before loading: PATH=VALUE")
            ->allow_extra_args(false);
        info->add_flag("--allow-outside-paths", allow_outside_paths,
                       "let model files refer to files outside their folder");
        return info;
    }
    int run() override {
        return run_info(info_path, RenderFlags::parse_assignments(info_sets, "--set"), allow_outside_paths);
    }

  private:
    std::string info_path;
    std::vector<std::string> info_sets;
    bool allow_outside_paths = false;
};

} // namespace

std::unique_ptr<Command> make_info_command() { return std::make_unique<InfoCommand>(); }

} // namespace shade::app
