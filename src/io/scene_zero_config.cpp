// A model file given directly (docs/cli.md#rendering-a-model-file): the zero-config framing and
// light rig, and the scene JSON that says the same (the viewer's "save scene").

#include "scene_reader.h"

namespace shade {

namespace scene_json {

namespace {
// A model given directly (docs/cli.md#rendering-a-model-file): the file's camera, or one from the
// front-right and above at the distance where the model's projected extent fills kFill of the
// frame; the file's lights, or a three-point rig around the camera's view (none when the model
// has emissive surfaces: they are its lights); and, with RenderOptions::ground, a floor under it.
constexpr float kFill = 0.8f;

// The camera looking along unit `dir` at a centre from the distance where every vertex of the
// scene projects inside kFill of a perspective frame (vertical field of view fov, aspect width /
// height): the distance for a centre, then the centre moved to the middle of the projected
// extent, a few times, so that the model's extent, not its bounding box's centre, is framed.
void frame_model(const Scene& s, Vec3 c, Vec3 dir, float aspect, Camera& cam) {
    const Vec3 right = normalize(cross(dir, Vec3{0, 1, 0})), up = cross(right, dir);
    const float ty = std::tan(cam.fov / 2), tx = ty * aspect;
    std::vector<Vec3> points;
    for (const Object& o : s.objects)
        for (const Vec3& q : s.meshes[o.mesh].positions) points.push_back(transform_point(o.world_from_object, q));
    float d = 0;
    for (int pass = 0; pass < 4; ++pass) {
        d = 0;
        for (const Vec3& q : points) {
            const Vec3 p = q - c;
            const float z = dot(p, dir); // a point at depth z is d + z from the camera
            d = std::max({d, std::abs(dot(p, right)) / (kFill * tx) - z, std::abs(dot(p, up)) / (kFill * ty) - z});
        }
        float x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        for (const Vec3& q : points) {
            const Vec3 p = q - c;
            const float depth = std::max(d + dot(p, dir), 1e-6f);
            x0 = std::min(x0, dot(p, right) / depth), x1 = std::max(x1, dot(p, right) / depth);
            y0 = std::min(y0, dot(p, up) / depth), y1 = std::max(y1, dot(p, up) / depth);
        }
        if (points.empty()) break;
        c += right * (0.5f * (x0 + x1) * d) + up * (0.5f * (y0 + y1) * d);
    }
    cam.look_at = c;
    cam.position = c - dir * d;
}

} // namespace

Scene scene_for_model(Model model, RenderOptions& options) {
    if (options.z_up) { // +z to +y: a quarter turn about +x (y' = z, z' = -y), right-handed
        const Mat4 turn = rotate(radians(-90), {1, 0, 0});
        for (Object& o : model.objects) o.world_from_object = turn * o.world_from_object;
        for (Light& l : model.lights) l = transform_light(l, turn);
        for (Camera& c : model.cameras) {
            c.position = transform_point(turn, c.position);
            c.look_at = transform_point(turn, c.look_at);
            c.up = normalize(transform_vector(turn, c.up));
        }
    }
    Scene s;
    s.meshes = std::move(model.meshes);
    s.materials = std::move(model.materials);
    s.objects = std::move(model.objects);
    const Bounds3 b = s.bounds();
    const float radius = std::max(length(b.hi - b.lo) * 0.5f, 1e-6f);
    if (options.model_camera >= 0 && !model.cameras.empty()) {
        // The file's own camera: the first, or the N-th (load_scene checks that it exists).
        s.camera = model.cameras[std::max(options.model_camera, 1) - 1];
    } else {
        const Vec3 c = b.center();
        const Vec3 dir = -normalize(Vec3{0.6f, 0.45f, 1.0f}); // the view direction
        s.camera.fov = radians(40);
        frame_model(s, c, dir, static_cast<float>(options.width) / static_cast<float>(options.height), s.camera);
        if (length(s.camera.position - s.camera.look_at) < radius * 0.1f)
            s.camera.position = s.camera.look_at - dir * radius; // a flat model seen edge-on
    }
    if (options.ground && !b.empty()) {
        // A Lambert floor just below the model, wide enough to catch its shadows.
        Material floor;
        floor.name = "ground";
        floor.model = ReflectionModel::lambert;
        floor.diffuse = floor.ambient = {0.6f, 0.6f, 0.6f};
        floor.specular = {0, 0, 0};
        s.materials.push_back(floor);
        s.meshes.push_back(make_plane(radius * 12));
        s.objects.push_back({"ground", static_cast<std::uint32_t>(s.meshes.size() - 1),
                             static_cast<std::uint32_t>(s.materials.size() - 1),
                             translate({b.center().x, b.lo.y - radius * 1e-3f, b.center().z}), 0});
    }
    if (!model.lights.empty()) {
        s.lights = std::move(model.lights); // the file's own lights, and nothing added
        return s;
    }
    // Emissive surfaces are the model's own lights: a rig added to them would light it twice.
    const bool emissive = std::any_of(s.objects.begin(), s.objects.end(), [&](const Object& o) {
        return o.material < s.materials.size() && max_component(s.materials[o.material].emission) > 0;
    });
    if (emissive) return s;
    // The three-point rig in the camera's frame (f forward, r right, u up): a key light above and
    // to the left of the camera (about 50 degrees off its axis, so the model shows form, not a flat
    // front), a dimmer fill from the right near the eye's height, and a rim light from behind
    // and above that outlines the silhouette.
    const Vec3 f = normalize(s.camera.look_at - s.camera.position);
    const Vec3 r = normalize(cross(f, s.camera.up)), u = cross(r, f);
    const auto light = [&](Vec3 towards_light, float diffuse, float specular) {
        return DirectionalLight{-normalize(towards_light),
                                {{0, 0, 0}, Rgb{1, 1, 1} * diffuse, Rgb{1, 1, 1} * specular}};
    };
    s.ambient = {0.05f, 0.05f, 0.05f};
    s.lights.push_back(light(-0.7f * r + 0.8f * u - 0.6f * f, 0.9f, 0.9f)); // key
    s.lights.push_back(light(0.9f * r + 0.1f * u - 0.5f * f, 0.3f, 0));     // fill
    s.lights.push_back(light(0.2f * r + 0.6f * u + 0.8f * f, 0.4f, 0.4f));  // rim
    return s;
}

} // namespace scene_json

using json::Value;
using scene_json::scene_for_model;

std::string scene_json::model_scene_text(const std::filesystem::path& path, Model model, const RenderOptions& options) {
    const bool own_lights = !model.lights.empty(); // placed by the object that uses the model
    RenderOptions framing = options;
    framing.ground = false; // the floor is an object of the document (below)
    const Scene s = scene_for_model(std::move(model), framing);
    const auto number = [](double x) {
        Value v;
        v.type = Value::Type::number;
        v.number = x;
        return v;
    };
    const auto triple = [&](float a, float b, float c) {
        Value v;
        v.type = Value::Type::array;
        v.items = {number(a), number(b), number(c)};
        return v;
    };
    const auto vec = [&](Vec3 x) { return triple(x.x, x.y, x.z); };
    const auto object = [](std::vector<json::Member> members) {
        Value v;
        v.type = Value::Type::object;
        v.members = std::move(members);
        v.key_pos.resize(v.members.size());
        return v;
    };
    const auto text = [](std::string x) {
        Value v;
        v.type = Value::Type::string;
        v.string = std::move(x);
        return v;
    };
    const Camera& c = s.camera;
    std::vector<json::Member> camera = {{"position", vec(c.position)}, {"look_at", vec(c.look_at)}, {"up", vec(c.up)}};
    if (c.type == Camera::Type::orthographic) {
        camera.push_back({"type", text("orthographic")});
        camera.push_back({"height", number(c.height)});
    } else {
        camera.push_back({"fov", number(degrees(c.fov))});
    }
    if (c.near > 0) camera.push_back({"near", number(c.near)});
    if (c.far > 0) camera.push_back({"far", number(c.far)});
    Value lights;
    lights.type = Value::Type::array;
    if (!own_lights)
        for (const Light& l : s.lights) // the default rig: directional lights only
            if (const auto* d = std::get_if<DirectionalLight>(&l))
                lights.items.push_back(object({{"type", text("directional")},
                                               {"direction", vec(d->direction)},
                                               {"ambient", vec(d->color.ambient)},
                                               {"diffuse", vec(d->color.diffuse)},
                                               {"specular", vec(d->color.specular)}}));
    Value objects;
    objects.type = Value::Type::array;
    std::vector<json::Member> model_object = {{"mesh", text(path.filename().string())}};
    if (options.z_up) { // the quarter turn of scene_for_model
        Value rotate = triple(1, 0, 0);
        rotate.items.insert(rotate.items.begin(), number(-90));
        model_object.push_back({"transform", object({{"rotate", std::move(rotate)}})});
    }
    objects.items.push_back(object(std::move(model_object)));
    std::vector<json::Member> root = {{"camera", object(std::move(camera))}, {"ambient", vec(s.ambient)}};
    if (options.ground) {
        // The floor of scene_for_model, as a plane object with its Lambert material.
        const Bounds3 b = s.bounds();
        if (!b.empty()) {
            const float radius = std::max(length(b.hi - b.lo) * 0.5f, 1e-6f);
            const Vec3 grey{0.6f, 0.6f, 0.6f};
            root.push_back({"materials", object({{"ground", object({{"model", text("lambert")},
                                                                    {"diffuse", vec(grey)},
                                                                    {"ambient", vec(grey)},
                                                                    {"specular", triple(0, 0, 0)}})}})});
            objects.items.push_back(object(
                {{"name", text("ground")},
                 {"shape", text("plane")},
                 {"size", number(radius * 12)},
                 {"material", text("ground")},
                 {"transform", object({{"translate", triple(b.center().x, b.lo.y - radius * 1e-3f, b.center().z)}})}}));
        }
    }
    root.push_back({"lights", std::move(lights)});
    root.push_back({"objects", std::move(objects)});
    return json::write(object(std::move(root)));
}

std::string model_scene_json(const std::filesystem::path& path, bool allow_outside_paths) {
    return scene_json::model_scene_text(path, load_model(path, kDefaultCreaseAngle, nullptr, allow_outside_paths),
                                        RenderOptions{});
}

} // namespace shade
