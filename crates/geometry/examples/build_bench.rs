//! Binary BVH build: the binned-SAH builder (`src/binned/`) against obvhs' `fast_build` PLOC.
//!
//! `cargo run --release -p lumen-geometry --example build_bench -- [1m|4m|TRIANGLES] [RUNS] [binned]`
//!
//! Builds over the boxes of a displaced cube sphere (the idea of lumen's `gen-mesh` blob:
//! 12 n² triangles, six seeded sine waves displacing the unit sphere radially), 1M triangles by
//! default. Prints the median (and min/max) of RUNS (default 5) build times of each builder,
//! their SAH costs, node counts, leaf-size histograms, depth and peak memory (peak resident
//! set above the resident set before the build, from /proc/self/status after resetting the
//! peak through /proc/self/clear_refs; Linux only, else 0). `binned` times only our builder
//! (for profiling) and prints a hash of its tree, then the same for lumen's settings (leaves of
//! one block of four, the gapped tree `build_bvh2_with` gives), and lumen's own build straight
//! into 8-wide nodes (`build_wide`) with the same settings.

/// The builder under test, compiled into the example (it is crate-private in the library).
#[path = "../src/binned/mod.rs"]
mod binned;

use std::time::{Duration, Instant};

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::BvhBuildParams;

/// A node of the direct 8-wide build as the bench keeps it: its children's indices and each
/// leaf slot's primitive count.
struct Children;

impl binned::Writer for Children {
    type Node = ([u32; binned::WIDE], [u8; binned::WIDE]);
    const EMPTY: Self::Node = ([0; binned::WIDE], [0; binned::WIDE]);

    fn mixed(&self) -> bool {
        false
    }

    fn rank(&self, _: u32) -> usize {
        0
    }

    fn node(&self, kids: &[binned::Kid]) -> Self::Node {
        let mut node = Self::EMPTY;
        for (slot, kid) in kids.iter().enumerate() {
            node.0[slot] = match kid.of {
                binned::KidOf::Node(i) => i,
                binned::KidOf::Leaf { block, counts } => {
                    node.1[slot] = counts.iter().sum::<u32>() as u8;
                    block
                }
            };
        }
        node
    }

    fn shift(&self, node: &mut Self::Node, nodes: u32, _: u32) {
        // The bench does not read the indices: shifted alike, they cost what lumen's cost.
        for c in node.0.iter_mut() {
            *c += nodes;
        }
    }
}

/// Leaf size limit given to both builders (lumen's default quality passes fast_build's 8).
const MAX_LEAF: u32 = 8;

use lumen_testkit_base::SplitMix;

/// Triangle boxes of a cube sphere with `n × n` cells per face, displaced radially by six
/// seeded sine waves of relative amplitude 0.15.
fn blob_boxes(n: u32, seed: u64) -> Vec<Aabb> {
    let mut rng = SplitMix(seed);
    let waves: Vec<(Vec3, f32)> = (0..6)
        .map(|_| {
            let dir = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            let k = dir.normalize_or(Vec3::X) * (2.0 + 3.0 * rng.next_f32());
            (k, std::f32::consts::TAU * rng.next_f32())
        })
        .collect();
    let displace = |p: Vec3| {
        let s: f32 = waves.iter().map(|(k, ph)| (k.dot(p) + ph).sin()).sum();
        p * (1.0 + 0.15 * s / waves.len() as f32)
    };
    let axes = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ];
    let side = n as usize + 1;
    let mut boxes = Vec::with_capacity(12 * (n * n) as usize);
    for (normal, a, b) in axes {
        // This face's grid of displaced vertices, then two triangles per cell.
        let grid: Vec<Vec3A> = (0..side * side)
            .map(|k| {
                let (i, j) = ((k / side) as f32, (k % side) as f32);
                let c = normal + a * (2.0 * i / n as f32 - 1.0) + b * (2.0 * j / n as f32 - 1.0);
                displace(c.normalize()).into()
            })
            .collect();
        for i in 0..side - 1 {
            for j in 0..side - 1 {
                let q = [
                    grid[i * side + j],
                    grid[(i + 1) * side + j],
                    grid[(i + 1) * side + j + 1],
                    grid[i * side + j + 1],
                ];
                boxes.push(Aabb::from_points(&[q[0], q[1], q[2]]));
                boxes.push(Aabb::from_points(&[q[0], q[2], q[3]]));
            }
        }
    }
    boxes
}

/// A hash of every node's box bits, count and index, and of the primitive order.
fn tree_hash(bvh: &Bvh2) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    bvh.primitive_indices.hash(&mut h);
    for n in &bvh.nodes {
        n.aabb.min.to_array().map(f32::to_bits).hash(&mut h);
        n.aabb.max.to_array().map(f32::to_bits).hash(&mut h);
        (n.prim_count, n.first_index).hash(&mut h);
    }
    h.finish()
}

