//! The BVH build presets, shared by both precisions.

/// How much time the BVH build spends to make traversal faster (obvhs' PLOC presets; the binary
/// tree is then collapsed into our 4-wide one).
///
/// Measured with `examples/scene_rays.rs` on the peers' 1M-triangle displaced sphere (release,
/// per-thread CPU time, shared 2-vCPU VM under a load of 4–7 from other jobs, so ±30%):
///
/// | quality | build s | primary Mrays/s | shadow Mrays/s |
/// |---|---|---|---|
/// | `Fastest` | 0.6–1.1 | 3.2–4.1 | 0.9 |
/// | `Fast` | 0.9–1.1 | 4.1–4.3 | 1.1 |
/// | `Medium` | 0.75–1.1 | 4.6 | 1.6 |
/// | `High` | 1.5–1.9 | 5.1 | 1.8 |
///
/// Shadow rays are bound by memory latency, so they gain most from a better tree; `Medium`
/// costs no more build time than `Fast` and is the default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BuildQuality {
    /// obvhs `fastest_build` with leaves of up to 4 primitives.
    Fastest,
    /// obvhs `very_fast_build`.
    Fast,
    /// obvhs `fast_build`: the default.
    #[default]
    Medium,
    /// obvhs `medium_build`.
    High,
}

impl BuildQuality {
    pub(crate) fn params(self) -> obvhs::BvhBuildParams {
        use obvhs::BvhBuildParams as P;
        match self {
            // PLOC with the smallest search radius and no reinsertion pass, leaves of up to 4
            // (obvhs' own fastest preset keeps one primitive per leaf, which quadruples the
            // nodes the 4-wide collapse has to write).
            BuildQuality::Fastest => P {
                max_prims_per_leaf: 4,
                collapse_traversal_cost: 3.0,
                ..P::fastest_build()
            },
            BuildQuality::Fast => P::very_fast_build(),
            BuildQuality::Medium => P::fast_build(),
            BuildQuality::High => P::medium_build(),
        }
    }
}
