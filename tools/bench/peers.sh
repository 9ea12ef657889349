#!/usr/bin/env bash
# lumen against POV-Ray 3.7 and Embree (embreex) on the same displaced-sphere scene, in one run.
#   bash tools/bench/peers.sh                     # from the repository root; ~5 min on 2 cores
#   SIZES="10k 1m" REPEATS=5 bash tools/bench/peers.sh
#   VIEWS="bench fill grazing" SIZES="10k 1m" REPEATS=3 bash tools/bench/peers.sh
# VIEWS (default `bench`, the scene's own camera) adds cameras of the same scene: `fill` (the blob
# covers every pixel) and `grazing` (the eye just above the ground, looking nearly along it at the
# blob). Each view is a copy of scene.json with only the camera changed (out/../view_<name>/),
# given to all three peers; its rows are labelled blob_<size>_<view>. With more than the bench
# view, IMAGES=1 (the default then) also checks that the three images agree: POV-Ray's and
# lumen's PNGs of the timed runs against Embree's reference shading (compare_images.py).
# Copies ../shared/peers (never edited) to $WORK, installs povray (apt) and embreex (venv) if
# missing, generates the peers' meshes, converts the scene to lumen RON with their to_ron.py, then
# times POV-Ray (bench_pov.py), Embree (bench_embree.py), the `lumen render` process
# (/usr/bin/time, wall and max RSS) and lumen's phases (lumen-bench --child, same RON).
# POV-Ray's and lumen's processes alternate, one of each at a time, and so do Embree's traces
# and lumen's phases, so that both sides of a pair see the same load on a shared machine; the
# table gives each one's median, and below it the median of the pair-by-pair ratios.
# Output: $WORK/out/peers.jsonl (raw) and $WORK/out/peers.md (the side-by-side table).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
# The harness sits beside the main checkout; a linked worktree finds it through its common git dir.
if [ -z "${PEERS:-}" ]; then
  PEERS=$ROOT/../shared/peers
  if [ ! -d "$PEERS" ]; then
    common=$(git -C "$ROOT" rev-parse --path-format=absolute --git-common-dir 2>/dev/null || true)
    [ -n "$common" ] && PEERS=$(dirname "$common")/../shared/peers
  fi
fi
[ -d "$PEERS" ] || { echo "peers.sh: no harness at $PEERS (set PEERS=)" >&2; exit 2; }
WORK=${WORK:-/tmp/lumen-peers}
SIZES=${SIZES:-"10k 1m"}
REPEATS=${REPEATS:-3}
SETUP=${SETUP:-1}
VIEWS=${VIEWS:-bench}
if [ "$VIEWS" = bench ]; then IMAGES=${IMAGES:-0}; else IMAGES=${IMAGES:-1}; fi

