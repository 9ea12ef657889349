//! The model over lanes: one light evaluated at up to [`LANES`] shading points at once, each
//! quantity an array across the points (structure of arrays), so that the compiler runs the
//! points side by side in SIMD registers.
//!
//! The scalar functions of the model are the definition. Every lane performs the IEEE
//! operations of [`Light::sample`], [`light_terms`](super::light_terms) and
//! [`shade`](super::shade) for its point, in the same order, so each lane's result is the same
//! bit for bit (`lanes_tests.rs` checks it on random and edge-case inputs). Only `powf`, which has no exact SIMD form, runs lane by lane. The
//! loops run in AVX2 registers where the CPU has them ([`crate::wide`]).

use super::{pow_pos, shade_sum, Light, LightTerms, Material, Real, Rgb, Terms, Vec3};

/// `x` where `on`, else +0, without a branch (so that the lanes' loops vectorise).
trait Keep {
    fn keep(self, on: bool) -> Self;
}

impl Keep for f32 {
    #[inline(always)]
    fn keep(self, on: bool) -> f32 {
        f32::from_bits(self.to_bits() & (on as u32).wrapping_neg())
    }
}

impl Keep for f64 {
    #[inline(always)]
    fn keep(self, on: bool) -> f64 {
        f64::from_bits(self.to_bits() & (on as u64).wrapping_neg())
    }
}

/// Shading points of one batch (an 8x8 tile of the render).
pub const LANES: usize = 64;

/// A vector per lane, as three arrays (x, y, z or r, g, b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes3 {
    /// First components.
    pub x: [Real; LANES],
    /// Second components.
    pub y: [Real; LANES],
    /// Third components.
    pub z: [Real; LANES],
}

impl Lanes3 {
    /// Zero in every lane.
    pub const ZERO: Lanes3 = Lanes3 {
        x: [0.0; LANES],
        y: [0.0; LANES],
        z: [0.0; LANES],
    };

    /// Lane `k`'s vector.
    #[inline(always)]
    pub fn get(&self, k: usize) -> Vec3 {
        Vec3::new(self.x[k], self.y[k], self.z[k])
    }

    /// The array of component `c` (0, 1 or 2).
    #[inline(always)]
    pub fn channel(&self, c: usize) -> &[Real; LANES] {
        match c {
            0 => &self.x,
            1 => &self.y,
            _ => &self.z,
        }
    }

    /// The array of component `c` (0, 1 or 2), to write.
    #[inline(always)]
    pub fn channel_mut(&mut self, c: usize) -> &mut [Real; LANES] {
        match c {
            0 => &mut self.x,
            1 => &mut self.y,
            _ => &mut self.z,
        }
    }

    /// Sets lane `k`'s vector.
    #[inline(always)]
    pub fn set(&mut self, k: usize, v: Vec3) {
        (self.x[k], self.y[k], self.z[k]) = (v.x, v.y, v.z);
    }
}

/// The shading points of a batch: where each is, how it faces, how it is seen and what it is
/// made of. Lanes not set (or cleared) are inactive: no light reaches them.
#[derive(Clone, Debug)]
pub struct Surfaces {
    /// The point `P`.
    pub point: Lanes3,
    /// The face-forwarded unit normal `n`.
    pub normal: Lanes3,
    /// The unit direction `v` of the incoming ray.
    pub view: Lanes3,
    /// `md` of the lane's material.
    diffuse: Lanes3,
    /// `ms` of the lane's material.
    specular: Lanes3,
    /// `k_trans` of the lane's material.
    k_trans: [Real; LANES],
    /// The specular exponent `128 · k_spec` of the lane's material.
    exponent: [Real; LANES],
    /// Whether the material has a specular response (`ms ≠ 0`).
    has_specular: [bool; LANES],
    /// Whether the lane holds a point.
    active: [bool; LANES],
}

impl Default for Surfaces {
    fn default() -> Self {
        Surfaces {
            point: Lanes3::ZERO,
            normal: Lanes3::ZERO,
            view: Lanes3::ZERO,
            diffuse: Lanes3::ZERO,
            specular: Lanes3::ZERO,
            k_trans: [0.0; LANES],
            exponent: [0.0; LANES],
            has_specular: [false; LANES],
            active: [false; LANES],
        }
    }
}

impl Surfaces {
    /// Makes lane `k` the point `p` with face-forwarded unit normal `n`, seen along `v`, of
    /// material `m`.
    #[inline]
    pub fn set(&mut self, k: usize, p: Vec3, n: Vec3, v: Vec3, m: &Material) {
        self.point.set(k, p);
        self.normal.set(k, n);
        self.view.set(k, v);
        self.diffuse.set(k, m.diffuse);
        self.specular.set(k, m.specular);
        self.k_trans[k] = m.k_trans;
        self.exponent[k] = m.specular_exponent();
        self.has_specular[k] = m.specular != Vec3::ZERO;
        self.active[k] = true;
    }

