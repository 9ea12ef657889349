"""A small scene made in Blender and written by Blender's own glTF exporter.

Rerun (Python 3.13, bpy from PyPI):
    python3.13 -m venv target/bpy-venv && target/bpy-venv/bin/pip install bpy==5.2.3
    target/bpy-venv/bin/python tools/gltf/blender_scene.py tests/gltf

Writes blender-scene.glb (and blender-scene.gltf + .bin, the same scene as separate files):
a ground plane, a smooth sphere, a cube under a rotated and scaled empty (a node hierarchy),
the same cone mesh placed three times (linked duplicates: one glTF mesh, three nodes), four
materials, a sun, a point and a spot light, and a camera. Nothing is random.
"""

import math
import os
import sys

import bpy

out = sys.argv[-1] if len(sys.argv) > 1 else "."
os.makedirs(out, exist_ok=True)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def material(name, color, metallic=0.0, roughness=0.5, emission=None):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Metallic"].default_value = metallic
    bsdf.inputs["Roughness"].default_value = roughness
    if emission is not None:
        bsdf.inputs["Emission Color"].default_value = (*emission, 1.0)
        bsdf.inputs["Emission Strength"].default_value = 1.0
    return m


def place(obj, mat):
    obj.data.materials.clear()
    obj.data.materials.append(mat)
    return obj


ground = material("Ground", (0.6, 0.6, 0.6), roughness=0.9)
red = material("Red", (0.8, 0.1, 0.1), roughness=0.3)
gold = material("Gold", (0.9, 0.6, 0.2), metallic=0.7, roughness=0.4)
glow = material("Glow", (0.1, 0.1, 0.1), emission=(0.2, 0.8, 1.0))

bpy.ops.mesh.primitive_plane_add(size=10.0, location=(0, 0, 0))
place(bpy.context.object, ground).name = "Floor"

bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=0.8, location=(-1.5, 0.5, 0.8))
sphere = place(bpy.context.object, red)
sphere.name = "Ball"
bpy.ops.object.shade_smooth()

bpy.ops.object.empty_add(location=(1.5, -0.5, 0.0))
pivot = bpy.context.object
pivot.name = "Pivot"
pivot.rotation_euler = (0.0, 0.0, math.radians(30))
pivot.scale = (1.0, 1.0, 1.5)
bpy.ops.mesh.primitive_cube_add(size=0.8, location=(0, 0, 0.4))
cube = place(bpy.context.object, gold)
cube.name = "Box"
cube.parent = pivot

bpy.ops.mesh.primitive_cone_add(vertices=12, radius1=0.3, depth=0.6, location=(0, 2.0, 0.3))
cone = place(bpy.context.object, glow)
cone.name = "Cone"
for k, x in enumerate((-1.0, 1.0)):
    twin = cone.copy()  # a linked duplicate: the same mesh data
    twin.name = f"Cone.{k + 1}"
    twin.location = (x, 2.0, 0.3)
    scene.collection.objects.link(twin)

sun = bpy.data.lights.new("Sun", "SUN")
sun.energy = 0.8
sun_obj = bpy.data.objects.new("Sun", sun)
sun_obj.rotation_euler = (math.radians(40), 0.0, math.radians(30))
scene.collection.objects.link(sun_obj)

lamp = bpy.data.lights.new("Lamp", "POINT")
lamp.energy = 150.0
lamp.color = (1.0, 0.9, 0.8)
lamp_obj = bpy.data.objects.new("Lamp", lamp)
lamp_obj.location = (2.0, -2.0, 3.0)
scene.collection.objects.link(lamp_obj)

spot = bpy.data.lights.new("Spot", "SPOT")
spot.energy = 250.0
spot.spot_size = math.radians(50)
spot.spot_blend = 0.3
spot_obj = bpy.data.objects.new("Spot", spot)
spot_obj.location = (0.0, 0.0, 4.0)
scene.collection.objects.link(spot_obj)

cam = bpy.data.cameras.new("Camera")
cam.lens_unit = "FOV"
cam.angle = math.radians(50)
cam_obj = bpy.data.objects.new("Camera", cam)
cam_obj.location = (0.0, -7.0, 4.0)
cam_obj.rotation_euler = (math.radians(62), 0.0, 0.0)
scene.collection.objects.link(cam_obj)
scene.camera = cam_obj
scene.render.resolution_x = 640
scene.render.resolution_y = 400

common = dict(export_lights=True, export_cameras=True, export_apply=True)
bpy.ops.export_scene.gltf(filepath=os.path.join(out, "blender-scene.glb"), export_format="GLB", **common)
bpy.ops.export_scene.gltf(filepath=os.path.join(out, "blender-scene.gltf"), export_format="GLTF_SEPARATE", **common)
print("wrote", out)