/// A field of /proc/self/status in bytes (0 when unavailable).
fn status_bytes(field: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix(field))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

/// Runs `build` once and returns its result and its peak resident memory above the start.
fn peak_memory<T>(build: impl FnOnce() -> T) -> (T, u64) {
    // "5" resets VmHWM to the current resident set (Linux >= 4.0).
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let before = status_bytes("VmRSS:");
    let bvh = build();
    let peak = status_bytes("VmHWM:");
    (bvh, peak.saturating_sub(before))
}

/// Peak resident bytes above the start during `build`, and resident bytes above the start once
/// its result is dropped.
fn wide_peak<T>(build: impl FnOnce() -> T) -> (u64, u64) {
    let before = status_bytes("VmRSS:");
    let (out, peak) = peak_memory(build);
    drop(out);
    (peak, status_bytes("VmRSS:").saturating_sub(before))
}

/// Bytes as MB.
fn mb(bytes: u64) -> f64 {
    bytes as f64 / 1e6
}

/// Bytes of the Bvh2's node and index arrays (the output, as allocated).
fn output_bytes(bvh: &Bvh2) -> u64 {
    (bvh.nodes.capacity() * std::mem::size_of::<obvhs::bvh2::node::Bvh2Node>()
        + bvh.primitive_indices.capacity() * 4) as u64
}

/// CPU time of the whole process so far (user + system, all threads), from /proc/self/stat in
/// clock ticks of 10 ms (0 when unavailable).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which may hold spaces) start at field 3: utime is 14.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<u64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|v| v.parse().ok())
        .collect();
    f.iter().sum::<u64>() as f64 / 100.0
}

/// Wall time of `runs` calls of `build`: (median, min, max), and the mean CPU time per call
/// (less sensitive than wall time to other jobs on a shared machine).
fn time<T>(runs: usize, mut build: impl FnMut() -> T) -> (Duration, Duration, Duration, f64) {
    let cpu = cpu_seconds();
    let mut t: Vec<Duration> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            let bvh = build();
            let elapsed = start.elapsed();
            drop(bvh);
            elapsed
        })
        .collect();
    let cpu = (cpu_seconds() - cpu) / runs as f64;
    t.sort();
    (t[t.len() / 2], t[0], t[t.len() - 1], cpu)
}

