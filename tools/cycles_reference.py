# The Blender Cycles reference of `monofrontier bench realism` (README
# "Checked against a path tracer"). Run headless by that command:
#   blender -b -noaudio --factory-startup --python cycles_reference.py -- SCENE.json
# SCENE.json (written by bench realism) names the exported glb (geometry and
# the embedded procedural textures), the camera, the lights and the
# materials' emission and gloss; this script builds the Cycles scene from it
# and renders it once per seed, each render written as a PFM (linear float
# RGB radiance, in the renderer's units: a diffuse surface of albedo a lit by
# a point light of intensity I at distance d, facing it, has radiance
# a * I / d^2), and writes RESULT.json (Blender version, seconds).
#
# The light model follows the renderer's (DESIGN §3.6) as far as Cycles
# allows:
#  - point lights are spheres of the light's radius whose emission falls off
#    as the renderer's PointLightFalloff (inverse square clamped inside 1 m,
#    smooth window to 0 at the light's range), built from the Light Falloff
#    node's constant output and the ray length;
#  - a light's ceiling fixture is seen by the camera only (the renderer
#    leaves it out of the ray-traced scene: the light stands for it);
#  - materials are diffuse with the renderer's texture (linear texels) times
#    the batch tint, plus their emission; glossy materials add a Beckmann
#    glossy lobe of the Blinn-Phong exponent's width weighted by `specular`;
#  - directional lights are suns of no angle.
# The rest is Cycles' own: every bounce (the renderer bakes one and stands
# for the rest with an ambient term), glossy reflection of everything (the
# renderer's highlight reflects only point lights).

import json
import math
import os
import re
import struct
import sys
import time

import numpy
# Debian's Blender 3.4 glTF importer calls numpy.bool, removed in numpy 1.24.
numpy.bool = bool

import bpy


def read_glb_json(path):
    with open(path, "rb") as f:
        data = f.read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF":
        raise RuntimeError(path + ": not a binary glTF file")
    chunk_length, chunk_type = struct.unpack_from("<II", data, 12)
    return json.loads(data[20:20 + chunk_length].decode("utf-8"))


def base_name(name):
    return re.sub(r"\.\d{3}$", "", name)


def link(tree, a, output, b, input_):
    tree.links.new(a.outputs[output], b.inputs[input_])


def math_node(tree, operation, a=None, b=None, clamp=False):
    node = tree.nodes.new("ShaderNodeMath")
    node.operation = operation
    node.use_clamp = clamp
    for index, value in ((0, a), (1, b)):
        if value is None:
            continue
        if isinstance(value, (int, float)):
            node.inputs[index].default_value = value
        else:
            tree.links.new(value, node.inputs[index])
    return node.outputs[0]


