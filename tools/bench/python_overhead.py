#!/usr/bin/env python3
"""What `scene.render()` from Python costs beyond the render phase of `lumen render`.

    cargo build --release -p lumen-bench && pip install ./python
    python tools/bench/python_overhead.py --runs 7 [--width 1920 --height 1080]

Each run is a pair of fresh processes, one after the other, alternating which goes first:

- `lumen-bench --child SCENE --runs 1`: the command line's pipeline (load, world, a 1x1 render
  that builds the geometry, then the full render), whose `render_s` is the render phase of
  `lumen render`: the schedule run that rebuilds the camera and renders the frame;
- a Python process that does the same through `lumen_rt` (load, a 1x1 render, then the timed
  `img = scene.render()` at the full size): the whole call, from Python's side, including the
  size and option sync, the worker thread, the signal checks and the numpy array.

The scene is the showcase with its camera set to the size asked for (a copy written to a
temporary folder, its mesh path made absolute). Prints the pairs, their ratios and the medians
as a Markdown block for docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

PYTHON_CHILD = """
import json, sys, time
import lumen_rt as lumen
scene = lumen.load(sys.argv[1])
scene.render(width=1, height=1)          # the geometry, as lumen-bench's 1x1 warm-up
t0 = time.perf_counter()
img = scene.render()
t1 = time.perf_counter()
assert img.shape == (scene.height, scene.width, 3)
print(json.dumps({"call_s": t1 - t0, "render_step_s": scene.timings["render"] / 1e3}))
"""


def scene_at(folder: Path, width: int, height: int) -> Path:
    text = (ROOT / "scenes" / "showcase.ron").read_text()
    text = text.replace("width: 640", f"width: {width}").replace("height: 360", f"height: {height}")
    text = text.replace('"meshes/blob.obj"', f'"{ROOT / "scenes" / "meshes" / "blob.obj"}"')
    path = folder / f"showcase_{width}x{height}.ron"
    path.write_text(text)
    return path


def cli_render_s(bench: Path, scene: Path) -> float:
    out = subprocess.run([str(bench), "--child", str(scene), "--runs", "1"], capture_output=True, text=True, check=True)
    return float(json.loads(out.stdout.strip().splitlines()[-1])["render_s"])


def python_s(python: str, scene: Path) -> tuple[float, float]:
    out = subprocess.run([python, "-c", PYTHON_CHILD, str(scene)], capture_output=True, text=True, check=True)
    line = json.loads(out.stdout.strip().splitlines()[-1])
    return line["call_s"], line["render_step_s"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--width", type=int, default=1920)
    parser.add_argument("--height", type=int, default=1080)
    parser.add_argument("--python", default=sys.executable, help="an interpreter with lumen_rt installed")
    parser.add_argument("--bench", type=Path, default=ROOT / "target" / "release" / "lumen-bench")
    args = parser.parse_args()
    if not args.bench.exists():
        sys.exit(f"{args.bench}: build it first (cargo build --release -p lumen-bench)")

    with tempfile.TemporaryDirectory() as tmp:
        scene = scene_at(Path(tmp), args.width, args.height)
        cli_render_s(args.bench, scene)  # warm the page cache and the binaries
        python_s(args.python, scene)
        pairs = []
        for run in range(args.runs):
            if run % 2 == 0:
                cli = cli_render_s(args.bench, scene)
                call, step = python_s(args.python, scene)
            else:
                call, step = python_s(args.python, scene)
                cli = cli_render_s(args.bench, scene)
            pairs.append((cli, call, step))
            print(f"run {run + 1}: lumen render phase {cli:.3f} s, scene.render() {call:.3f} s ({call / cli:.3f}x)", file=sys.stderr)

    cli = statistics.median(p[0] for p in pairs)
    call = statistics.median(p[1] for p in pairs)
    step = statistics.median(p[2] for p in pairs)
    ratios = [p[1] / p[0] for p in pairs]
    load = open("/proc/loadavg").read().split()[0] if os.path.exists("/proc/loadavg") else "?"
    print(f"`python tools/bench/python_overhead.py --runs {args.runs} --width {args.width} --height {args.height}` "
          f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load average {load} at the end):\n")
    print("| | render phase of `lumen render` (s) | `scene.render()` (s) | of which the render system (s) | the rest (ms) | ratio |")
    print("|---|---|---|---|---|---|")
    for i, (c, p, s) in enumerate(pairs, 1):
        print(f"| run {i} | {c:.3f} | {p:.3f} | {s:.3f} | {1e3 * (p - s):.1f} | {p / c:.3f} |")
    rest = statistics.median(1e3 * (p[1] - p[2]) for p in pairs)
    print(f"| **median** | **{cli:.3f}** | **{call:.3f}** | {step:.3f} | {rest:.1f} | "
          f"**{statistics.median(ratios):.3f}** (of the medians: {call / cli:.3f}) |")
    overhead = 100 * (statistics.median(ratios) - 1)
    print(f"\nscene.render() takes {overhead:+.1f} % against the render phase of `lumen render` "
          f"(median of the {args.runs} pairwise ratios; target: at most +5 %); what the call adds around "
          f"the render system (sync, worker thread, numpy array) is {rest:.1f} ms, "
          f"{100 * rest / 1e3 / step:.2f} % of it.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
