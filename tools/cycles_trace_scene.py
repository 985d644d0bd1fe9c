# Blender Cycles (CPU) rendering of the peer trace scene (../shared/peers/scenes.md), for the path
# tracer's speed comparison (docs/pathtracer.md#speed). Run in background mode:
#   blender -b --factory-startup -P tools/cycles_trace_scene.py -- PEERS_DIR SAMPLES OUT.png
# PEERS_DIR holds trace-torus.obj (gen_scenes.py). Max bounces 4 after the primary hit as in
# shade's --max-depth 4; no denoising, no adaptive sampling, 2 threads; prints the render time.
import sys, time, math
import bpy

peers, samples, out = sys.argv[sys.argv.index("--") + 1:][:3]
samples = int(samples)
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene

def material(name, base, spec, rough, metallic=0.0, transmission=0.0, ior=1.45):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    p = m.node_tree.nodes["Principled BSDF"]
    p.inputs["Base Color"].default_value = (*base, 1)
    p.inputs["Specular"].default_value = spec
    p.inputs["Roughness"].default_value = rough
    p.inputs["Metallic"].default_value = metallic
    p.inputs["Transmission"].default_value = transmission
    p.inputs["IOR"].default_value = ior
    return m

bpy.ops.wm.obj_import(filepath=peers + "/trace-torus.obj", forward_axis="NEGATIVE_Z", up_axis="Y")
torus = bpy.context.selected_objects[0]
torus.data.materials.clear()
torus.data.materials.append(material("torus", (0.75, 0.35, 0.15), 0.5, 0.15))
for p in torus.data.polygons:
    p.use_smooth = True

def sphere(name, centre, mat):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=128, ring_count=64, radius=1.0)
    o = bpy.context.object
    # Blender is z-up: scene (x, y, z) -> Blender (x, -z, y).
    o.location = (centre[0], -centre[2], centre[1])
    bpy.ops.object.shade_smooth()
    o.data.materials.append(mat)

sphere("mirror", (-2.4, 1.0, 0.5), material("mirror", (0.9, 0.9, 0.9), 0.5, 0.0, metallic=1.0))
sphere("glass", (2.4, 1.0, 0.8), material("glass", (1, 1, 1), 0.5, 0.0, transmission=1.0, ior=1.5))
bpy.ops.mesh.primitive_plane_add(size=400)
ground = bpy.context.object
gm = bpy.data.materials.new("ground")
gm.use_nodes = True
nodes = gm.node_tree.nodes
checker = nodes.new("ShaderNodeTexChecker")
checker.inputs["Color1"].default_value = (0.85, 0.85, 0.8, 1)
checker.inputs["Color2"].default_value = (0.25, 0.25, 0.3, 1)
checker.inputs["Scale"].default_value = 400.0  # 1 x 1 squares on the 400-unit plane
gm.node_tree.links.new(checker.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
nodes["Principled BSDF"].inputs["Roughness"].default_value = 0.6
ground.data.materials.append(gm)

def light(kind, pos, energy, colour, target=None):
    d = bpy.data.lights.new(kind, kind)
    d.color = colour
    d.energy = energy
    if kind != "SUN":
        d.shadow_soft_size = 0.0
    o = bpy.data.objects.new(kind, d)
    scene.collection.objects.link(o)
    o.location = (pos[0], -pos[2], pos[1])
    if target is not None:
        t = (target[0] - pos[0], -(target[2] - pos[2]), target[1] - pos[1])
        o.rotation_euler = __import__("mathutils").Vector(t).to_track_quat("-Z", "Y").to_euler()
    return d

light("SUN", (4, 10, 6), 2.0, (1, 1, 1), target=(0, 0, 0))
light("POINT", (-3.5, 4, 3), 300.0, (0.9, 0.75, 0.6))
light("POINT", (3.5, 3, 2), 200.0, (0.5, 0.6, 0.9))
spot = light("SPOT", (0, 6, 3), 800.0, (1, 1, 1), target=(0, 0, 0))
spot.spot_size = math.radians(40)
spot.spot_blend = 0.0

cam_data = bpy.data.cameras.new("cam")
cam_data.sensor_fit = "VERTICAL"
cam_data.angle_y = math.radians(40)
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
eye, target = (0, 3, 7.5), (0, 1, 0)
cam.location = (eye[0], -eye[2], eye[1])
t = (target[0] - eye[0], -(target[2] - eye[2]), target[1] - eye[1])
cam.rotation_euler = __import__("mathutils").Vector(t).to_track_quat("-Z", "Y").to_euler()
scene.camera = cam

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = samples
scene.cycles.use_adaptive_sampling = False
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 4
scene.cycles.diffuse_bounces = scene.cycles.glossy_bounces = scene.cycles.transmission_bounces = 4
scene.cycles.transparent_max_bounces = 4
scene.cycles.caustics_reflective = scene.cycles.caustics_refractive = True
scene.render.threads_mode = "FIXED"
scene.render.threads = 2
scene.render.resolution_x, scene.render.resolution_y = 1920, 1080
scene.render.resolution_percentage = 100
scene.world = bpy.data.worlds.new("w")
scene.world.use_nodes = True
scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.render.filepath = out
t0 = time.time()
bpy.ops.render.render(write_still=True)
print("CYCLES_RENDER_SECONDS %.3f samples %d" % (time.time() - t0, samples))
