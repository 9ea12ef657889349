"""The notebook inspector's kernel side, with the comm replaced by a list of the messages sent,
and render(progress=...). The front end in a real JupyterLab: tests/browser/notebook.test.mjs."""

from __future__ import annotations

import _thread
import gc
import os
import resource
import signal
import threading
import time

import numpy as np
import pytest

import lumen_rt as lumen

pytest.importorskip("anywidget")

SHOWCASE = os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "showcase.ron")


class Recording(lumen.Inspector):
    """An inspector whose comm messages are kept instead of sent."""

    def __init__(self, *args, **kwargs):
        self.sent = []
        self.answered = threading.Condition()
        super().__init__(*args, **kwargs)

    def send(self, content, buffers=None):
        with self.answered:
            self.sent.append((content, list(buffers or [])))
            self.answered.notify_all()

    def ask(self, method, timeout=30, **args):
        """Sends a request as the widget does and waits for its answer."""
        rid = len(self.sent) + 1000 + int(time.monotonic_ns() % 100000)
        self._on_msg(self, {"id": rid, "method": method, "args": args}, [])
        with self.answered:
            assert self.answered.wait_for(lambda: any(c.get("id") == rid for c, _ in self.sent), timeout)
        return next((c, b) for c, b in self.sent if c.get("id") == rid)


@pytest.fixture
def scene():
    return lumen.load(SHOWCASE)


def test_an_inspector_shows_the_scenes_render_and_its_probes(scene):
    ins = Recording(scene, layer="diffuse")
    try:
        assert ins.wait()
        assert ins.generation == 1 and ins.layer == "diffuse" and ins.view == "image"
        np.testing.assert_array_equal(ins.image, scene.render())
        ins.pins = [(200, 170), (10, 5)]
        assert ins.probes == [scene.probe(200, 170), scene.probe(10, 5)]
        content, _ = ins.ask("probe", x=200, y=170)
        assert content["ok"] and content["value"] == scene.probe(200, 170)
        # A layer is the f32 RGB of render_aovs, little-endian, with its size.
        content, (data,) = ins.ask("layer", name="diffuse.L2")
        assert content["value"]["width"] == 640 and content["value"]["height"] == 360
        got = np.frombuffer(data, dtype="<f4").reshape(360, 640, 3)
        np.testing.assert_array_equal(got, scene.render_aovs(["diffuse"], per_light=True)["diffuse.L2"])
        arrows, _ = ins.ask("arrows", x=200, y=170)
        assert arrows["value"]["x"] == 200 and len(arrows["value"]["lights"]) == len(scene.lights)
        glb, (data,) = ins.ask("scene_glb")
        assert bytes(data[:4]) == b"glTF"
        state, _ = ins.ask("state")
        names = [light["name"] for light in state["value"]["lights"]]
        assert names == [light.name for light in scene.lights]
        assert state["value"]["layers"] == scene.layers and "diffuse.L0" in scene.layers
    finally:
        ins.close()


def test_the_clip_layer_is_its_marking_as_the_page_shows_it(scene):
    ins = Recording(scene)
    try:
        assert ins.wait()
        content, (data,) = ins.ask("layer", name="clip")
        got = np.frombuffer(data, dtype="<f4").reshape(360, 640, 3)
        # The marking from the beauty values: magenta where not finite, red where a channel
        # is over 1, else half the value.
        beauty = scene.render()
        over = (beauty > 1.0).any(axis=2, keepdims=True)
        bad = ~np.isfinite(beauty).all(axis=2, keepdims=True)
        expected = np.where(bad, [1.0, 0.0, 1.0], np.where(over, [1.0, 0.0, 0.0], 0.5 * beauty))
        np.testing.assert_array_equal(got, expected.astype(np.float32))
        assert over.any(), "the showcase has clipped pixels"
    finally:
        ins.close()


def test_bad_arguments_are_refused(scene):
    with pytest.raises(ValueError, match="view must be one of"):
        lumen.Inspector(scene, view="4d")
    with pytest.raises(ValueError, match="no layer 'glow'"):
        scene.inspect(layer="glow")
    ins = Recording(scene)
    try:
        with pytest.raises(Exception, match="outside the 640x360 image"):
            ins.pins = [(640, 0)]
    finally:
        ins.close()


