"""Edits: each kind rebuilds only what it touches (rebuild counts), gives the image the command
line renders for the same scene written by hand, and an invalid one changes nothing. Dicts and
saved files render the same image from anywhere."""

from __future__ import annotations

import copy
import os

import numpy as np
import pytest

import lumen_rt as lumen
from conftest import SCENES, SHOWCASE, cli_exr, run_lumen, same_bits

MESH = (SCENES / "meshes" / "blob.obj").resolve()


def showcase_text(*replacements: tuple[str, str]) -> str:
    """The showcase's RON with its mesh path absolute and each (old, new) replaced once."""
    text = SHOWCASE.read_text().replace('"meshes/blob.obj"', f'"{MESH}"')
    for old, new in replacements:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def cli_of_text(tmp_path, text: str, *flags) -> np.ndarray:
    path = tmp_path / "hand.ron"
    path.write_text(text)
    return cli_exr(tmp_path, path, *flags, name="hand")


def counts(scene) -> tuple[int, int, int, int]:
    r = scene.rebuilds
    assert set(r) == {"geometry", "materials", "lights", "camera"}
    return r["geometry"], r["materials"], r["lights"], r["camera"]


def test_each_kind_of_edit_rebuilds_only_its_data_and_renders_the_hand_edited_file(tmp_path):
    scene = lumen.load(SHOWCASE)
    assert counts(scene) == (0, 0, 0, 0)
    scene.render()
    assert counts(scene) == (1, 1, 1, 1)

    scene.materials["red"].diffuse = (0.1, 0.8, 0.1)
    img = scene.render()
    assert counts(scene) == (1, 2, 1, 1)
    text = showcase_text(("diffuse: (0.75, 0.08, 0.06)", "diffuse: (0.1, 0.8, 0.1)"))
    assert same_bits(img, cli_of_text(tmp_path, text))

    scene.lights["lamp"].color = (1.0, 0.9, 0.8)
    img = scene.render()
    assert counts(scene) == (1, 2, 2, 1)
    text = showcase_text(
        ("diffuse: (0.75, 0.08, 0.06)", "diffuse: (0.1, 0.8, 0.1)"),
        ("color: (1.6, 1.5, 1.3)", "color: (1.0, 0.9, 0.8)"),
    )
    assert same_bits(img, cli_of_text(tmp_path, text))

    scene.lights[0].muted = True
    img = scene.render()
    assert counts(scene) == (1, 2, 3, 1)
    text2 = text.replace("color: (0.65, 0.6, 0.5)", "color: (0.0, 0.0, 0.0)")
    assert same_bits(img, cli_of_text(tmp_path, text2))
    assert scene.lights[0].muted and scene.lights[0].color == (0.65, 0.6, 0.5)
    scene.lights[0].muted = False

    scene.camera.eye = (0.0, 2.0, 8.0)
    img = scene.render()
    assert counts(scene) == (1, 2, 4, 2)
    text = text.replace("eye: (0.0, 2.2, 7.5)", "eye: (0.0, 2.0, 8.0)")
    assert same_bits(img, cli_of_text(tmp_path, text))
    assert scene.camera.eye == (0.0, 2.0, 8.0)

    scene.lights["spot"].cutoff = 30.0
    scene.lights["spot"].drop_off = 0.1
    scene.lights["spot"].direction = (0.0, -1.0, 0.0)
    scene.lights["lamp"].position = (1.0, 1.0, -2.0)
    scene.lights["lamp"].attenuation = (1.0, 0.1, 0.0)
    scene.materials["gold"].k_spec = 0.5
    scene.materials["amber"].k_trans = 0.2
    scene.camera.fov_y = 45.0
    img = scene.render()
    g, m, l, c = counts(scene)
    assert g == 1 and (m, l, c) == (3, 5, 3)


