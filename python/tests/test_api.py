"""Each line of the API against the command line's own output: EXR values, PNG bytes, the
probe's JSON, the AOV files, scripts with -D and --frames, .ray files."""

from __future__ import annotations

import json

import numpy as np
import pytest

import lumen_rt as lumen
from conftest import ROOT, SCENES, SHOWCASE, cli_exr, read_exr, run_lumen, same_bits

RAY = """#version HMCCS155FALL2005
// one emissive sphere straight ahead, and a box lumen cannot draw
#background 0 0 1
#camera 0 0 5  0 0 -1  0 1 0  20
#material -n glow -- 0 0 0  0 0 0  0 0 0  1 1 0  0 0  1
#sphere -n ball -m glow -- 0 0 0 1
#box -n crate -m glow -- 0 0 0 1 1 1
#rayfile_end
"""


def test_render_is_the_exr_of_lumen_render(showcase_exr):
    scene = lumen.load(SHOWCASE)
    img = scene.render()
    assert isinstance(img, np.ndarray) and img.dtype == np.float32
    assert img.shape == (360, 640, 3) == (scene.height, scene.width, 3)
    assert same_bits(img, showcase_exr)
    # Row 0 is the top: the floor is at the bottom of the showcase, the dark sky on top.
    assert img[0].mean() < img[-1].mean()


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(spp=4), ["--spp", 4]),
        (dict(adaptive=0.05), ["--adaptive", 0.05]),
        (dict(adaptive=0.05, spp=4), ["--adaptive", 0.05, "--spp", 4]),
        (dict(precision="f64"), ["--precision", "f64"]),
        (dict(width=320, height=180, threads=2), ["--width", 320, "--height", 180, "--threads", 2]),
        (
            dict(spp=4, adaptive=0.05, precision="f64", width=320, height=180, threads=2),
            ["--spp", 4, "--adaptive", 0.05, "--precision", "f64", "--width", 320, "--height", 180, "--threads", 2],
        ),
        (dict(width=97), ["--width", 97]),
    ],
)
def test_render_options_are_the_command_lines(tmp_path, kwargs, flags):
    scene = lumen.load(SHOWCASE)
    img = scene.render(**kwargs)
    assert same_bits(img, cli_exr(tmp_path, SHOWCASE, *flags)), (kwargs, flags)
    # The options are those of one call: the next plain render is the plain image.
    assert scene.render().shape == (360, 640, 3)


def test_one_thread_or_two_give_the_same_bits():
    scene = lumen.load(SHOWCASE)
    assert same_bits(scene.render(threads=1, width=200, height=120), scene.render(threads=2, width=200, height=120))


def test_width_and_height_set_the_size_of_later_renders(tmp_path):
    scene = lumen.load(SHOWCASE)
    scene.width, scene.height = 160, 90
    assert (scene.width, scene.height) == (160, 90)
    assert same_bits(scene.render(), cli_exr(tmp_path, SHOWCASE, "--width", 160, "--height", 90))
    # A render's own size is for that render only.
    assert scene.render(width=320).shape == (90, 320, 3)
    assert (scene.width, scene.height) == (160, 90)
    assert scene.render().shape == (90, 160, 3)
    scene.width = None
    assert (scene.width, scene.height) == (640, 90)
    assert scene.render().shape == (90, 640, 3)


def test_repr_png_is_the_png_lumen_render_writes(tmp_path):
    out = tmp_path / "showcase.png"
    run_lumen("render", SHOWCASE, "-o", out, "--quiet")
    scene = lumen.load(SHOWCASE)
    png = scene._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert png == out.read_bytes()
    # And the EXR bytes too, through encode().
    exr = tmp_path / "showcase.exr"
    run_lumen("render", SHOWCASE, "-o", exr, "--quiet")
    assert scene.encode("exr") == exr.read_bytes()


def test_write_image_writes_what_lumen_render_writes(tmp_path, showcase_exr):
    lumen.write_image(tmp_path / "again.exr", showcase_exr)
    assert same_bits(read_exr(tmp_path / "again.exr"), showcase_exr)
    cli_png = tmp_path / "cli.png"
    run_lumen("render", SHOWCASE, "-o", cli_png, "--quiet")
    lumen.write_image(tmp_path / "again.png", showcase_exr)
    assert (tmp_path / "again.png").read_bytes() == cli_png.read_bytes()


@pytest.mark.parametrize("per_light", [False, True])
def test_render_aovs_are_the_aov_files(tmp_path, per_light):
    names = ["diffuse", "normal", "depth", "specular", "transmission", "shadow", "object", "clip"]
    out = tmp_path / "o.exr"
    flags = ["--aov", ",".join(names)] + (["--aov-per-light"] if per_light else [])
    run_lumen("render", SHOWCASE, "-o", out, "--quiet", *flags)
    files = {p.name[len("o."):-len(".exr")]: p for p in tmp_path.glob("o.*.exr")}
    layers = lumen.load(SHOWCASE).render_aovs(names, per_light=per_light)
    assert sorted(layers) == sorted(files)
    if per_light:
        assert "diffuse.L2" in layers and "specular.L0" in layers
    for name, values in layers.items():
        assert values.dtype == np.float32 and values.shape == (360, 640, 3)
        assert same_bits(values, read_exr(files[name])), name


