#!/usr/bin/env python3
"""Shares of a `perf script` call-graph dump by phase of a `lumen render` process, as markdown.

    python3 tools/bench/profile_phases.py NAME=PERF_SCRIPT.txt [NAME2=PERF_SCRIPT2.txt]
    python3 tools/bench/profile_phases.py --detail NAME=PERF_SCRIPT.txt   # what decided each phase
    python3 tools/bench/profile_phases.py --self-test

tools/bench/profile.sh writes the dumps (`perf script -F comm,tid,ip,sym,dso`, call graphs).
A sample belongs to the phase of its nearest frame (leaf first) whose function matches one of
PHASES; a sample whose leaf is in the kernel is "page faults / kernel" whatever called it; the
rest is "other". The phases nest (shading calls the shadow rays, the render loop calls both),
so the nearest match is the innermost phase and the shares add up to 100 %.
"""
import collections
import re
import sys

# (phase, pattern of a frame's function). The nearest matching frame decides, so the order only
# matters within one frame; patterns name the outermost function of each phase's own work.
PHASES = [
    ("shadow rays", r"occluded|leaf_any|any_hit|any_in @|shadow_packet|shadow_lanes"),
    ("camera rays: closest-hit traversal", r"intersect|closest|nearest|camera_hit"),
    ("camera rays: hit completion", r"(^|::)finish @"),
    ("BVH build", r"GeometryBuilder|lumen_geometry::binned|/geometry/src/binned/|(^|::)bvh::gather|"
                  r"(?<!Thread)Builder|collapse|has_face_normal"),
    ("OBJ parse", r"lumen_scene::obj|/scene/src/obj/|Parser::|scan_corner|add_fan|parse_in_chunks"),
    ("shading", r"lumen_shading|light_terms|(^|::)shade|trace_hit|centre_tile|run_pass_tiles|render_rows"),
]
KERNEL = "page faults / kernel"
OTHER = "other"
ORDER = [p for p, _ in PHASES] + [KERNEL, OTHER]
COMPILED = [(p, re.compile(rx)) for p, rx in PHASES]


def plain(func):
    """A function's path without generic arguments, which name other functions (closures)."""
    func, out, depth = func.replace("->", "→"), [], 0
    for ch in func:
        depth += ch == "<"
        if depth == 0:
            out.append(ch)
        depth -= ch == ">" and depth > 0
    return "".join(out)


def samples(lines):
    """Yields each sample's frames, leaf first, as (function, dso, source file) triples."""
    frames, inside = [], False
    for line in lines:
        if not line.strip() or not line[0].isspace():
            if inside:
                yield frames
            frames, inside = [], bool(line.strip())
        elif line.startswith("\t"):
            m = re.match(r"\s*[0-9a-f]+\s+(.*?)(?:\s+\(([/\[].*|inlined|unknown)\))?\s*$", line)
            if m:
                func = plain(re.sub(r"\+0x[0-9a-f]+$", "", m.group(1)))
                frames.append((func, m.group(2) or "", ""))
        elif frames:
            # `perf script -F srcline` puts the frame's source line under it.
            func, dso, _ = frames[-1]
            frames[-1] = (func, dso, line.strip().removesuffix("(inlined)").strip())
    if inside:
        yield frames


def phase(frames):
    """The phase one sample is counted in, and the frame that decided it."""
    if not frames:
        return OTHER, "(no frames)"
    if "kernel" in frames[0][1] or frames[0][0].startswith("[k]"):
        return KERNEL, frames[0][0]
    for func, _, src in frames:
        # An inlined frame's name has no module path; its source file says which crate it is.
        text = "%s @ %s" % (func, src)
        for name, rx in COMPILED:
            if rx.search(text):
                return name, text
    return OTHER, "%s @ %s" % (frames[0][0], frames[0][2])


def shares(lines, deciders=None):
    """Sample count of each phase, and the total; `deciders` counts (phase, function) pairs."""
    counts = dict.fromkeys(ORDER, 0)
    for frames in samples(lines):
        name, func = phase(frames)
        counts[name] += 1
        if deciders is not None:
            deciders[name, func] += 1
    return counts, sum(counts.values())


def detail(path, top=8):
    """Each phase's most frequent deciding functions, for checking the patterns."""
    deciders = collections.Counter()
    _, total = shares(open(path), deciders)
    for p in ORDER:
        rows = sorted(((n, f) for (q, f), n in deciders.items() if q == p), reverse=True)[:top]
        print("%s:" % p)
        for n, f in rows:
            print("  %5.1f %%  %s" % (100.0 * n / total, f[:160]))


def table(named):
    """The markdown table: a column per dump."""
    cols = [(name, *shares(open(path))) for name, path in named]
    out = ["| phase | " + " | ".join(name for name, _, _ in cols) + " |",
           "|---|" + "---|" * len(cols)]
    for p in ORDER:
        out.append("| %s | %s |" % (p, " | ".join(
            "%.1f %%" % (100.0 * c[p] / t if t else 0.0) for _, c, t in cols)))
    out.append("| samples | %s |" % " | ".join(str(t) for _, _, t in cols))
    return "\n".join(out)


SELF_TEST = """lumen 10
\t    1000 clear_page_erms ([kernel.kallsyms])
\t    2000 lumen_scene::obj::parse_in_chunks (/bin/lumen)

lumen 11
\t    3000 lumen_geometry::kernel::walk::leaf_any (/bin/lumen)
\t    3100 lumen_geometry::kernel::geometry::Geometry::occluded_hinted (/bin/lumen)
\t    3200 lumen_render::kernel::tile::centre_tile (/bin/lumen)

lumen 11
\t    4000 lumen_geometry::kernel::walk::closest_walk (/bin/lumen)
\t    4100 lumen_render::kernel::tile::centre_tile (/bin/lumen)

lumen 11
\t    5000 lumen_render::kernel::tile::centre_tile (/bin/lumen)

lumen 10
\t    6000 __libc_start_main (/lib/libc.so.6)

lumen 12
\t    7000 memchr::memchr_raw (/bin/lumen)
  memchr.rs:10
\t    7100 {closure#0}
  /src/crates/scene/src/obj/merge.rs:31 (inlined)
\t    7200 <rayon_core::job::StackJob<L,F,R> as rayon_core::job::Job>::execute (/bin/lumen)
  job.rs:5
"""


def self_test():
    """The classifier on six hand-written samples, their phases decided by hand."""
    counts, total = shares(SELF_TEST.splitlines(True))
    want = {KERNEL: 1, "shadow rays": 1, "camera rays: closest-hit traversal": 1, "shading": 1, OTHER: 1,
            "OBJ parse": 1}
    assert total == 6, total
    assert {k: v for k, v in counts.items() if v} == want, counts
    print("self-test passed")


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    if sys.argv[1:2] == ["--detail"]:
        for arg in sys.argv[2:]:
            print("== " + arg)
            detail(arg.split("=", 1)[-1])
        return None
    if not sys.argv[1:]:
        sys.exit(__doc__)
    print(table([arg.split("=", 1) for arg in sys.argv[1:]]))


if __name__ == "__main__":
    main()