    /// Makes lane `k` inactive (a ray that hit nothing).
    #[inline]
    pub fn clear(&mut self, k: usize) {
        self.active[k] = false;
    }
}

/// `R_D`, `R_S` and `R_T` per lane: one light's terms, or their sums over lights.
#[derive(Clone, Debug)]
pub struct TermLanes {
    /// `R_D`.
    pub diffuse: Lanes3,
    /// `R_S`.
    pub specular: Lanes3,
    /// `R_T`.
    pub transmission: Lanes3,
}

impl Default for TermLanes {
    fn default() -> Self {
        TermLanes {
            diffuse: Lanes3::ZERO,
            specular: Lanes3::ZERO,
            transmission: Lanes3::ZERO,
        }
    }
}

impl TermLanes {
    /// Lane `k`'s terms.
    #[inline(always)]
    pub fn get(&self, k: usize) -> LightTerms {
        LightTerms {
            diffuse: self.diffuse.get(k),
            specular: self.specular.get(k),
            transmission: self.transmission.get(k),
        }
    }
}

/// One light's evaluation at every lane of a batch: the sample and the three terms as if
/// unoccluded, which is what [`Light::sample`] and [`light_terms`](super::light_terms) give
/// each point.
#[derive(Clone, Debug)]
pub struct LightLanes {
    /// `ld`.
    pub ld: Lanes3,
    /// `d` (infinite for directional lights).
    pub distance: [Real; LANES],
    /// Whether the light was sampled: the lane is active and the light does not sit at `P`.
    pub sampled: [bool; LANES],
    /// The terms (zero in lanes not sampled).
    pub terms: TermLanes,
    /// `A · SP · l`, kept between the sample and the terms.
    arriving: Lanes3,
}

impl Default for LightLanes {
    fn default() -> Self {
        LightLanes {
            ld: Lanes3::ZERO,
            distance: [0.0; LANES],
            sampled: [false; LANES],
            terms: TermLanes::default(),
            arriving: Lanes3::ZERO,
        }
    }
}

impl LightLanes {
    /// Whether the light adds something at lane `k` if unoccluded (so its shadow ray is
    /// needed): sampled, and its terms not all zero ([`LightTerms::is_zero`]).
    #[inline(always)]
    pub fn contributes(&self, k: usize) -> bool {
        self.sampled[k] && !self.terms.get(k).is_zero()
    }
}

impl Light {
    /// This light at every lane of `s`, into `out`: [`Light::sample`] and
    /// [`light_terms`](super::light_terms) of each active lane, the same bit for bit.
    pub fn lanes(&self, s: &Surfaces, out: &mut LightLanes) {
        crate::wide(|| self.lanes_here(s, out))
    }

    #[inline(always)]
    fn lanes_here(&self, s: &Surfaces, out: &mut LightLanes) {
        match self {
            Light::Directional(l) => {
                for k in 0..LANES {
                    out.ld.set(k, l.direction);
                    out.distance[k] = Real::INFINITY;
                    out.sampled[k] = s.active[k];
                    // A · SP · l with A = SP = 1, as `LightSample::arriving` computes it.
                    out.arriving.set(k, (1.0 as Real * 1.0) * l.color);
                }
            }
            Light::Point(l) => {
                towards_lanes(l.position, s, out);
                arriving_lanes(&l.attenuation, l.color, out, |_, _| 1.0);
            }
            Light::Spot(l) => {
                towards_lanes(l.position, s, out);
                let mut c = [0.0; LANES];
                for (k, c) in c.iter_mut().enumerate() {
                    let d = l.direction;
                    *c = (out.ld.x[k] * d.x) + (out.ld.y[k] * d.y) + (out.ld.z[k] * d.z);
                }
                arriving_lanes(&l.attenuation, l.color, out, |k, sampled| {
                    // `SpotLight::spot_factor`, written out on the cosine of this lane.
                    if !sampled || c[k] < l.cos_cutoff {
                        0.0
                    } else {
                        pow_pos(c[k], l.exponent)
                    }
                });
            }
        }
        terms_lanes(s, out);
    }
}

/// `ld` and `d` from a light at `from` to each lane's point, as `towards` computes them; a
/// lane whose point is the light's (or whose distance is not finite) is not sampled.
#[inline(always)]
fn towards_lanes(from: Vec3, s: &Surfaces, out: &mut LightLanes) {
    for k in 0..LANES {
        let dx = s.point.x[k] - from.x;
        let dy = s.point.y[k] - from.y;
        let dz = s.point.z[k] - from.z;
        let d = ((dx * dx) + (dy * dy) + (dz * dz)).sqrt();
        out.ld.x[k] = dx / d;
        out.ld.y[k] = dy / d;
        out.ld.z[k] = dz / d;
        out.distance[k] = d;
        out.sampled[k] = s.active[k] & (d > 0.0) & d.is_finite();
    }
}

