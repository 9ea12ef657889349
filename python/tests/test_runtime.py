"""The runtime promises: the GIL is released during a render, two threads render two scenes at
once, Ctrl-C stops a long render within a second (in a script, by a real SIGINT, and in a
Jupyter kernel) and the scene stays usable, a forked child renders, and reloading a scene 100
times does not grow the process."""

from __future__ import annotations

import _thread
import base64
import gc
import json
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import lumen_rt as lumen
from conftest import ROOT, SCENES, SHOWCASE, run_lumen, same_bits

# A render that takes many seconds on this machine's two cores (1920x1080, 16 rays a pixel).
LONG = dict(width=1920, height=1080, spp=16)
# How long after its start a long render is interrupted, and how soon it must stop.
INTERRUPT_AFTER = 0.5
WITHIN = 1.0


def small(scene) -> np.ndarray:
    return scene.render(width=96, height=54)


def python_handles_sigint() -> None:
    """Python's own SIGINT handler, as in a script run from a terminal.

    A shell without job control starts background commands with SIGINT ignored, and an ignored
    signal stays ignored across exec: a CI runner started that way would give this process and
    its children no KeyboardInterrupt at all (`interrupt_main` does nothing then), whatever
    lumen does.
    """
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def sigint_handled():
    before = signal.getsignal(signal.SIGINT)
    python_handles_sigint()
    yield
    signal.signal(signal.SIGINT, before)


def test_the_gil_is_released_while_rendering():
    scene = lumen.load(SHOWCASE)
    stamps: list[float] = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    counter = threading.Thread(target=count)
    counter.start()
    try:
        t0 = time.perf_counter()
        scene.render(width=1280, height=720, spp=4)
        t1 = time.perf_counter()
    finally:
        stop.set()
        counter.join()
    assert t1 - t0 > 0.5, "the render was too short to tell"
    # Had the render held the GIL, the counting thread could not have run inside it at all.
    inside = [s for s in stamps if t0 + 0.1 < s < t1 - 0.1]
    print(f"counting thread: {len(inside)} steps during a {t1 - t0:.2f} s render")
    assert len(inside) > 1000