mkdir -p "$WORK"
# Refresh the harness files only; keep out/ (generated meshes) and .venv/ between runs.
find "$PEERS" -maxdepth 1 -type f -exec cp {} "$WORK"/ \;
cd "$WORK"
if [ "$SETUP" = 1 ]; then
  if ! command -v povray >/dev/null || [ ! -x /usr/bin/time ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq povray time >/dev/null
  fi
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/python -c "import embreex, numpy" 2>/dev/null ||
    .venv/bin/pip install -q --disable-pip-version-check embreex numpy
  # Pillow reads POV-Ray's and lumen's PNGs (compare_images.py reads PPM beside Embree's PNG).
  [ "$IMAGES" = 0 ] || .venv/bin/python -c "import PIL" 2>/dev/null ||
    .venv/bin/pip install -q --disable-pip-version-check pillow
fi
PY=.venv/bin/python
mkdir -p out
(cd "$ROOT" && cargo build --release -q -p lumen -p lumen-bench)
LUMEN=$ROOT/target/release/lumen
BENCH=$ROOT/target/release/lumen-bench
R=out/peers.jsonl
: > "$R"
{ echo "date: $(date -u +%FT%TZ)"; echo "nproc: $(nproc)"; lscpu | grep -m1 'Model name';
  echo "povray: $(povray --version 2>&1 | grep -m1 'POV-Ray')"; echo "lumen: $(git -C "$ROOT" rev-parse --short HEAD)"; } > out/peers_sysinfo.txt
cat out/peers_sysinfo.txt

[ -f out/blob_1m.obj ] || $PY gen_mesh.py --out out
# One row from a peer's runs: each number's median (the image size and thread count as given),
# and the run count; the three summaries below import it.
cat > median_row.py <<'PYEOF'
import json, statistics

def median_row(path):
    runs = [json.loads(l) for l in open(path) if l.startswith("{")]
    row = dict(runs[0])
    for k, v in runs[0].items():
        if isinstance(v, (int, float)) and not isinstance(v, bool) and k not in ("width", "height", "threads"):
            row[k] = statistics.median(r[k] for r in runs)
    return row, runs
PYEOF
# A view's scene.json: the harness's own with only the blob scene's camera changed, placed from
# the blob's geometry (its centre, radius and displacement) and checked before any peer runs.
cat > views.py <<'PYEOF'
import copy, json, math, os, sys
import numpy as np
from common import camera_basis

def camera(cfg, view):
    cam = cfg["scenes"]["blob"]["camera"]
    b = cfg["blob"]
    c, R = np.asarray(b["center"], float), b["radius"]
    rmin, rmax = R * (1 - b["displacement"]), R * (1 + b["displacement"])
    W, H = cfg["resolution"]
    if view == "bench":
        return dict(cam)
    if view == "fill":
        # Along the bench eye's direction at twice the outer radius; the field of view such that the
        # corner rays pass the centre at 0.75 of the inner radius: every ray meets the blob.
        u = np.asarray(cam["eye"], float) - c
        eye = c + 2 * rmax * u / np.linalg.norm(u)
        corner = math.asin(0.75 * rmin / (2 * rmax))
        fov_y = 2 * math.degrees(math.atan(math.tan(corner) / math.hypot(1, W / H)))
        return {"eye": [round(x, 4) for x in eye], "look_at": list(b["center"]), "up": cam["up"],
                "fov_y": round(fov_y, 3)}
    if view == "grazing":
        # The eye 0.05 radii above the ground where the bench eye stands, looking at a point halfway
        # up to the blob's centre (about 6 degrees above the ground): the ground is seen at grazing
        # angles out to its edge, the blob from below its equator.
        g = cfg["ground"]["y"]
        eye = [cam["eye"][0], round(g + 0.05 * R, 4), cam["eye"][2]]
        look_at = [c[0], round(g + 0.5 * (c[1] - g), 4), c[2]]
        return {"eye": eye, "look_at": look_at, "up": cam["up"], "fov_y": cam["fov_y"]}
    sys.exit("unknown view %r (bench, fill, grazing)" % view)

def check(cfg, view, cam):
    b = cfg["blob"]
    c, rmin = np.asarray(b["center"], float), b["radius"] * (1 - b["displacement"])
    W, H = cfg["resolution"]
    eye, fwd, r, u = camera_basis(cam, W, H)
    if view == "fill":
        # Every pixel centre's ray passes the centre closer than the inner radius (the corners are
        # the farthest), from an eye outside the blob.
        x, y = 1 - 1 / W, 1 - 1 / H
        for sx in (-1, 1):
            for sy in (-1, 1):
                d = fwd + sx * x * r + sy * y * u
                d /= np.linalg.norm(d)
                miss = np.linalg.norm(np.cross(c - eye, d))
                assert miss < rmin and np.dot(c - eye, d) > 0, (view, cam, miss)
        assert np.linalg.norm(eye - c) > b["radius"] * (1 + b["displacement"]), cam
    if view == "grazing":
        g = cfg["ground"]["y"]
        assert 0 < eye[1] - g < 0.1 * b["radius"] and abs(fwd[1]) < math.sin(math.radians(10)), cam

view, src, out_dir = sys.argv[1:4]
cfg = json.load(open(src))
cam = camera(cfg, view)
check(cfg, view, cam)
cfg = copy.deepcopy(cfg)
cfg["scenes"]["blob"]["camera"] = cam
os.makedirs(out_dir, exist_ok=True)
json.dump(cfg, open(os.path.join(out_dir, "scene.json"), "w"), indent=1)
print("%s: %s" % (view, json.dumps(cam)))
PYEOF
# Each view's directory holds its scene.json and a copy of to_ron.py (which reads the scene.json
# beside it and finds the ground in out/ beside it: a link to ../out).
for v in $VIEWS; do
  [ "$v" = bench ] && continue
  $PY views.py "$v" scene.json "view_$v"
  cp to_ron.py "view_$v/"
  ln -sfn ../out "view_$v/out"
done
: > out/peers_images.jsonl
for s in $SIZES; do
for v in $VIEWS; do
  if [ "$v" = bench ]; then
    label=blob_$s; scene=scene.json; to_ron=to_ron.py
  else
    label=blob_${s}_$v; scene=view_$v/scene.json; to_ron=view_$v/to_ron.py
  fi
  echo "== $label (load average: $(cut -d' ' -f1-3 /proc/loadavg))"
  $PY to_pov.py blob --mesh "out/blob_$s.obj" --scene "$scene" -o "out/$label.pov"
  $PY "$to_ron" blob --mesh "out/blob_$s.obj" -o "out/$label.ron"
  walls=(); rss=(); : > out/pov_runs.jsonl
  for _ in $(seq "$REPEATS"); do
    $PY bench_pov.py "out/$label.pov" --repeats 1 --label "$label" >> out/pov_runs.jsonl
    /usr/bin/time -f "%e %M" -o out/lumen_time.txt "$LUMEN" render "out/$label.ron" -o "out/lumen_$label.png" --quiet
    read -r w m < out/lumen_time.txt; walls+=("$w"); rss+=("$m")
  done
  # One POV-Ray row: each figure's median over the alternating runs.
  $PY - out/pov_runs.jsonl <<'PYEOF' | tee -a "$R"
import json, sys
from median_row import median_row
row, runs = median_row(sys.argv[1])
row["repeats"] = len(runs)
row["wall_s_all"] = [r["wall_s"] for r in runs]
row["trace_s_all"] = [r["trace_s"] for r in runs]
print(json.dumps(row))
PYEOF
  # Embree's trace and lumen's phases alternate too, three warm runs of each at a time (each
  # one's median of its three is one side of a pair).
  : > out/embree_runs.jsonl; : > out/lumen_phases.json
  for _ in $(seq "$REPEATS"); do
    $PY bench_embree.py --mesh "out/blob_$s.obj" --scene "$scene" --threads 2 --repeats 3 --build-repeats 1 >> out/embree_runs.jsonl
    "$BENCH" --child "out/$label.ron" --runs 3 >> out/lumen_phases.json
  done
  $PY - out/embree_runs.jsonl "$label" <<'PYEOF' | tee -a "$R"
import json, sys
from median_row import median_row
row, runs = median_row(sys.argv[1])
row["scene"] = sys.argv[2]
row["repeats"] = len(runs)
row["trace_s_all"] = [r["primary_s"] + r["shadow_s"] for r in runs]
print(json.dumps(row))
PYEOF
  $PY - "$label" "${walls[*]}" "${rss[*]}" out/lumen_phases.json >> "$R" <<'PYEOF'
import json, statistics, sys
from median_row import median_row
label, walls, rss, phases = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4]
p, runs = median_row(phases)
print(json.dumps({"peer": "lumen", "scene": label, "width": p["width"], "height": p["height"],
    "wall_s": statistics.median(map(float, walls)), "wall_s_all": [float(w) for w in walls],
    "render_s_all": [r["render_s"] for r in runs],
    "rss_mb": max(int(m) for m in rss) / 1024, **{k: p[k] for k in p if k not in ("scene", "width", "height")}}))
