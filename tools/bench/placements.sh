#!/usr/bin/env bash
# The closed cube of scenes/hard/closed_mesh_rotated.ron under N random placements (rotation,
# translation, scale) and light directions, rendered by an older lumen ($OLD), by this
# checkout's release build and by its f64 reference: one exr-diff line per placement
# ("identical", "closer" or "FARTHER" to the reference), then the counts and the medians.
#   OLD=/tmp/base/target/release/lumen N=40 bash tools/bench/placements.sh
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OLD=${OLD:?set OLD to the older lumen binary}
N=${N:-40}
WORK=${WORK:-/tmp/lumen-placements}
mkdir -p "$WORK"
(cd "$ROOT" && cargo build --release --quiet -p lumen -p lumen-bench --bin lumen --bin exr-diff)
new="$ROOT/target/release/lumen"
diff="$ROOT/target/release/exr-diff"
cp "$ROOT/scenes/hard/cube.obj" "$WORK/"
python3 - "$N" "$WORK" <<'PY'
import random, sys
random.seed(7)
n, work = int(sys.argv[1]), sys.argv[2]
for k in range(n):
    r = [round(random.uniform(0, 90), 1) for _ in range(3)]
    t = [round(random.uniform(-0.5, 0.5), 3) for _ in range(3)]
    s = round(random.uniform(0.8, 1.5), 2)
    d = [round(random.uniform(-1, 1), 2) for _ in range(2)] + [-1.0]
    open(f"{work}/p{k}.ron", "w").write(f"""Scene(
    camera: (eye: (0.5, 1.0, 6.0), look_at: (0.5, -0.25, 0.0), fov_y: 45.0, width: 64, height: 48),
    ambient: (0.1, 0.1, 0.1),
    materials: {{ "m": (ambient: (1.0, 1.0, 1.0), diffuse: (0.8, 0.8, 0.8), specular: (0.3, 0.3, 0.3), k_spec: 0.2) }},
    lights: [ Directional(direction: ({d[0]}, {d[1]}, {d[2]}), color: (1.0, 1.0, 1.0)) ],
    objects: [ Mesh(path: "cube.obj", material: "m", transform: (translate: ({t[0]}, {t[1]}, {t[2]}), rotate: ({r[0]}, {r[1]}, {r[2]}), scale: {s})) ],
)
""")
PY
for k in $(seq 0 $((N - 1))); do
  s="$WORK/p$k.ron"
  "$OLD" render "$s" -o "$WORK/old$k.exr" -q
  "$new" render "$s" -o "$WORK/new$k.exr" -q
  "$new" render "$s" -o "$WORK/ref$k.exr" -q --precision f64
  echo "p$k $("$diff" "$WORK/old$k.exr" "$WORK/new$k.exr" "$WORK/ref$k.exr")"
done | tee "$WORK/lines.txt"
python3 - "$WORK/lines.txt" <<'PY'
import re, statistics, sys
lines = open(sys.argv[1]).read().splitlines()
kinds = [l.split()[1] for l in lines]
pairs = [tuple(map(float, m.groups())) for l in lines
         if (m := re.search(r"rms to ref ([\d.e+-]+) -> ([\d.e+-]+)", l))]
print({k: kinds.count(k) for k in sorted(set(kinds))})
if pairs:
    print("median RMS to the reference: %.3e -> %.3e" % (statistics.median(a for a, _ in pairs),
                                                         statistics.median(b for _, b in pairs)))
PY