/// Prints the tree statistics of `bvh`.
fn describe(name: &str, bvh: &Bvh2, peak: u64) {
    let mut hist = [0usize; 10];
    let mut leaves = 0;
    for n in bvh.nodes.iter().filter(|n| n.prim_count > 0) {
        hist[(n.prim_count as usize).min(hist.len() - 1)] += 1;
        leaves += 1;
    }
    let prims = bvh.primitive_indices.len();
    let out = output_bytes(bvh);
    println!(
        "{name:>8}: SAH {:.2} (c_trav 1) {:.2} (c_trav 3), {} nodes, {} leaves ({:.2} prims/leaf), \
         depth {}",
        binned::sah_cost(bvh, 1.0),
        binned::sah_cost(bvh, 3.0),
        bvh.nodes.len(),
        leaves,
        prims as f64 / leaves as f64,
        bvh.depth(0),
    );
    let hist: Vec<String> = hist
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, &c)| c > 0)
        .map(|(size, c)| {
            let plus = if size == hist.len() - 1 { "+" } else { "" };
            format!("{size}{plus}: {:.1}%", 100.0 * *c as f64 / leaves as f64)
        })
        .collect();
    println!("          leaf sizes {}", hist.join(", "));
    println!(
        "          peak memory above start {:.1} MB = output {:.1} MB + temporary {:.1} MB",
        peak as f64 / 1e6,
        out as f64 / 1e6,
        peak.saturating_sub(out) as f64 / 1e6
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let triangles: u64 = match args.next().as_deref() {
        None | Some("1m") => 1_000_000,
        Some("4m") => 4_000_000,
        Some(s) => s.parse().expect("triangle count, 1m or 4m"),
    };
    let runs: usize = args.next().map_or(5, |s| s.parse().expect("run count"));
    let only_binned = args.next().as_deref() == Some("binned");
    let n = ((triangles as f64 / 12.0).sqrt().round() as u32).max(1);
    let boxes = blob_boxes(n, 1);
    println!(
        "{} triangles (displaced cube sphere, {n}² cells per face), {} threads, max leaf {MAX_LEAF}",
        boxes.len(),
        rayon::current_num_threads()
    );

    if only_binned {
        // Peak and resident memory left after each of lumen's two builds (fresh heap first).
        let grain = (boxes.len() >= 16 * 1024).then_some(boxes.len() / 64);
        let wide = || binned::build_wide(boxes.len(), |i| boxes[i], 4, grain, |_: &Aabb| Children);
        let gapped = || binned::build_bvh2_with(boxes.len(), |i| boxes[i], 4, 4).0;
        for (name, peak, left) in [
            ("direct 8-wide", wide_peak(wide)),
            ("binary", wide_peak(gapped)),
        ]
        .map(|(n, (p, l))| (n, p, l))
        {
            println!(
                "{name}: peak {:.1} MB above the start, {:.1} MB left resident after",
                mb(peak),
                mb(left)
            );
        }
        // For profiling: just our builder.
        let (m, _, _, cpu) = time(runs, || binned::build_bvh2(&boxes, MAX_LEAF));
        println!("binned: median {:.3} s, CPU {cpu:.3} s", m.as_secs_f64());
        // A change meant to leave the tree alone must leave this line alone.
        let bvh = binned::build_bvh2(&boxes, MAX_LEAF);
        println!(
            "tree: hash {:016x}, {} nodes, SAH {:.4}",
            tree_hash(&bvh),
            bvh.nodes.len(),
            binned::sah_cost(&bvh, 2.0)
        );
        // lumen's settings: leaves of one block of four, the SAH counting blocks (the gapped
        // tree the collapse reads).
        let lumen = || binned::build_bvh2_with(boxes.len(), |i| boxes[i], 4, 4).0;
        let (m, min, _, cpu) = time(runs, lumen);
        println!(
            "binned, leaves of 4 in blocks of 4: median {:.4} s (min {:.4}), CPU {cpu:.3} s",
            m.as_secs_f64(),
            min.as_secs_f64()
        );
        let gapped = lumen();
        println!(
            "tree: hash {:016x}, SAH {:.4}",
            tree_hash(&gapped),
            binned::sah_cost(&gapped, 2.0)
        );
        // What lumen builds: the same splits straight into 8-wide nodes (children only).
        let wide = || {
            let grain = (boxes.len() >= 16 * 1024).then_some(boxes.len() / 64);
            binned::build_wide(boxes.len(), |i| boxes[i], 4, grain, |_: &Aabb| Children)
        };
        let (m, min, _, cpu) = time(runs, wide);
        let w: Option<binned::Wide<_>> = wide();
        let (nodes, blocks, depth, leaf_prims, prims) = w.map_or((0, 0, 0, 0, 0), |w| {
            let in_leaves = w.nodes.iter().flat_map(|n| n.1).map(u32::from).sum::<u32>();
            (
                w.nodes.len(),
                w.sources.len(),
                w.depth,
                in_leaves,
                w.order.len(),
            )
        });
        println!(
            "direct 8-wide, leaves of 4: median {:.4} s (min {:.4}), CPU {cpu:.3} s; {nodes} nodes, \
             {blocks} blocks, depth {depth}, {leaf_prims} of {prims} primitives in leaf slots",
            m.as_secs_f64(),
            min.as_secs_f64()
        );
        return;
    }
    // Memory first, while the heap is fresh.
    let (ours, ours_peak) = peak_memory(|| binned::build_bvh2(&boxes, MAX_LEAF));
    let params = BvhBuildParams::fast_build();
    let obvhs_build = || obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Duration::default());
    let (theirs, theirs_peak) = peak_memory(obvhs_build);
    describe("binned", &ours, ours_peak);
    describe("obvhs", &theirs, theirs_peak);
    println!(
        "SAH ratio binned / obvhs: {:.3} (c_trav 1), {:.3} (c_trav 3)",
        binned::sah_cost(&ours, 1.0) / binned::sah_cost(&theirs, 1.0),
        binned::sah_cost(&ours, 3.0) / binned::sah_cost(&theirs, 3.0)
    );
    drop((ours, theirs));

    let (om, omin, omax, ocpu) = time(runs, obvhs_build);
    let (bm, bmin, bmax, bcpu) = time(runs, || binned::build_bvh2(&boxes, MAX_LEAF));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    let (b1, _, _, _) = time(runs, || {
        one.install(|| binned::build_bvh2(&boxes, MAX_LEAF))
    });
    println!(
        "obvhs fast_build: median {:.3} s (min {:.3}, max {:.3}), CPU {ocpu:.3} s per build",
        om.as_secs_f64(),
        omin.as_secs_f64(),
        omax.as_secs_f64()
    );
    println!(
        "binned:           median {:.3} s (min {:.3}, max {:.3}), CPU {bcpu:.3} s per build; \
         on 1 thread {:.3} s",
        bm.as_secs_f64(),
        bmin.as_secs_f64(),
        bmax.as_secs_f64(),
        b1.as_secs_f64()
    );
}