PYEOF
  tail -1 "$R"
  if [ "$IMAGES" = 1 ]; then
    # Untimed: Embree's reference shading of the same rays, and the last timed run's POV-Ray and
    # lumen PNGs as PPM, each compared with it.
    $PY bench_embree.py --mesh "out/blob_$s.obj" --scene "$scene" --threads 2 --repeats 1 --build-repeats 1 \
      --png "out/embree_$label.png" > out/embree_png.json
    $PY - "$label" "out/pov_${label}_wt2.png" "out/lumen_$label.png" <<'PYEOF'
import sys
from PIL import Image
label = sys.argv[1]
Image.open(sys.argv[2]).convert("RGB").save("out/pov_%s.ppm" % label)
Image.open(sys.argv[3]).convert("RGB").save("out/lumen_%s.ppm" % label)
PYEOF
    for who in pov lumen; do
      $PY compare_images.py "out/${who}_$label.ppm" "out/embree_$label.png" |
        $PY -c 'import json, sys; r = json.loads(sys.stdin.read()); e = json.load(open(sys.argv[3]));
r.update(scene=sys.argv[1], peer=sys.argv[2], pixels=e["primary_rays"], hits=e["hits"], blob_hits=e["blob_hits"]); print(json.dumps(r))' \
          "$label" "$who" out/embree_png.json | tee -a out/peers_images.jsonl
    done
  fi
done
done