def build_material(material, spec, gltf_material, image):
    material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    factor = [1.0, 1.0, 1.0]
    pbr = gltf_material.get("pbrMetallicRoughness", {}) if gltf_material else {}
    if "baseColorFactor" in pbr:
        factor = pbr["baseColorFactor"][:3]
    rgb = tree.nodes.new("ShaderNodeRGB")
    rgb.outputs[0].default_value = (factor[0], factor[1], factor[2], 1.0)
    albedo = rgb.outputs[0]
    if image is not None:
        image.colorspace_settings.name = "Non-Color"  # the texels are linear albedo
        tex = tree.nodes.new("ShaderNodeTexImage")
        tex.image = image
        tex.interpolation = "Linear"
        tex.extension = "REPEAT"
        if spec.get("clamp_v"):
            uv = tree.nodes.new("ShaderNodeTexCoord")
            sep = tree.nodes.new("ShaderNodeSeparateXYZ")
            link(tree, uv, "UV", sep, 0)
            half = 0.5 / max(image.size[1], 1)
            v = math_node(tree, "MAXIMUM", sep.outputs[1], half)
            v = math_node(tree, "MINIMUM", v, 1.0 - half)
            comb = tree.nodes.new("ShaderNodeCombineXYZ")
            tree.links.new(sep.outputs[0], comb.inputs[0])
            tree.links.new(v, comb.inputs[1])
            tree.links.new(comb.outputs[0], tex.inputs[0])
        mul = tree.nodes.new("ShaderNodeMixRGB")
        mul.blend_type = "MULTIPLY"
        mul.inputs[0].default_value = 1.0
        tree.links.new(tex.outputs[0], mul.inputs[1])
        tree.links.new(albedo, mul.inputs[2])
        albedo = mul.outputs[0]
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(albedo, diffuse.inputs["Color"])
    shader = diffuse.outputs[0]
    specular = spec.get("specular", 0.0)
    if specular > 0:
        glossy = tree.nodes.new("ShaderNodeBsdfGlossy")
        glossy.distribution = "BECKMANN"
        shininess = spec.get("shininess", 50.0)
        # Beckmann alpha of a Blinn-Phong exponent n: sqrt(2 / (n + 2));
        # Blender's roughness is sqrt(alpha).
        glossy.inputs["Roughness"].default_value = (2.0 / (shininess + 2.0)) ** 0.25
        glossy.inputs["Color"].default_value = (specular, specular, specular, 1.0)
        add = tree.nodes.new("ShaderNodeAddShader")
        tree.links.new(shader, add.inputs[0])
        tree.links.new(glossy.outputs[0], add.inputs[1])
        shader = add.outputs[0]
    emission = spec.get("emission", [0.0, 0.0, 0.0])
    if max(emission) > 0:
        # The renderer's emitted radiance: albedo * emission, per channel.
        em_rgb = tree.nodes.new("ShaderNodeRGB")
        em_rgb.outputs[0].default_value = (emission[0], emission[1], emission[2], 1.0)
        em_mul = tree.nodes.new("ShaderNodeMixRGB")
        em_mul.blend_type = "MULTIPLY"
        em_mul.inputs[0].default_value = 1.0
        tree.links.new(albedo, em_mul.inputs[1])
        tree.links.new(em_rgb.outputs[0], em_mul.inputs[2])
        em = tree.nodes.new("ShaderNodeEmission")
        em.inputs["Strength"].default_value = 1.0
        tree.links.new(em_mul.outputs[0], em.inputs["Color"])
        add = tree.nodes.new("ShaderNodeAddShader")
        tree.links.new(shader, add.inputs[0])
        tree.links.new(em.outputs[0], add.inputs[1])
        shader = add.outputs[0]
    tree.links.new(shader, out.inputs["Surface"])
    if spec.get("camera_only"):
        try:
            material.cycles.sample_as_light = False
        except AttributeError:
            pass


def add_light(scene, index, light, watts_per_intensity):
    data = bpy.data.lights.new("light_%d" % index, type="POINT")
    data.color = light["color"]
    data.energy = watts_per_intensity
    data.shadow_soft_size = light["radius"]
    data.use_nodes = True
    tree = data.node_tree
    emission = next(n for n in tree.nodes if n.type == "EMISSION")
    falloff = tree.nodes.new("ShaderNodeLightFalloff")
    falloff.inputs["Strength"].default_value = light["intensity"]
    falloff.inputs["Smooth"].default_value = 0.0
    path = tree.nodes.new("ShaderNodeLightPath")
    t = path.outputs["Ray Length"]
    t2 = math_node(tree, "MULTIPLY", t, t)
    r2 = math_node(tree, "DIVIDE", t2, light["range"] * light["range"])
    window = math_node(tree, "SUBTRACT", 1.0, math_node(tree, "MULTIPLY", r2, r2), clamp=True)
    window2 = math_node(tree, "MULTIPLY", window, window)
    # constant output = strength * t^2; times window^2 / max(t^2, 1).
    f = math_node(tree, "DIVIDE", window2, math_node(tree, "MAXIMUM", t2, 1.0))
    strength = math_node(tree, "MULTIPLY", falloff.outputs["Constant"], f)
    tree.links.new(strength, emission.inputs["Strength"])
    obj = bpy.data.objects.new("light_%d" % index, data)
    obj.location = light["position"]
    scene.collection.objects.link(obj)


def write_pfm(path, pixels, width, height):
    # Blender's pixels run bottom row first, as PFM's rows do.
    rgb = numpy.asarray(pixels, dtype=numpy.float32).reshape(height, width, 4)[:, :, :3]
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (width, height))
        f.write(numpy.ascontiguousarray(rgb, dtype="<f4").tobytes())
    os.replace(tmp, path)


