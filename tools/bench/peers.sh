#!/usr/bin/env bash
# lumen against POV-Ray 3.7 and Embree (embreex) on the same displaced-sphere scene, in one run.
#   bash tools/bench/peers.sh                     # from the repository root; ~5 min on 2 cores
#   SIZES="10k 1m" REPEATS=5 bash tools/bench/peers.sh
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
PEERS=${PEERS:-$ROOT/../shared/peers}
WORK=${WORK:-/tmp/lumen-peers}
SIZES=${SIZES:-"10k 1m"}
REPEATS=${REPEATS:-3}
SETUP=${SETUP:-1}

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
for s in $SIZES; do
  echo "== blob_$s (load average: $(cut -d' ' -f1-3 /proc/loadavg))"
  $PY to_pov.py blob --mesh out/blob_$s.obj -o out/blob_$s.pov
  $PY to_ron.py blob --mesh out/blob_$s.obj -o out/blob_$s.ron
  walls=(); rss=(); : > out/pov_runs.jsonl
  for i in $(seq "$REPEATS"); do
    $PY bench_pov.py out/blob_$s.pov --repeats 1 --label blob_$s >> out/pov_runs.jsonl
    /usr/bin/time -f "%e %M" -o out/lumen_time.txt "$LUMEN" render out/blob_$s.ron -o out/lumen_blob_$s.png --quiet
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
  for i in $(seq "$REPEATS"); do
    $PY bench_embree.py --mesh out/blob_$s.obj --threads 2 --repeats 3 --build-repeats 1 >> out/embree_runs.jsonl
    "$BENCH" --child out/blob_$s.ron --runs 3 >> out/lumen_phases.json
  done
  $PY - out/embree_runs.jsonl <<'PYEOF' | tee -a "$R"
import json, sys
from median_row import median_row
row, runs = median_row(sys.argv[1])
row["repeats"] = len(runs)
row["trace_s_all"] = [r["primary_s"] + r["shadow_s"] for r in runs]
print(json.dumps(row))
PYEOF
  $PY - "$s" "${walls[*]}" "${rss[*]}" out/lumen_phases.json >> "$R" <<'PYEOF'
import json, statistics, sys
from median_row import median_row
s, walls, rss, phases = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4]
p, runs = median_row(phases)
print(json.dumps({"peer": "lumen", "scene": "blob_" + s, "width": p["width"], "height": p["height"],
    "wall_s": statistics.median(map(float, walls)), "wall_s_all": [float(w) for w in walls],
    "render_s_all": [r["render_s"] for r in runs],
    "rss_mb": max(int(m) for m in rss) / 1024, **{k: p[k] for k in p if k not in ("scene", "width", "height")}}))
PYEOF
  tail -1 "$R"
done

$PY - "$R" > out/peers.md <<'PYEOF'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
f = lambda x, n=3: "-" if x is None else "%.*f" % (n, x)
pov = {r["scene"]: r for r in rows if r["peer"] == "povray"}
embree = {r["mesh"].replace(".obj", ""): r for r in rows if r["peer"] == "embree"}
print("| peer | scene | build/parse s | render s | whole process s | primary Mrays/s | shadow Mrays/s | peak RSS MB |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    if r["peer"] == "povray":
        print("| POV-Ray 3.7 +WT2 | %s | %s | %s | %s | %s (px/trace) | %s (all rays/trace) | %s |" % (r["scene"],
              f(r["parse_s"] + r["bounding_s"]), f(r["trace_s"]), f(r["wall_s"]), f(r["primary_mrays_s"]),
              f(r["all_rays_mrays_s"]), f(r["rss_mb"], 0)))
    elif r["peer"] == "embree":
        print("| Embree %s 2T (trace only) | %s | %s | %s | - | %s | %s | +%s BVH |" % (r["embree"],
              r["mesh"].replace(".obj", ""), f(r["bvh_build_s"]), f(r["primary_s"] + r["shadow_s"]),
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
cat out/peers.md
