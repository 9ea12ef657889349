"""User input never panics: wrong types, shapes, dtypes, ranges, NaN, bad dicts and paths raise
ordinary Python exceptions (a Rust panic would surface as pyo3's PanicException, a
BaseException that ``pytest.raises(Exception)`` does not catch)."""

from __future__ import annotations

import numpy as np
import pytest

import lumen_rt as lumen
from conftest import SHOWCASE, same_bits

NAN, INF = float("nan"), float("inf")


@pytest.fixture(scope="module")
def scene():
    return lumen.load(SHOWCASE)


def raises(kind, f, *args, **kwargs):
    with pytest.raises(kind) as e:
        f(*args, **kwargs)
    assert isinstance(e.value, Exception)
    return e.value


@pytest.mark.parametrize(
    "kwargs, kind",
    [
        (dict(width=0), ValueError),
        (dict(width=-1), ValueError),
        (dict(height=16385), ValueError),
        (dict(width=2**70), ValueError),
        (dict(width=1.5), TypeError),
        (dict(width="640"), TypeError),
        (dict(spp=0), ValueError),
        (dict(spp=5000), ValueError),
        (dict(adaptive=NAN), ValueError),
        (dict(adaptive=-1.0), ValueError),
        (dict(adaptive=INF), ValueError),
        (dict(adaptive="x"), TypeError),
        (dict(precision="f16"), ValueError),
        (dict(precision=64), TypeError),
        (dict(threads=0), ValueError),
        (dict(threads=2000), ValueError),
    ],
)
def test_bad_render_arguments(scene, kwargs, kind):
    raises(kind, scene.render, **kwargs)


def test_bad_aovs_probes_and_images(scene, tmp_path):
    assert "unknown AOV" in str(raises(ValueError, scene.render_aovs, ["nope"]))
    raises(TypeError, scene.render_aovs, [1])
    assert list(scene.render_aovs("depth", width=8, height=8)) == ["depth"]
    assert "outside the 640x360 image" in str(raises(ValueError, scene.probe, 640, 0))
    raises(ValueError, scene.probe, -1, 0)
    raises(ValueError, scene.probe, 0, 10**30)
    raises(TypeError, scene.probe, 1.5, 2)
    raises(ValueError, scene.encode, "jpg")
    raises(ValueError, lumen.write_image, tmp_path / "x.png", np.zeros((4, 4, 4), np.float32))
    raises(ValueError, lumen.write_image, tmp_path / "x.png", np.zeros((0, 4, 3), np.float32))
    raises(TypeError, lumen.write_image, tmp_path / "x.png", np.zeros((4, 4, 3), np.float64))
    raises(TypeError, lumen.write_image, tmp_path / "x.png", np.zeros((4, 3), np.float32))
    raises(ValueError, lumen.write_image, tmp_path / "x.jpg", np.zeros((4, 4, 3), np.float32))
    raises(OSError, lumen.write_image, tmp_path / "no" / "x.png", np.zeros((4, 4, 3), np.float32))


def test_bad_edits_leave_the_scene_alone(scene):
    before = scene.render(width=64, height=36)
    red, lamp, spot = scene.materials["red"], scene.lights["lamp"], scene.lights["spot"]
    raises(TypeError, setattr, red, "diffuse", "abc")
    raises(ValueError, setattr, red, "diffuse", (1, 2))
    raises(ValueError, setattr, red, "diffuse", [[1, 2, 3]])
    raises(TypeError, setattr, red, "diffuse", None)
    raises(lumen.SceneError, setattr, red, "diffuse", (NAN, 0, 0))
    raises(lumen.SceneError, setattr, red, "specular", (-1, 0, 0))
    raises(TypeError, setattr, red, "k_spec", (1, 2, 3))
    raises(lumen.SceneError, setattr, red, "k_spec", INF)
    raises(lumen.SceneError, setattr, red, "k_spec", 1e300)
    raises(AttributeError, setattr, red, "shininess", 1.0)
    raises(AttributeError, getattr, red, "shininess")
    raises(TypeError, setattr, lamp, "color", None)
    raises(lumen.SceneError, setattr, lamp, "color", (-1, 0, 0))
    raises(lumen.SceneError, setattr, lamp, "attenuation", (0, 0, 0))
    raises(lumen.SceneError, setattr, spot, "drop_off", -1)
    raises(AttributeError, getattr, lamp, "cutoff")
    raises(AttributeError, setattr, lamp, "kind", "Spot")
    raises(TypeError, scene.lights.__getitem__, 1.5)
    raises(TypeError, scene.lights.__getitem__, None)
    raises(lumen.SceneError, setattr, scene.camera, "eye", (INF, 0, 0))
    raises(lumen.SceneError, setattr, scene.camera, "up", (0, 0, 0))
    raises(lumen.SceneError, setattr, scene.camera, "fov_y", NAN)
    raises(AttributeError, setattr, scene.camera, "width", 3)
    assert same_bits(scene.render(width=64, height=36), before)


