#!/usr/bin/env bash
# The Linux wheel of lumen-rt that installs without Rust (issue #33): builds it with maturin and
# zig for glibc 2.28 (manylinux_2_28: RHEL 8 and its clones), checks its tags with auditwheel,
# then installs it into a fresh venv whose PATH has no cargo or rustc, with pip refusing to build
# anything from source, and runs python/examples/light_sweep.py there.
#
#   tools/wheel.sh [--dev] [--out DIR]      # default: the release profile, into target/wheel
#
# The build is `maturin build --release --zig --compatibility manylinux_2_28` (docs/python.md,
# "Installing"); CI passes --dev, the same build and zig link in the dev profile, which costs
# less (docs/ci.md). With LUMEN_BIN set, the wheel's render of scenes/showcase.ron must also
# equal that binary's EXR byte for byte.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

profile=(--release)
out=target/wheel
while [ $# -gt 0 ]; do
    case $1 in
        --dev) profile=(--profile dev) ;;
        --out) out=$2; shift ;;
        *) echo "usage: tools/wheel.sh [--dev] [--out DIR]" >&2; exit 2 ;;
    esac
    shift
done
fail() { echo "wheel: $*" >&2; exit 1; }

# The build tools, pinned to versions that work together (docs/python.md, "Installing"), in a
# venv of their own (LUMEN_WHEEL_TOOLS: another venv with these pins; zig's path is part of
# cargo's fingerprint, so a different venv builds everything again).
tools=${LUMEN_WHEEL_TOOLS:-target/wheel-tools}
pins=(maturin==1.16.0 ziglang==0.17.1 auditwheel==6.8.2)
if [ "$("$tools/bin/python" -m pip freeze 2>/dev/null | grep -cxF "${pins[@]/#/-e}")" != ${#pins[@]} ]; then
    rm -rf "$tools" && python3 -m venv "$tools" && "$tools/bin/pip" install -q "${pins[@]}"
fi

# Build: one abi3 wheel, linked by zig against glibc 2.28's symbols.
rm -rf "$out" && mkdir -p "$out"
out=$(cd "$out" && pwd)
tools=$(cd "$tools" && pwd)
(cd python && PATH="$tools/bin:$PATH" maturin build --quiet "${profile[@]}" --zig \
    --compatibility manylinux_2_28 --out "$out")
wheels=("$out"/lumen_rt-*.whl)
if [ ${#wheels[@]} -ne 1 ] || [ ! -f "${wheels[0]}" ]; then fail "expected one wheel in $out: ${wheels[*]}"; fi
wheel=${wheels[0]}
echo "wheel: $(basename "$wheel") ($(du -k "$wheel" | cut -f1) KiB)"

# auditwheel reads the wheel's ELF: the newest glibc symbol it needs names the tag.
audit=$("$tools/bin/auditwheel" show "$wheel")
echo "$audit"
"$tools/bin/python" - "$wheel" "$audit" <<'PY'
import re, sys, zipfile
wheel, audit = sys.argv[1], " ".join(sys.argv[2].split())
tag = re.search(r'consistent with the following platform tag: "manylinux_(\d+)_(\d+)_x86_64"', audit)
assert tag, "auditwheel names no manylinux tag"
assert (int(tag[1]), int(tag[2])) <= (2, 28), f"manylinux_{tag[1]}_{tag[2]} is newer than 2_28"
glibc = [tuple(map(int, v.split("."))) for v in re.findall(r"GLIBC_(\d+\.\d+(?:\.\d+)?)", audit)]
assert glibc and max(glibc) <= (2, 28), f"needs GLIBC_{'.'.join(map(str, max(glibc)))}"
with zipfile.ZipFile(wheel) as z:
    meta = z.read(next(n for n in z.namelist() if n.endswith(".dist-info/WHEEL"))).decode()
    natives = [n for n in z.namelist() if n.endswith(".so")]
tags = re.findall(r"^Tag: (\S+)$", meta, flags=re.M)
assert tags == ["cp39-abi3-manylinux_2_28_x86_64"], f"WHEEL tags {tags}"
assert natives == ["lumen_rt/_lumen.abi3.so"], f"native files {natives}"
print(f"wheel: tag {tags[0]}, glibc symbols up to {'.'.join(map(str, max(glibc)))}")
PY

# A PATH without any directory that holds cargo or rustc (rustup's proxies, a toolchain's bin).
nors=""
IFS=: read -ra dirs <<<"$PATH"
for d in "${dirs[@]}"; do
    [ -n "$d" ] && [ ! -e "$d/cargo" ] && [ ! -e "$d/rustc" ] && nors="${nors:+$nors:}$d"
done
for tool in cargo rustc maturin; do
    if PATH=$nors command -v "$tool" >/dev/null; then fail "$tool is still on the stripped PATH"; fi
done

# A fresh venv and a scratch folder outside the checkout, so nothing imports python/lumen_rt.
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
python3 -m venv "$scratch/venv"
py=$scratch/venv/bin/python
PATH=$nors "$py" -m pip install -q --only-binary :all: "$wheel"
cp python/examples/light_sweep.py "$scratch/"
(cd "$scratch" && PATH=$nors "$py" light_sweep.py -o sweep.png --frames 6 --columns 3 --size 160x90)
(cd "$scratch" && PATH=$nors "$py" - "$scratch/venv" <<'PY'
import struct, sys, zlib
from pathlib import Path
import lumen_rt
assert Path(lumen_rt.__file__).resolve().is_relative_to(Path(sys.argv[1]).resolve()), lumen_rt.__file__
data = Path("sweep.png").read_bytes()
assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
width, height = struct.unpack(">II", data[16:24])
# 3 columns of 160 and 2 rows of 90, with the sheet's 4-pixel gaps.
assert (width, height) == (3 * 160 + 2 * 4, 2 * 90 + 4), (width, height)
# Not a black sheet: the scanlines (filter byte + RGB8) carry lit pixels.
idat, pos = b"", 8
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos : pos + 8])
    idat += data[pos + 8 : pos + 8 + n] if kind == b"IDAT" else b""
    pos += 12 + n
raw = zlib.decompress(idat)
assert len(raw) == height * (1 + 3 * width) and max(raw) > 100, "the sheet is dark"
print(f"wheel: light_sweep.py ran without Rust on PATH: sweep.png {width}x{height}, from {lumen_rt.__file__}")
PY
)

# The same image as the command line's, when a lumen binary is at hand.
if [ -n "${LUMEN_BIN:-}" ]; then
    "$LUMEN_BIN" render scenes/showcase.ron -o "$scratch/cli.exr" --quiet
    PATH=$nors "$py" -c 'import sys, lumen_rt as l; l.write_image(sys.argv[2], l.load(sys.argv[1]).render())' \
        "$root/scenes/showcase.ron" "$scratch/wheel.exr"
    cmp "$scratch/cli.exr" "$scratch/wheel.exr" || fail "the wheel's showcase EXR differs from $LUMEN_BIN's"
    echo "wheel: scenes/showcase.ron renders to the same EXR bytes as $LUMEN_BIN"
fi