def test_add_mesh_rebuilds_the_geometry_exactly_once(tmp_path):
    scene = lumen.load(SHOWCASE)
    scene.render()
    vertices = np.array([[-3.0, 0.01, -3.0], [-1.0, 0.01, -3.0], [-2.0, 1.5, -3.0]])
    faces = np.array([[0, 1, 2]])
    scene.add_mesh(vertices, faces, material="gold", name="blob2")
    img = scene.render()
    assert counts(scene)[0] == 2
    scene.render()
    scene.render(spp=2)
    assert counts(scene)[0] == 2
    # The same mesh written inline in the file, rendered by the command line.
    inline = (
        '        Mesh(name: "blob2", data: (positions: [(-3.0, 0.01, -3.0), (-1.0, 0.01, -3.0), '
        '(-2.0, 1.5, -3.0)], faces: [(0, 1, 2)]), material: "gold"),\n    ],\n)'
    )
    text = showcase_text()
    text = text[: text.rindex("],")] + inline
    assert same_bits(img, cli_of_text(tmp_path, text))
    assert any(list(o)[0] == "Mesh" and o["Mesh"].get("name") == "blob2" for o in scene.to_dict()["objects"])


def test_an_invalid_edit_raises_and_leaves_the_scene_as_it_was():
    scene = lumen.load(SHOWCASE)
    before = scene.render()
    rebuilds = scene.rebuilds
    bad = [
        lambda: setattr(scene.materials["red"], "k_trans", 2.0),
        lambda: setattr(scene.materials["red"], "diffuse", (float("nan"), 0.0, 0.0)),
        lambda: setattr(scene.lights["lamp"], "cutoff", 20.0),
        lambda: setattr(scene.lights["sun"], "direction", (0.0, 0.0, 0.0)),
        lambda: setattr(scene.lights[2], "cutoff", 95.0),
        lambda: setattr(scene.camera, "look_at", (0.0, 2.2, 7.5)),
        lambda: setattr(scene.camera, "fov_y", 180.0),
        lambda: scene.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]], material="gold"),
        lambda: scene.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], material="nope"),
    ]
    for edit in bad:
        with pytest.raises(lumen.SceneError) as e:
            edit()
        assert isinstance(e.value, ValueError)
    with pytest.raises(lumen.SceneError) as e:
        scene.materials["red"].k_trans = 2.0
    assert str(e.value) == f'{SHOWCASE}: materials["red"]: k_trans must be in 0..=1, got 2'
    assert e.value.file == str(SHOWCASE)
    with pytest.raises(lumen.SceneError) as e:
        scene.lights["lamp"].cutoff = 20.0
    assert str(e.value) == "lights[1] is a Point light, which has no cutoff"
    with pytest.raises(KeyError):
        scene.materials["nope"]
    with pytest.raises(KeyError):
        scene.lights["nope"]
    with pytest.raises(IndexError):
        scene.lights[3]
    assert scene.materials["red"].k_trans == 0.0
    assert scene.camera.fov_y == 38.0
    assert same_bits(scene.render(), before)
    after = scene.rebuilds
    assert after == {k: v for k, v in rebuilds.items()}


def test_reset_drops_every_edit(showcase_exr):
    scene = lumen.load(SHOWCASE)
    scene.materials["red"].diffuse = (0.1, 0.8, 0.1)
    scene.lights["lamp"].muted = True
    scene.lights["spot"].solo()
    scene.reset()
    assert same_bits(scene.render(), showcase_exr)


def test_solo_lights_one_light(tmp_path):
    scene = lumen.load(SHOWCASE)
    scene.lights["spot"].solo()
    img = scene.render()
    dark = showcase_text(
        ("color: (0.65, 0.6, 0.5)", "color: (0.0, 0.0, 0.0)"),
        ("color: (1.6, 1.5, 1.3)", "color: (0.0, 0.0, 0.0)"),
    )
    assert same_bits(img, cli_of_text(tmp_path, dark))
    assert [l.soloed for l in scene.lights] == [False, False, True]
    scene.lights.unsolo()
    assert not any(l.soloed for l in scene.lights)


def test_from_dict_of_to_dict_renders_the_same_image_from_another_directory(tmp_path, showcase_exr):
    scene = lumen.load(SHOWCASE)
    d = scene.to_dict()
    assert d["camera"]["width"] == 640 and "red" in d["materials"]
    assert d["objects"][1] == {
        "Sphere": {"name": "red ball", "center": (-1.55, 0.7, 0.3), "radius": 0.7, "material": "red"}
    }
    cwd = os.getcwd()
    try:
        os.chdir(SHOWCASE.parents[1])
        relative = lumen.load("scenes/showcase.ron").to_dict()
        os.chdir(tmp_path)
        again = lumen.Scene.from_dict(relative)
        assert same_bits(again.render(), showcase_exr)
        assert again.path is None
        assert same_bits(lumen.Scene.from_dict(copy.deepcopy(d)).render(), showcase_exr)
    finally:
        os.chdir(cwd)


