#!/usr/bin/env python3
"""A scene made in Python: a numpy torus knot over a floor, a point light swept around it, and
a contact sheet of the sweep.

    python python/examples/light_sweep.py -o sweep.png [--frames 12] [--columns 4] [--size 240x135]

The floor, camera and materials come from a dict (the RON format's structure); the knot is a
tube around a (2, 3) torus knot, built with numpy and added with ``scene.add_mesh``. Each frame
moves the light, so only the light list is rebuilt: ``scene.rebuilds`` is printed at the end
(one geometry build for the whole sweep).
"""

from __future__ import annotations

import argparse

import numpy as np

import lumen_rt as lumen

BASE = {
    "camera": {"eye": (0.0, 3.2, 7.0), "look_at": (0.0, 0.9, 0.0), "fov_y": 38.0, "width": 240, "height": 135},
    "background": (0.02, 0.02, 0.04),
    "ambient": (0.06, 0.06, 0.06),
    "materials": {
        "floor": {"ambient": (0.6, 0.6, 0.6), "diffuse": (0.6, 0.58, 0.55)},
        "knot": {"ambient": (0.3, 0.1, 0.4), "diffuse": (0.55, 0.25, 0.85), "specular": (1.0, 1.0, 1.0), "k_spec": 0.35},
    },
    "lights": [
        {"Point": {"name": "lamp", "position": (3.0, 2.5, 0.0), "color": (1.4, 1.3, 1.1), "attenuation": (1.0, 0.0, 0.04)}},
        {"Directional": {"name": "fill", "direction": (0.3, -1.0, -0.6), "color": (0.15, 0.15, 0.2)}},
    ],
    "objects": [{"Plane": {"name": "floor", "point": (0.0, 0.0, 0.0), "normal": (0.0, 1.0, 0.0), "material": "floor"}}],
}


def torus_knot(p: int = 2, q: int = 3, segments: int = 360, sides: int = 16, tube: float = 0.18):
    """Vertices (N, 3), faces (M, 3) and smooth normals (N, 3) of a tube along a (p, q) knot."""
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    r = 1.0 + 0.45 * np.cos(q * t)
    centre = np.stack([r * np.cos(p * t), 1.1 + 0.45 * np.sin(q * t), r * np.sin(p * t)], axis=1)
    tangent = np.roll(centre, -1, axis=0) - np.roll(centre, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    # A frame around the curve: any vector not along the tangent, made orthogonal.
    side = np.cross(tangent, [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    up = np.cross(side, tangent)
    a = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.cos(a)[None, :, None] * side[:, None, :] + np.sin(a)[None, :, None] * up[:, None, :]
    normals = ring.reshape(-1, 3)
    vertices = (centre[:, None, :] + tube * ring).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(segments), np.arange(sides), indexing="ij")
    a00 = i * sides + j
    a10 = ((i + 1) % segments) * sides + j
    a01 = i * sides + (j + 1) % sides
    a11 = ((i + 1) % segments) * sides + (j + 1) % sides
    # Counter-clockwise seen from outside the tube.
    faces = np.concatenate([np.stack([a00, a01, a10], -1), np.stack([a10, a01, a11], -1)]).reshape(-1, 3)
    return vertices, faces, normals


def contact_sheet(images: list, columns: int, gap: int = 4) -> np.ndarray:
    """The images in a grid, ``columns`` wide, on a black sheet."""
    h, w, _ = images[0].shape
    rows = -(-len(images) // columns)
    sheet = np.zeros((rows * h + (rows - 1) * gap, columns * w + (columns - 1) * gap, 3), np.float32)
    for k, img in enumerate(images):
        r, c = divmod(k, columns)
        sheet[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = img
    return sheet


def main() -> None:
    parser = argparse.ArgumentParser(description="Sweep a light around a numpy-made mesh.")
    parser.add_argument("-o", "--output", default="sweep.png", help="the contact sheet (.png or .exr)")
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("--columns", type=int, default=4)
    parser.add_argument("--size", default="240x135", help="WIDTHxHEIGHT of each frame")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))

    scene = lumen.Scene.from_dict(BASE)
    vertices, faces, normals = torus_knot()
    scene.add_mesh(vertices, faces, material="knot", normals=normals, name="knot")
    lamp = scene.lights["lamp"]
    frames = []
    for k in range(args.frames):
        angle = 2.0 * np.pi * k / args.frames
        lamp.position = (3.0 * np.cos(angle), 2.5, 3.0 * np.sin(angle))
        frames.append(scene.render(width=width, height=height))
    lumen.write_image(args.output, contact_sheet(frames, args.columns))
    print(f"wrote {args.output}: {len(frames)} frames of {width}x{height}, {len(faces)} triangles")
    print(f"rebuilds: {scene.rebuilds}")


if __name__ == "__main__":
    main()