def main():
    args = sys.argv[sys.argv.index("--") + 1:]
    with open(args[0]) as f:
        cfg = json.load(f)
    base = os.path.dirname(os.path.abspath(args[0]))
    glb = os.path.join(base, cfg["glb"])
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.import_scene.gltf(filepath=glb)
    gltf = read_glb_json(glb)
    gltf_materials = {}
    for m in gltf.get("materials", []):
        gltf_materials.setdefault(m.get("name", ""), m)
    specs = cfg["materials"]
    for material in bpy.data.materials:
        name = base_name(material.name)
        image = None
        if material.node_tree is not None:
            for node in material.node_tree.nodes:
                if node.type == "TEX_IMAGE" and node.image is not None:
                    image = node.image
                    break
        build_material(material, specs.get(name, {}), gltf_materials.get(name), image)
        print("material %s: spec %s, image %s (%s)" % (
            material.name, name in specs, image.name if image else None,
            image.colorspace_settings.name if image else "-"))
    for obj in scene.objects:
        if obj.type != "MESH":
            continue
        names = [base_name(s.material.name) for s in obj.material_slots if s.material]
        if any(specs.get(n, {}).get("camera_only") for n in names):
            print("camera only: %s" % obj.name)
            obj.visible_diffuse = False
            obj.visible_glossy = False
            obj.visible_transmission = False
            obj.visible_volume_scatter = False
            obj.visible_shadow = False

    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world

    for i, light in enumerate(cfg["lights"]):
        add_light(scene, i, light, cfg["watts_per_intensity"])
    import mathutils
    for i, sun in enumerate(cfg.get("suns", [])):
        data = bpy.data.lights.new("sun_%d" % i, type="SUN")
        data.color = sun["color"]
        data.energy = sun["strength"]
        data.angle = 0.0
        obj = bpy.data.objects.new("sun_%d" % i, data)
        # A sun shines along its local -z.
        obj.rotation_mode = "QUATERNION"
        obj.rotation_quaternion = mathutils.Vector(sun["direction"]).to_track_quat("-Z", "Y")
        scene.collection.objects.link(obj)

    cam_data = bpy.data.cameras.new("camera")
    w, h = cfg["width"], cfg["height"]
    cam_data.sensor_fit = "HORIZONTAL"
    cam_data.sensor_width = 36.0
    cam_data.lens = cfg["fx"] * 36.0 / w
    cam_data.shift_x = (w / 2.0 - (cfg["cx"] + 0.5)) / w
    cam_data.shift_y = ((cfg["cy"] + 0.5) - h / 2.0) / max(w, h)
    cam_data.clip_start = 0.01
    cam_data.clip_end = 1000.0
    cam = bpy.data.objects.new("camera", cam_data)
    m = cfg["world_from_camera"]  # 4x4 row-major, optical frame (x right, y down, z ahead)
    # Blender's camera looks down its -z with y up: flip the optical y and z.
    mat = mathutils.Matrix([m[0:4], m[4:8], m[8:12], m[12:16]])
    flip = mathutils.Matrix(((1, 0, 0, 0), (0, -1, 0, 0), (0, 0, -1, 0), (0, 0, 0, 1)))
    cam.matrix_world = mat @ flip
    scene.collection.objects.link(cam)
    scene.camera = cam

    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x = w
    r.resolution_y = h
    r.resolution_percentage = 100
    r.pixel_aspect_x = 1.0
    r.pixel_aspect_y = cfg["fx"] / cfg["fy"]
    r.threads_mode = "FIXED"
    r.threads = cfg.get("threads", 2)
    r.film_transparent = False
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    scene.view_settings.view_transform = "Standard"
    c = scene.cycles
    c.device = "CPU"
    c.samples = cfg["samples"]
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.light_sampling_threshold = 0.0
    c.max_bounces = cfg.get("max_bounces", 12)
    c.diffuse_bounces = cfg.get("max_bounces", 12)
    c.glossy_bounces = cfg.get("max_bounces", 12)
    c.transparent_max_bounces = 8
    c.transmission_bounces = 0
    c.volume_bounces = 0
    # Cycles' defaults: indirect samples clamped at 10 (far above any
    # radiance of these scenes but a firefly's) and filter glossy 1.0.
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 10.0
    c.blur_glossy = 1.0
    c.caustics_reflective = True
    c.filter_width = cfg.get("filter_width", 1.0)

    result = {"blender_version": bpy.app.version_string, "seconds": []}
    for seed, output in zip(cfg["seeds"], cfg["outputs"]):
        c.seed = seed
        exr = os.path.join(base, output + ".exr")
        r.filepath = exr
        t0 = time.time()
        bpy.ops.render.render(write_still=True)
        result["seconds"].append(time.time() - t0)
        image = bpy.data.images.load(exr)
        write_pfm(os.path.join(base, output), image.pixels[:], w, h)
        bpy.data.images.remove(image)
        os.remove(exr)
    tmp = os.path.join(base, cfg["result"]) + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f)
    os.replace(tmp, os.path.join(base, cfg["result"]))


if __name__ == "__main__":
    main()