def test_two_scenes_from_two_threads_give_the_images_they_give_one_after_the_other():
    a, b = lumen.load(SHOWCASE), lumen.load(SCENES / "spheres.rhai", count=12)
    expected = {"a": a.render(width=480, height=270), "b": b.render(width=480, height=270)}
    got: dict[str, list[np.ndarray]] = {"a": [], "b": []}
    start = threading.Barrier(2)

    def work(name, scene):
        start.wait()
        for _ in range(3):
            got[name].append(scene.render(width=480, height=270))

    threads = [threading.Thread(target=work, args=("a", a)), threading.Thread(target=work, args=("b", b))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for name in "ab":
        assert len(got[name]) == 3
        assert all(same_bits(img, expected[name]) for img in got[name])


def test_one_scene_from_two_threads_renders_one_call_at_a_time():
    scene = lumen.load(SHOWCASE)
    expected = small(scene)
    out: list[np.ndarray] = []
    threads = [threading.Thread(target=lambda: out.append(small(scene))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(out) == 4 and all(same_bits(img, expected) for img in out)


def test_keyboard_interrupt_stops_a_long_render_within_a_second_and_the_scene_stays_usable(sigint_handled):
    scene = lumen.load(SHOWCASE)
    before = small(scene)
    sent: list[float] = []

    def interrupt():
        time.sleep(INTERRUPT_AFTER)
        sent.append(time.perf_counter())
        _thread.interrupt_main()

    threading.Thread(target=interrupt).start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        scene.render(**LONG)
    stopped = time.perf_counter()
    assert sent, f"the render ended after {stopped - start:.2f} s, before the interrupt"
    print(f"stopped {stopped - sent[0]:.3f} s after the interrupt")
    assert stopped - sent[0] < WITHIN
    assert same_bits(small(scene), before)
    assert same_bits(scene.render(), lumen.load(SHOWCASE).render())


CHILD = """
import sys, time
import lumen_rt as lumen
scene = lumen.load(sys.argv[1])
before = scene.render(width=96, height=54)
print("ready", flush=True)
try:
    scene.render(width=1920, height=1080, spp=16)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
after = scene.render(width=96, height=54)
print("same" if (after.view("u4") == before.view("u4")).all() else "different", flush=True)
"""


def test_sigint_stops_a_render_in_a_script(python):
    # SIGINT's default action in the child, so that its Python installs its handler.
    child = subprocess.Popen(
        [python, "-c", CHILD, str(SHOWCASE)],
        stdout=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(INTERRUPT_AFTER + 0.5)
        sent = time.perf_counter()
        child.send_signal(signal.SIGINT)
        line = child.stdout.readline().strip()
        stopped = time.perf_counter()
        assert line == "interrupted"
        print(f"the script stopped rendering {stopped - sent:.3f} s after SIGINT")
        assert stopped - sent < WITHIN
        assert child.stdout.readline().strip() == "same"
        assert child.wait(timeout=60) == 0
    finally:
        child.kill()


def _render_in_child(queue, scene):
    # In the child: the parent's scene, and a new one.
    queue.put((small(scene).tobytes(), small(lumen.load(SHOWCASE)).tobytes()))


def test_a_child_forked_after_a_render_renders():
    scene = lumen.load(SHOWCASE)
    expected = small(scene).tobytes()
    scene.render(threads=2)
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_render_in_child, args=(queue, scene))
    child.start()
    try:
        inherited, fresh = queue.get(timeout=120)
        child.join(timeout=60)
        assert child.exitcode == 0
    finally:
        if child.is_alive():
            child.kill()
    assert inherited == expected and fresh == expected
    # And the parent still renders after the fork.
    assert small(scene).tobytes() == expected


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_loading_and_dropping_a_scene_100_times_does_not_grow_the_process():
    def cycle():
        scene = lumen.load(SHOWCASE)
        scene.materials["red"].diffuse = (0.2, 0.3, 0.4)
        img = scene.render(width=160, height=90)
        scene.render_aovs(["diffuse"], width=160, height=90)
        del scene, img

    for _ in range(10):
        cycle()
    gc.collect()
    base = rss_bytes()
    for _ in range(100):
        cycle()
    gc.collect()
    grown = rss_bytes() - base
    print(f"RSS {base / 2**20:.1f} MiB after 10 warm-up cycles, {grown / 2**20:+.1f} MiB after 100 more")
    # A leaked world would hold its BVH (the 6000-triangle blob) and images: 100 of them, more
    # than 8 MiB (the image and one AOV alone are 2 x 160 x 90 x 12 bytes, 34 MiB for 100).
    assert grown < 8 * 2**20


JUPYTER_SETUP = f"""
import time
import lumen_rt as lumen
scene = lumen.load({str(SHOWCASE)!r})
before = scene.render(width=96, height=54)
"""


def _reply(kc, msg_id, timeout):
    while True:
        msg = kc.get_shell_msg(timeout=timeout)
        if msg["parent_header"].get("msg_id") == msg_id:
            return msg["content"]


def _iopub_until_idle(kc, msg_id, timeout=60):
    out = []
    while True:
        msg = kc.get_iopub_msg(timeout=timeout)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        out.append(msg)
        if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            return out


def test_jupyter_kernel_interrupt_stops_a_render_and_shows_the_scene(tmp_path):
    if os.environ.get("CI") != "true":
        pytest.importorskip("ipykernel")
    from jupyter_client import KernelManager
    from jupyter_client.kernelspec import KernelSpecManager

    # A kernel spec of this very interpreter (a machine's own "python3" spec may name another).
    spec = tmp_path / "kernels" / "lumen-test"
    spec.mkdir(parents=True)
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": "lumen test", "language": "python"}))
    specs = KernelSpecManager(kernel_dirs=[str(spec.parent)])
    km = KernelManager(kernel_name="lumen-test", kernel_spec_manager=specs)
    km.start_kernel(cwd=str(ROOT))
    kc = km.client()
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=120)
        assert _reply(kc, kc.execute(JUPYTER_SETUP), 120)["status"] == "ok"
        # The scene as the notebook shows it: its PNG, the one `lumen render` writes.
        shown = kc.execute("scene")
        results = [m for m in _iopub_until_idle(kc, shown) if m["msg_type"] == "execute_result"]
        png = tmp_path / "showcase.png"
        run_lumen("render", SHOWCASE, "-o", png, "--quiet")
        assert base64.b64decode(results[0]["content"]["data"]["image/png"]) == png.read_bytes()

        # stop_on_error=False: ipykernel aborts requests that arrive just after a failed cell
        # (the interrupt is one), which would race with the check below.
        long = kc.execute(
            f"scene.render(width={LONG['width']}, height={LONG['height']}, spp={LONG['spp']})",
            stop_on_error=False,
        )
        time.sleep(INTERRUPT_AFTER + 1.0)
        sent = time.perf_counter()
        km.interrupt_kernel()
        reply = _reply(kc, long, 60)
        stopped = time.perf_counter()
        assert reply["status"] == "error" and reply["ename"] == "KeyboardInterrupt", reply
        print(f"the kernel's render stopped {stopped - sent:.3f} s after the interrupt")
        assert stopped - sent < WITHIN
        check = kc.execute(
            "after = scene.render(width=96, height=54)\n"
            "assert (after.view('u4') == before.view('u4')).all()"
        )
        assert _reply(kc, check, 120)["status"] == "ok"
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


PEAK_CHILD = """
import sys
import lumen_rt as lumen

def peak_kib():
    # VmHWM: this process's own peak (ru_maxrss would carry the parent's across exec).
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1])

scene = lumen.Scene.from_dict({
    "camera": {"eye": (0, 0, 5), "look_at": (0, 0, 0), "fov_y": 40, "width": 8, "height": 8},
    "materials": {"m": {"ambient": (1, 1, 1)}},
    "ambient": (0.5, 0.5, 0.5),
    "objects": [{"Sphere": {"center": (0, 0, 0), "radius": 1, "material": "m"}}],
})
scene.render()
side = int(sys.argv[1])
before = peak_kib()
img = scene.render(width=side, height=side)
after = peak_kib()
base = img
while isinstance(base.base, type(img)):
    base = base.base
print(after - before, img.nbytes // 1024, type(base.base).__name__, img.flags["OWNDATA"], img.flags["C_CONTIGUOUS"])
"""


def test_the_image_reaches_numpy_without_a_second_copy(python):
    # The frame is 3000 x 3000 x 12 bytes, about 103 MiB: had it been copied into the array,
    # the process's peak would have grown by twice that.
    out = subprocess.run([python, "-c", PEAK_CHILD, "3000"], capture_output=True, text=True, check=True)
    grown_kib, frame_kib, owner, owndata, contiguous = out.stdout.split()
    print(f"peak grew by {int(grown_kib) / 1024:.0f} MiB for a {int(frame_kib) / 1024:.0f} MiB image")
    assert int(frame_kib) == 3000 * 3000 * 12 // 1024
    # At least the frame (the measure works), less than two frames (no copy).
    assert 0.9 * int(frame_kib) < int(grown_kib) < 1.5 * int(frame_kib)
    # The array's memory belongs to the Rust buffer it was given (rust-numpy's container).
    assert owner == "PySliceContainer" and owndata == "False" and contiguous == "True"