def test_a_render_that_fails_shows_its_error_and_keeps_the_last_good_image(scene):
    ins = Recording(scene)
    try:
        assert ins.wait()
        good, generation = ins.image.copy(), ins.generation
        # One edit: a look_at apart from the eye in f64 (the scene's check passes) whose view
        # direction is zero in f32, so the render's camera cannot be built and the render fails.
        (x, y, z), look_at = scene.camera.eye, scene.camera.look_at
        scene.camera.look_at = (x + 1e-46, y, z)
        assert ins.wait()
        with pytest.raises(lumen.SceneError) as raised:
            scene.render()
        assert "is the point it looks at" in str(raised.value)
        assert ins.error == str(raised.value)
        np.testing.assert_array_equal(ins.image, good)
        assert ins.generation == generation
        states = [c["state"] for c, _ in ins.sent if c.get("event") == "state"]
        assert states[-1]["error"] == ins.error
        # A good edit clears the error and renders again.
        scene.camera.look_at = look_at
        assert ins.wait()
        assert ins.error == "" and ins.generation == generation + 1
        np.testing.assert_array_equal(ins.image, good)
    finally:
        ins.close()


def test_renders_run_beside_the_caller_and_a_newer_edit_supersedes_an_unfinished_one(scene):
    scene.width, scene.height = 2400, 1350
    ins = Recording(scene)
    try:
        # The constructor is back while the first render runs on the inspector's own thread.
        assert ins.generation == 0 and ins.image is None
        scene.lights["lamp"].color = (0.2, 0.3, 0.9)
        assert ins.wait(120)
        # The render under way when the edit came was dropped: one image, the edited scene's.
        assert ins.generation == 1
        np.testing.assert_array_equal(ins.image, scene.render())
    finally:
        ins.close()


def test_a_python_edit_renders_every_inspector_again(scene):
    a, b = Recording(scene), scene.inspect()
    try:
        assert a.wait() and b.wait()
        scene.lights["lamp"].position = (0.0, 3.0, 0.0)
        assert a.wait() and b.wait()
        assert a.generation == 2 and b.generation == 2
        np.testing.assert_array_equal(a.image, scene.render())
        np.testing.assert_array_equal(b.image, a.image)
        states = [c["state"] for c, _ in a.sent if c.get("event") == "state"]
        assert states[-1]["generation"] == 2 and list(states[-1]["lights"][1]["position"]) == [0.0, 3.0, 0.0]
    finally:
        a.close()
        b.close()


def test_a_widget_edit_changes_the_python_scene(scene):
    ins = Recording(scene)
    try:
        assert ins.wait()
        lights_before = scene.rebuilds["lights"]
        answer, _ = ins.ask("edit", body={"light": 1, "field": "position", "value": [1.0, 2.0, -1.5]})
        assert answer["ok"], answer
        assert scene.lights[1].position == (1.0, 2.0, -1.5)
        assert ins.wait()
        assert scene.rebuilds["lights"] == lights_before + 1
        assert ins.generation == 2
        np.testing.assert_array_equal(ins.image, scene.render())
        # A bad value is refused with SceneError's message, and changes nothing.
        with pytest.raises(lumen.SceneError) as python_error:
            scene.lights["spot"].cutoff = -5.0
        answer, _ = ins.ask("edit", body={"light": "spot", "field": "cutoff", "value": -5.0})
        assert not answer["ok"] and answer["message"] == str(python_error.value)
        assert ins.error == str(python_error.value)
        answer, _ = ins.ask("edit", body={"material": "red", "field": "diffuse", "value": [1, 0]})
        assert not answer["ok"] and "three numbers" in answer["message"]
        assert scene.lights[1].position == (1.0, 2.0, -1.5)
    finally:
        ins.close()


def test_every_edit_form_of_the_page_is_read_as_lumen_serve_reads_it(scene):
    ins = Recording(scene)
    try:
        assert ins.wait()
        for body in (
            {"light": "spot", "muted": True},
            {"solo": 1},
            {"camera": "fov_y", "value": 30.0},
            {"material": "red", "field": "k_spec", "value": 0.25},
        ):
            answer, _ = ins.ask("edit", body=body)
            assert answer["ok"], (body, answer)
        assert scene.lights["spot"].muted and scene.lights["lamp"].soloed
        assert scene.camera.fov_y == 30.0 and scene.materials["red"].k_spec == 0.25
        answer, _ = ins.ask("edit", body={"solo": None})
        assert answer["ok"] and not scene.lights["lamp"].soloed
        # Refused with lumen serve's words (its 400 answers), and nothing changes.
        for body, message in (
            ({"light": 9, "muted": True}, "there is no light 9 (the scene has 3)"),
            ({"bogus": 1}, 'unknown edit: expected "material", "light", "camera", "solo" or "reset"'),
            ([1, 2], "the edit must be a JSON object"),
        ):
            answer, _ = ins.ask("edit", body=body)
            assert not answer["ok"] and answer["message"] == message, (body, answer)
        answer, _ = ins.ask("edit", body={"reset": True})
        assert answer["ok"] and not scene.lights["spot"].muted
        assert scene.camera.fov_y == 38.0 and scene.materials["red"].k_spec == 0.4
    finally:
        ins.close()