def test_from_dict_takes_relative_mesh_paths_from_base_and_numpy_values(showcase_exr):
    d = lumen.load(SHOWCASE).to_dict()
    d["objects"][6]["Mesh"]["path"] = "meshes/blob.obj"
    d["camera"]["eye"] = np.array([0.0, 2.2, 7.5])
    d["objects"][1]["Sphere"]["radius"] = np.float32(0.7).astype(np.float64)
    assert same_bits(lumen.Scene.from_dict(d, base=SCENES).render(), showcase_exr)
    with pytest.raises(lumen.SceneError) as e:
        lumen.Scene.from_dict(d, base=SCENES / "nowhere")
    assert str(e.value).startswith('objects[6] (Mesh "blob"): path ')


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d["objects"][2]["Sphere"].update(radius=-1), 'objects[2] (Sphere "blue ball"): radius must be > 0, got -1'),
        (lambda d: d["objects"][1]["Sphere"].update(radius="big"), "objects[1].Sphere.radius: "),
        (lambda d: d["camera"].update(zoom=2), "camera.zoom: unknown field `zoom`"),
        (lambda d: d["camera"].update(eye=(1, 2)), "camera.eye: expected sequence of length 3, got 2"),
        (lambda d: d["camera"].update(width=10.5), "camera.width: expected a whole number of pixels, got 10.5"),
        (lambda d: d["objects"].__setitem__(0, {"Cube": {}}), "objects[0]: unknown variant `Cube`"),
        (lambda d: d["materials"]["red"].update(k_trans=1.5), 'materials["red"]: k_trans must be in 0..=1, got 1.5'),
        (lambda d: d["lights"][0]["Directional"].update(color=(float("nan"), 0, 0)), 'lights[0] (Directional "sun"): color must be finite'),
        (lambda d: d.pop("camera"), "missing field `camera`"),
    ],
)
def test_a_bad_dict_names_the_field(change, message):
    d = lumen.load(SHOWCASE).to_dict()
    change(d)
    with pytest.raises(lumen.SceneError) as e:
        lumen.Scene.from_dict(d)
    assert str(e.value).startswith(message), str(e.value)
    assert (e.value.file, e.value.line, e.value.column) == (None, None, None)


def test_save_writes_ron_that_lumen_render_renders_to_the_same_image(tmp_path):
    scene = lumen.load(SHOWCASE)
    scene.materials["blue"].diffuse = (0.9, 0.2, 0.1)
    scene.lights["sun"].muted = True
    scene.add_mesh([[-3.0, 0.01, -3.0], [-1.0, 0.01, -3.0], [-2.0, 1.5, -3.0]], [[0, 1, 2]], material="gold")
    img = scene.render()
    for folder in (tmp_path, SCENES):
        out = folder / "edited_by_pytest.ron"
        try:
            scene.save(out)
            assert same_bits(cli_exr(tmp_path, out, name="saved"), img)
            text = out.read_text()
            assert "Mesh(" in text and "positions" in text
        finally:
            out.unlink(missing_ok=True)
    # Saved next to the mesh, the path stays relative, as a hand-written scene has it.
    out = SCENES / "edited_by_pytest.ron"
    try:
        scene.save(out)
        assert 'path: "meshes/blob.obj"' in out.read_text()
    finally:
        out.unlink(missing_ok=True)
    # And it loads back into Python with the same image.
    scene.save(tmp_path / "back.ron")
    assert same_bits(lumen.load(tmp_path / "back.ron").render(), img)
    check = run_lumen("check", tmp_path / "back.ron")
    assert "ok: 8 objects, 3 lights, 6 materials" in check.stdout


def test_a_scene_pickles_as_its_dict_and_renders_the_same_image():
    import pickle

    scene = lumen.load(SHOWCASE)
    scene.materials["red"].diffuse = (0.1, 0.8, 0.1)
    scene.add_mesh([[-3.0, 0.01, -3.0], [-1.0, 0.01, -3.0], [-2.0, 1.5, -3.0]], [[0, 1, 2]], material="gold")
    again = pickle.loads(pickle.dumps(scene))
    assert again.path is None
    assert same_bits(again.render(), scene.render())