$PY - "$R" > out/peers.md <<'PYEOF'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
f = lambda x, n=3: "-" if x is None else "%.*f" % (n, x)
pov = {r["scene"]: r for r in rows if r["peer"] == "povray"}
embree = {r["scene"]: r for r in rows if r["peer"] == "embree"}
print("| peer | scene | build/parse s | render s | whole process s | primary Mrays/s | shadow Mrays/s | peak RSS MB |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    if r["peer"] == "povray":
        print("| POV-Ray 3.7 +WT2 | %s | %s | %s | %s | %s (px/trace) | %s (all rays/trace) | %s |" % (r["scene"],
              f(r["parse_s"] + r["bounding_s"]), f(r["trace_s"]), f(r["wall_s"]), f(r["primary_mrays_s"]),
              f(r["all_rays_mrays_s"]), f(r["rss_mb"], 0)))
    elif r["peer"] == "embree":
        print("| Embree %s 2T (trace only) | %s | %s | %s | - | %s | %s | +%s BVH |" % (r["embree"],
              r["scene"], f(r["bvh_build_s"]), f(r["primary_s"] + r["shadow_s"]),
              f(r["primary_mrays_s"]), f(r["shadow_mrays_s"]), f(r["build_rss_delta_mb"], 0)))
    else:
        rs = r["render_s"]
        print("| lumen (render incl. shading) | %s | %s load + %s build | %s | %s | %s | %s (%d cast, %d skipped) | %s |" % (
              r["scene"], f(r["load_s"]), f(r["build_s"]), f(rs), f(r["wall_s"]), f(r["primary_rays"] / rs / 1e6),
              f(r["shadow_rays"] / rs / 1e6), r["shadow_rays"], r["shadow_rays_skipped"], f(r["rss_mb"], 0)))
# POV-Ray's and lumen's runs alternate: the ratio of each pair saw the same machine load.
print()
for r in rows:
    p = pov.get(r["scene"]) if r["peer"] == "lumen" else None
    if p and len(p["wall_s_all"]) == len(r["wall_s_all"]):
        ratios = sorted(a / b for a, b in zip(p["wall_s_all"], r["wall_s_all"]))
        print("%s, whole process, POV-Ray / lumen run by run: %s; median %.2fx (of the medians: %.2fx)" % (
              r["scene"], ", ".join("%.2f" % x for x in ratios), statistics.median(ratios), p["wall_s"] / r["wall_s"]))
# Embree's and lumen's runs alternate as well: rays per second, lumen's (shading included) over
# Embree's (trace only), each counting the rays it casts.
print()
for r in rows:
    e = embree.get(r["scene"]) if r["peer"] == "lumen" else None
    if e and len(e["trace_s_all"]) == len(r.get("render_s_all", [])):
        lumen_rays = r["primary_rays"] + r["shadow_rays"]
        embree_rays = e["primary_rays"] + e["shadow_rays"]
        ratios = sorted((lumen_rays / a) / (embree_rays / b) for a, b in zip(r["render_s_all"], e["trace_s_all"]))
        print("%s, rays per second, lumen (with shading) / Embree (trace only) run by run: %s; median %.2fx" % (
              r["scene"], ", ".join("%.2f" % x for x in ratios), statistics.median(ratios)))
PYEOF
if [ -s out/peers_images.jsonl ]; then
  # The images of each view: what the rays hit (from Embree's rays) and how far POV-Ray's and
  # lumen's pixels are from Embree's reference shading (linear 8-bit values in [0, 1]).
  $PY - out/peers_images.jsonl >> out/peers.md <<'PYEOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
by = {(r["scene"], r["peer"]): r for r in rows}
print()
print("| scene | pixels on the blob | pixels hit | POV-Ray against Embree: mean abs diff, pixels off by > 2/255, > 0.1 "
      "| lumen against Embree: mean abs diff, pixels off by > 2/255, > 0.1 |")
print("|---|---|---|---|---|")
for scene in dict.fromkeys(r["scene"] for r in rows):
    p, l = by.get((scene, "pov")), by.get((scene, "lumen"))
    cell = lambda r: "-" if r is None else "%.5f, %.3f %%, %.3f %%" % (
        r["mean_abs_diff"], 100 * r["frac_px_diff_gt_2_255"], 100 * r["frac_px_diff_gt_0.1"])
    e = p or l
    print("| %s | %.2f %% | %.2f %% | %s | %s |" % (scene, 100 * e["blob_hits"] / e["pixels"],
          100 * e["hits"] / e["pixels"], cell(p), cell(l)))
PYEOF
fi
cat out/peers.md