def test_progress_calls_back_with_rows_and_an_exception_stops_the_render(scene):
    calls = []
    img = scene.render(progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (360, 360)
    assert all(t == 360 and 0 <= d <= 360 for d, t in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    np.testing.assert_array_equal(img, scene.render())

    class Stop(Exception):
        pass

    def stop(done, total):
        raise Stop()

    scene.camera.eye = (0.0, 2.0, 9.0)  # so the next render has work to do
    with pytest.raises(Stop):
        scene.render(progress=stop, width=1920, height=1080)
    np.testing.assert_array_equal(scene.render(width=160, height=90), scene.render(width=160, height=90))
    with pytest.raises(TypeError, match="progress is True, False or a callable"):
        scene.render(progress="yes")


def test_ctrl_c_stops_a_render_with_a_progress_bar_within_a_second(scene):
    before = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal (see test_runtime)
    sent = []
    calls = []

    def interrupt():
        time.sleep(0.5)
        sent.append(time.perf_counter())
        _thread.interrupt_main()

    try:
        threading.Thread(target=interrupt).start()
        with pytest.raises(KeyboardInterrupt):
            scene.render(width=1920, height=1080, spp=16, progress=lambda d, t: calls.append(d))
        stopped = time.perf_counter()
    finally:
        signal.signal(signal.SIGINT, before)
    assert sent, "the render ended before the interrupt"
    assert stopped - sent[0] < 1.0
    assert calls and calls[-1] < 1080, "the render was not stopped part way"
    small = scene.render(width=96, height=54)
    np.testing.assert_array_equal(small, lumen.load(SHOWCASE).render(width=96, height=54))


def test_progress_true_draws_tqdms_bar(scene, capsys):
    scene.render(progress=True)
    err = capsys.readouterr().err
    assert "360/360" in err
    scene.render()
    assert capsys.readouterr().err == ""


def rss_mib() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def open_inspectors(scene) -> list:
    """The inspectors of `scene` still alive and not closed, among the objects the collector
    tracks (the scene keeps no list of them: their renders run on its native worker)."""
    return [
        o
        for o in gc.get_objects()
        if isinstance(o, lumen.Inspector) and o.scene is scene and not o._closed
    ]


def test_creating_and_closing_inspectors_does_not_leak(scene):
    def cycle():
        ins = Recording(scene)
        ins.wait()
        ins.ask("probe", x=10, y=10)
        ins.close()

    for _ in range(10):  # warm up: pools, caches, the page's files
        cycle()
    before = rss_mib()
    for _ in range(100):
        cycle()
    assert rss_mib() - before <= 8.0
    assert threading.active_count() < 10


def test_five_inspectors_of_one_scene_at_once_render_alike_and_leak_nothing(scene):
    def five(color):
        shown = [Recording(scene) for _ in range(5)]
        scene.lights["lamp"].color = color
        for ins in shown:
            assert ins.wait()
        expected = scene.render()
        for ins in shown:
            np.testing.assert_array_equal(ins.image, expected)
        for ins in shown:
            ins.close()

    five((0.5, 0.5, 0.5))  # warm up
    gc.collect()
    threads, before, objects = threading.active_count(), rss_mib(), len(gc.get_objects())
    for i in range(20):
        five((0.5, 0.5, 0.1 * (i % 10)))
    assert rss_mib() - before <= 8.0
    # Nothing of the 100 closed inspectors stays reachable (a widget kept alive by a callback
    # or its Layout's registration would leave a hundred objects each).
    gc.collect()
    assert len(gc.get_objects()) - objects < 200
    assert threading.active_count() <= threads
    assert not open_inspectors(scene)