/// `A · SP · l` per lane, with `A = 1 / (ca + la·d + ga·d²)` and `SP = spot(k, sampled)`.
#[inline(always)]
fn arriving_lanes(
    a: &super::Attenuation,
    color: Rgb,
    out: &mut LightLanes,
    spot: impl Fn(usize, bool) -> Real,
) {
    let mut factor = [0.0; LANES];
    for (k, f) in factor.iter_mut().enumerate() {
        let d = out.distance[k];
        *f = 1.0 / (a.constant + a.linear * d + a.quadratic * d * d);
    }
    // The spot factor may call `powf`, lane by lane; the products then run side by side.
    for (k, f) in factor.iter_mut().enumerate() {
        *f *= spot(k, out.sampled[k]);
    }
    for (k, f) in factor.iter().enumerate() {
        out.arriving.set(k, *f * color);
    }
}

/// `R_D`, `R_S` and `R_T` per lane from the arriving light, as
/// [`light_terms`](super::light_terms) computes them; zero in lanes not sampled.
#[inline(always)]
fn terms_lanes(s: &Surfaces, out: &mut LightLanes) {
    let (n, v, ld) = (&s.normal, &s.view, &out.ld);
    let mut cos = [0.0; LANES];
    // The base of the specular power, `-v · dr`, where the power is needed.
    let mut base = [0.0; LANES];
    let mut spec_on = [false; LANES];
    for k in 0..LANES {
        // n · -ld
        let c = (n.x[k] * -ld.x[k]) + (n.y[k] * -ld.y[k]) + (n.z[k] * -ld.z[k]);
        cos[k] = c;
        // dr = ld + 2 (-ld · n) n, then -v · dr.
        let two = 2.0 * ((-ld.x[k] * n.x[k]) + (-ld.y[k] * n.y[k]) + (-ld.z[k] * n.z[k]));
        let (rx, ry, rz) = (
            ld.x[k] + two * n.x[k],
            ld.y[k] + two * n.y[k],
            ld.z[k] + two * n.z[k],
        );
        base[k] = (-v.x[k] * rx) + (-v.y[k] * ry) + (-v.z[k] * rz);
        spec_on[k] = out.sampled[k] & (c > 0.0) & s.has_specular[k];
    }
    let mut power = [0.0; LANES];
    for k in 0..LANES {
        if spec_on[k] {
            power[k] = pow_pos(base[k], s.exponent[k]);
        }
    }
    let (md, ms, arr) = (&s.diffuse, &s.specular, &out.arriving);
    for ch in 0..3 {
        let (md, ms, arr) = (md.channel(ch), ms.channel(ch), arr.channel(ch));
        let dif = out.terms.diffuse.channel_mut(ch);
        for k in 0..LANES {
            dif[k] = ((arr[k] * md[k]) * cos[k]).keep(out.sampled[k] & (cos[k] > 0.0));
        }
        let spe = out.terms.specular.channel_mut(ch);
        for k in 0..LANES {
            spe[k] = ((arr[k] * ms[k]) * power[k]).keep(spec_on[k]);
        }
        let tra = out.terms.transmission.channel_mut(ch);
        for k in 0..LANES {
            let back = out.sampled[k] & (cos[k] < 0.0) & (s.k_trans[k] != 0.0);
            tra[k] = (s.k_trans[k] * ((arr[k] * md[k]) * -cos[k])).keep(back);
        }
    }
}

/// The sums `Σ R_D`, `Σ R_S`, `Σ R_T` of the lights that reach each lane, in light order, as
/// [`shade`](super::shade) adds them.
#[derive(Clone, Debug, Default)]
pub struct TermSums(TermLanes);

impl TermSums {
    /// Adds the light's terms in the lanes where `reaches` is set.
    ///
    /// Where it is not, zero is added instead, which leaves the sum's bits unchanged: a sum
    /// that starts at +0 is never -0, and `x + 0 = x` for every other `x`.
    pub fn add(&mut self, l: &LightLanes, reaches: &[bool; LANES]) {
        crate::wide(|| self.add_here(l, reaches))
    }

    #[inline(always)]
    fn add_here(&mut self, l: &LightLanes, reaches: &[bool; LANES]) {
        let (sum, t) = (&mut self.0, &l.terms);
        for ch in 0..3 {
            let sums = [
                (sum.diffuse.channel_mut(ch), t.diffuse.channel(ch)),
                (sum.specular.channel_mut(ch), t.specular.channel(ch)),
                (sum.transmission.channel_mut(ch), t.transmission.channel(ch)),
            ];
            for (s, t) in sums {
                for k in 0..LANES {
                    s[k] += t[k].keep(reaches[k]);
                }
            }
        }
    }

    /// The five terms at lane `k` of material `m` under ambient light `ambient`, as
    /// [`shade`](super::shade) gives them from the same lights.
    #[inline]
    pub fn terms(&self, k: usize, m: &Material, ambient: Rgb) -> Terms {
        shade_sum(m, ambient, self.0.get(k))
    }
}