@pytest.mark.parametrize(
    "vertices, faces, normals, kind",
    [
        (np.zeros(3), [[0, 1, 2]], None, ValueError),
        (np.zeros((3, 2)), [[0, 1, 2]], None, ValueError),
        (np.zeros((2, 3, 3)), [[0, 1, 2]], None, ValueError),
        ([["a", "b", "c"]] * 3, [[0, 1, 2]], None, TypeError),
        (np.eye(3), [[0.0, 1.0, 2.0]], None, TypeError),
        (np.eye(3), [[0, 1]], None, ValueError),
        (np.eye(3), [[0, 1, -2]], None, ValueError),
        (np.eye(3), np.array([[0, 1, 2**40]], np.uint64), None, ValueError),
        (np.eye(3), [[0, 1, 3]], None, lumen.SceneError),
        (np.full((3, 3), NAN), [[0, 1, 2]], None, lumen.SceneError),
        (np.eye(3), [[0, 1, 2]], np.eye(2, 3), lumen.SceneError),
        (np.eye(3), [[0, 1, 2]], np.zeros((3, 2)), ValueError),
        (np.zeros((0, 3)), np.zeros((0, 3), np.int64), None, ValueError),
        (np.eye(3), [[0, 1, 2]], [[object()] * 3] * 3, TypeError),
    ],
)
def test_bad_meshes(scene, vertices, faces, normals, kind):
    scene.render(width=8, height=8)
    before = scene.rebuilds
    raises(kind, scene.add_mesh, vertices, faces, "gold", normals=normals)
    scene.render(width=8, height=8)
    assert scene.rebuilds["geometry"] == before["geometry"]


def test_a_good_mesh_takes_any_int_and_float_dtypes(scene):
    v = np.array([[-3, 0.01, -3], [-1, 0.01, -3], [-2, 1.5, -3]], np.float32)
    scene.add_mesh(v, np.array([[0, 1, 2]], np.uint8), material="gold", normals=np.tile([0, 0, 1], (3, 1)))
    scene.reset()


@pytest.mark.parametrize(
    "d, kind",
    [
        ([], TypeError),
        ("scene", TypeError),
        ({}, lumen.SceneError),
        ({1: 2}, lumen.SceneError),
        ({"camera": None, "objects": []}, lumen.SceneError),
        ({"camera": {"eye": (0, 0, 5), "look_at": (0, 0, 0), "fov_y": 40, "width": 10**30, "height": 4}, "objects": []}, lumen.SceneError),
        ({"camera": {"eye": (0, 0, 5), "look_at": (0, 0, 0), "fov_y": 40, "width": 4, "height": 4}, "objects": [{"Sphere": 3}]}, lumen.SceneError),
        ({"camera": {"eye": (0, 0, 5), "look_at": (0, 0, 0), "fov_y": 40, "width": 4, "height": 4}, "objects": [], "materials": {"m": {"k_spec": NAN}}}, lumen.SceneError),
    ],
)
def test_bad_dicts(d, kind):
    raises(kind, lumen.Scene.from_dict, d)


def test_bad_paths_and_parameters(tmp_path):
    raises(TypeError, lumen.load, 123)
    raises(lumen.SceneError, lumen.load, tmp_path)
    raises(lumen.SceneError, lumen.load, SHOWCASE, count=3)
    raises(TypeError, lumen.load, SHOWCASE, count=[1])
    raises(lumen.SceneError, lumen.load, "scenes/spheres.rhai", **{"not a name": 1})
    raises(TypeError, lumen.Scene)
    scene = lumen.load(SHOWCASE)
    raises(OSError, scene.save, tmp_path / "missing" / "x.ron")