def test_the_five_terms_add_up_to_the_image():
    scene = lumen.load(SHOWCASE)
    terms = scene.render_aovs(["emission", "ambient", "diffuse", "specular", "transmission"])
    total = terms["emission"] + terms["ambient"] + terms["diffuse"] + terms["specular"] + terms["transmission"]
    # The renderer sums them in this order; background pixels are the background colour.
    img = scene.render()
    hit = scene.render_aovs(["object"])["object"][..., 0] > 0
    assert np.array_equal(total[hit], img[hit])


@pytest.mark.parametrize("pixel", [(200, 170), (0, 0), (639, 359), (400, 120)])
def test_probe_is_the_json_of_lumen_probe(pixel):
    x, y = pixel
    cli = run_lumen("probe", SHOWCASE, "--pixel", f"{x},{y}", "--json").stdout
    assert lumen.load(SHOWCASE).probe(x, y) == json.loads(cli)


def test_probe_follows_edits_and_size():
    scene = lumen.load(SHOWCASE)
    scene.render(spp=4)
    cli = run_lumen("probe", SHOWCASE, "--pixel", "100,50", "--json", "--width", 320, "--height", 180).stdout
    assert scene.probe(100, 50, width=320, height=180) == json.loads(cli)
    before = scene.probe(200, 170)["value"]
    scene.lights["lamp"].muted = True
    scene.lights["sun"].muted = True
    scene.lights["spot"].muted = True
    after = scene.probe(200, 170)
    assert after["value"] != before
    # With every light dark only emission and ambient remain.
    t = after["terms"]
    assert t["diffuse"] == [0.0, 0.0, 0.0] and t["specular"] == [0.0, 0.0, 0.0]


def test_scripts_take_keyword_arguments_as_defines_and_a_frame(tmp_path):
    script = SCENES / "spheres.rhai"
    ring = lumen.load(script, count=12, frame=3)
    out = tmp_path / "ring.exr"
    run_lumen("render", script, "-o", out, "--quiet", "-D", "count=12", "--frames", "3..3")
    assert same_bits(ring.render(), read_exr(tmp_path / "ring_0003.exr"))
    other = lumen.load(script, count=12, radius=2.5)
    assert same_bits(other.render(), cli_exr(tmp_path, script, "-D", "count=12", "-D", "radius=2.5"))


def test_ray_files_load_with_their_warnings(tmp_path):
    path = tmp_path / "glow.ray"
    path.write_text(RAY)
    scene = lumen.load(path)
    cli = run_lumen("render", path, "-o", tmp_path / "glow.exr")
    assert [f"lumen: warning: {w}" for w in scene.warnings] == [
        line for line in cli.stderr.splitlines() if line.startswith("lumen: warning:")
    ]
    assert same_bits(scene.render(), read_exr(tmp_path / "glow.exr"))
    with pytest.raises(lumen.SceneError) as e:
        lumen.load(path, strict=True)
    cli = run_lumen("check", path, "--strict", check=False)
    assert f"lumen: error: {e.value}" == cli.stderr.strip()


def test_scene_error_is_the_command_lines_message_with_line_and_column():
    for bad in sorted((ROOT / "tests" / "bad").glob("*.ron"))[:40]:
        cli = run_lumen("check", bad, check=False)
        assert cli.returncode == 1
        with pytest.raises(lumen.SceneError) as e:
            lumen.load(bad)
        assert isinstance(e.value, ValueError)
        assert f"lumen: error: {e.value}" == cli.stderr.strip(), bad
        assert e.value.file == str(bad)
        # The line and column are those the message starts with.
        place = str(e.value)[len(str(bad)) :].split(":")
        if e.value.line is not None:
            assert (int(place[1]), int(place[2])) == (e.value.line, e.value.column), bad


def test_scene_error_of_a_broken_file_has_its_line_and_column(tmp_path):
    text = SHOWCASE.read_text().replace("radius: 0.45", "radius: -0.45")
    path = tmp_path / "broken.ron"
    path.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "radius: -0.45" in l)
    column = text.splitlines()[line - 1].index("radius: -0.45") + 1
    with pytest.raises(lumen.SceneError) as e:
        lumen.load(path)
    assert (e.value.file, e.value.line) == (str(path), line)
    assert e.value.column is not None and abs(e.value.column - column) <= len("radius: ")
    cli = run_lumen("check", path, check=False)
    assert cli.stderr.strip() == f"lumen: error: {e.value}"
    assert 'objects[2] (Sphere "blue ball"): radius must be > 0, got -0.45' in str(e.value)


def test_a_missing_file_is_a_scene_error(tmp_path):
    with pytest.raises(lumen.SceneError) as e:
        lumen.load(tmp_path / "nope.ron")
    cli = run_lumen("check", tmp_path / "nope.ron", check=False)
    assert cli.stderr.strip() == f"lumen: error: {e.value}"
    assert e.value.file == str(tmp_path / "nope.ron") and e.value.line is None
