//! Antialiasing: where inside a pixel the camera rays go, and how they are averaged.
//!
//! The default is the contract's one ray through the pixel centre. `Stratified(n)` splits
//! the pixel into an `a × b` grid of equal cells (`a · b = n`, as square as `n` allows) and
//! shoots one ray through each cell's centre; the pixel is their plain mean (a box filter).
//! `Adaptive` renders the centre image first, then re-renders with `Stratified(max_spp)` only
//! the pixels that differ from a 4-neighbour by more than `threshold` in some channel.
//! Every sample position is fixed, so images are reproducible bit for bit.

use glam::Vec3;

/// How many camera rays each pixel gets.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Sampling {
    /// One ray through the pixel centre (the scene contract's default).
    #[default]
    Center,
    /// `n` rays through the centres of an `a × b` grid of cells of the pixel.
    Stratified(u32),
    /// Centre rays everywhere, then `max_spp` stratified rays where a neighbour differs by
    /// more than `threshold` (absolute, in any channel).
    Adaptive {
        /// Samples for the pixels that need them.
        max_spp: u32,
        /// Largest neighbour difference that is left alone.
        threshold: f32,
    },
}

/// The grid `(a, b)` with `a · b = n`, `a <= b`, as square as possible (`n >= 1`).
pub fn strata(n: u32) -> (u32, u32) {
    let n = n.max(1);
    let mut a = (n as f64).sqrt() as u32;
    while a > 1 && n % a != 0 {
        a -= 1;
    }
    let a = a.max(1);
    (a, n / a)
}

/// The sample offsets inside a pixel, in `[0, 1)²`, for `n` stratified samples.
pub fn offsets(n: u32) -> Vec<(f32, f32)> {
    let (a, b) = strata(n);
    let mut out = Vec::with_capacity((a * b) as usize);
    for r in 0..a {
        for c in 0..b {
            out.push(((c as f32 + 0.5) / b as f32, (r as f32 + 0.5) / a as f32));
        }
    }
    out
}

/// Pixels (by index into a `width × height` image) that differ from a 4-neighbour by more
/// than `threshold` in some channel.
pub fn needs_more(pixels: &[Vec3], width: u32, height: u32, threshold: f32) -> Vec<bool> {
    let rows: Vec<u32> = (0..height).collect();
    needs_more_rows(pixels, width, &rows, threshold)
}

/// [`needs_more`] of some rows of an image: `pixels` holds the image rows `rows` (increasing)
/// one after another, and two of them are neighbours only where their row numbers are. A
/// listed row whose neighbours are listed too gets the marks the whole image gives it.
pub fn needs_more_rows(pixels: &[Vec3], width: u32, rows: &[u32], threshold: f32) -> Vec<bool> {
    let w = width as usize;
    let mut marks = vec![false; pixels.len()];
    let differs = |a, b| differs(a, b, threshold);
    for (r, &j) in rows.iter().enumerate() {
        let below = rows.get(r + 1).is_some_and(|&next| next == j + 1);
        for i in 0..w {
            let k = r * w + i;
            if i + 1 < w && differs(pixels[k], pixels[k + 1]) {
                marks[k] = true;
                marks[k + 1] = true;
            }
            if below && differs(pixels[k], pixels[k + w]) {
                marks[k] = true;
                marks[k + w] = true;
            }
        }
    }
    marks
}

/// Whether two neighbouring pixels differ by more than `threshold` in some channel (a
/// non-finite pair always does): the test [`needs_more`] applies to every 4-neighbour pair.
#[inline]
pub fn differs(a: Vec3, b: Vec3, threshold: f32) -> bool {
    let d = (a - b).abs().max_element();
    d.is_nan() || d > threshold
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_are_as_square_as_n_allows() {
        assert_eq!(strata(1), (1, 1));
        assert_eq!(strata(4), (2, 2));
        assert_eq!(strata(16), (4, 4));
        assert_eq!(strata(8), (2, 4));
        assert_eq!(strata(7), (1, 7));
        assert_eq!(strata(0), (1, 1));
    }

    #[test]
    fn offsets_are_cell_centres() {
        assert_eq!(offsets(1), vec![(0.5, 0.5)]);
        assert_eq!(
            offsets(4),
            vec![(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)]
        );
        let o = offsets(16);
        let mean = o.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
        assert_eq!((mean.0 / 16.0, mean.1 / 16.0), (0.5, 0.5));
    }

    #[test]
    fn only_pixels_at_an_edge_are_marked() {
        // 4 x 1 image: 0 0 | 1 1 — the two pixels at the step are marked.
        let px = [Vec3::ZERO, Vec3::ZERO, Vec3::ONE, Vec3::ONE];
        assert_eq!(needs_more(&px, 4, 1, 0.5), vec![false, true, true, false]);
        assert_eq!(needs_more(&px, 4, 1, 1.0), vec![false; 4]);
        let nan = [Vec3::ZERO, Vec3::NAN];
        assert_eq!(needs_more(&nan, 2, 1, 10.0), vec![true, true]);
    }

    #[test]
    fn rows_apart_are_not_neighbours() {
        // 1 x 3 rows 0, 1 and 5 of an image: 0 | 1 | 1 — rows 0 and 1 differ, 1 and 5 are
        // not neighbours, so row 5 keeps no mark even though row 4 (not given) might.
        let px = [Vec3::ZERO, Vec3::ONE, Vec3::ONE];
        assert_eq!(
            needs_more_rows(&px, 1, &[0, 1, 5], 0.5),
            vec![true, true, false]
        );
        let step = [Vec3::ZERO, Vec3::ONE, Vec3::ZERO];
        assert_eq!(
            needs_more_rows(&step, 1, &[0, 4, 5], 0.5),
            vec![false, true, true]
        );
        assert_eq!(needs_more(&step, 1, 3, 0.5), vec![true, true, true]);
    }
}
