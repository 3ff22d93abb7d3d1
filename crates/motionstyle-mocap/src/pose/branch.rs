//! Continuous, canonical Euler tracks and mean rotations.
//!
//! A joint's Euler track is a sequence of triples (degrees, in the joint's own order). Every rotation has two
//! triples, `(α, β, γ)` and `(α + 180°, 180° − β, γ + 180°)`, each defined up to multiples of 360° per angle.

use crate::rotation::{EulerOrder, Quat, euler_alternative, wrap_deg};

/// The value equal to `angle` modulo 360° that lies within ±180° of `previous`.
fn unwrap_near(angle: f64, previous: f64) -> f64 {
    previous + wrap_deg(angle - previous)
}

/// Squared degrees by which the alternative's distance bound must pass a triple's own distance before the
/// alternative is ruled out without computing it: far above the rounding of either (below 10⁻⁹ at these
/// magnitudes), far below any difference that matters.
const ALTERNATIVE_MARGIN: f64 = 1e-3;

fn wrapped_distance2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| wrap_deg(a[i] - b[i]).powi(2)).sum()
}

/// Makes a track continuous in time, in place: for each frame after the first, the triple or its alternative,
/// whichever is nearer (angle by angle, modulo 360°) to the previous frame's, each angle then moved by a multiple
/// of 360° to within ±180° of the previous frame's value.
///
/// With `allow_alternative == false` only the 360° moves are made (the plain per-channel unwrapping).
pub(crate) fn make_continuous(order: EulerOrder, track: &mut [[f64; 3]], allow_alternative: bool) {
    for t in 1..track.len() {
        track[t] = continue_triple(order, track[t - 1], track[t], allow_alternative);
    }
}

/// One step of [`make_continuous`]: the triple `cur` (or its alternative) made continuous with `prev`.
#[inline(always)]
pub(crate) fn continue_triple(
    order: EulerOrder,
    prev: [f64; 3],
    mut cur: [f64; 3],
    allow_alternative: bool,
) -> [f64; 3] {
    // The triple's own wrapped differences: with them the alternative's distance is at least
    // (180° − |d₀|)² + (180° − |d₂|)² (its first and third angles differ from the triple's by 180°). Where that
    // bound passes the triple's own distance by far more than rounding, the alternative cannot be nearer and
    // the triple is unwrapped with these differences, as below.
    // Written out element by element: `[0, 1, 2].map` was not inlined here, and this runs per joint and frame.
    let d = [
        wrap_deg(cur[0] - prev[0]),
        wrap_deg(cur[1] - prev[1]),
        wrap_deg(cur[2] - prev[2]),
    ];
    let ruled_out = || {
        let own: f64 = d.iter().map(|v| v.powi(2)).sum();
        let bound = (180.0 - d[0].abs()).powi(2) + (180.0 - d[2].abs()).powi(2);
        bound > own + ALTERNATIVE_MARGIN
    };
    if !allow_alternative || ruled_out() {
        return [prev[0] + d[0], prev[1] + d[1], prev[2] + d[2]];
    }
    let alt = euler_alternative(order, cur);
    // Strict: a tie keeps the triple as stored.
    if wrapped_distance2(alt, prev) < wrapped_distance2(cur, prev) {
        cur = alt;
    }
    [
        unwrap_near(cur[0], prev[0]),
        unwrap_near(cur[1], prev[1]),
        unwrap_near(cur[2], prev[2]),
    ]
}

/// The exact alternative of a triple, without wrapping (it keeps a continuous track continuous).
fn alternative_unwrapped(e: [f64; 3]) -> [f64; 3] {
    [e[0] + 180.0, 180.0 - e[1], e[2] + 180.0]
}

/// Moves a continuous track, in place, onto the equivalent whose mean is nearest `reference`: one branch for the
/// whole track (when `allow_alternative`), and each angle shifted by one multiple of 360°. Ties keep the track's
/// own branch.
pub(super) fn canonicalise(track: &mut [[f64; 3]], reference: [f64; 3], allow_alternative: bool) {
    if track.is_empty() {
        return;
    }
    let mean = |tr: &[[f64; 3]]| {
        let mut m = [0.0; 3];
        for e in tr {
            for i in 0..3 {
                m[i] += e[i];
            }
        }
        m.map(|v| v / tr.len() as f64)
    };
    // The shift of each angle and the remaining squared distance, for one branch.
    let fit = |m: [f64; 3]| {
        let k = [0, 1, 2].map(|i| ((reference[i] - m[i]) / 360.0).round() * 360.0);
        let d: f64 = (0..3).map(|i| (m[i] + k[i] - reference[i]).powi(2)).sum();
        (k, d)
    };
    let m = mean(track);
    let (mut shift, d_own) = fit(m);
    let mut use_alt = false;
    if allow_alternative {
        let (k_alt, d_alt) = fit(alternative_unwrapped(m));
        if d_alt < d_own {
            shift = k_alt;
            use_alt = true;
        }
    }
    for e in track.iter_mut() {
        let b = if use_alt {
            alternative_unwrapped(*e)
        } else {
            *e
        };
        *e = [0, 1, 2].map(|i| b[i] + shift[i]);
    }
}

/// Accumulates a mean rotation: the normalised sum of unit quaternions, each signed to agree with the first.
///
/// This is the chordal L2 mean for rotations clustered within a half turn of each other (a joint's postures
/// over a data set): order-independent up to rounding and exact for identical inputs.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct MeanRotation {
    first: Option<Quat>,
    sum: [f64; 4],
    count: usize,
}

impl MeanRotation {
    pub(super) fn add(&mut self, q: Quat) {
        let first = *self.first.get_or_insert(q);
        let q = if q.dot(first) < 0.0 { -q } else { q };
        for (s, v) in self.sum.iter_mut().zip([q.w, q.x, q.y, q.z]) {
            *s += v;
        }
        self.count += 1;
    }

    /// The mean; the identity when nothing was added or the quaternions cancel.
    pub(super) fn mean(&self) -> Quat {
        let [w, x, y, z] = self.sum;
        Quat::new(w, x, y, z).normalized()
    }
}

/// The circular mean of angles (degrees), in (-180°, 180°]; 0 when they cancel or none were given.
pub(super) fn circular_mean(angles: impl IntoIterator<Item = f64>) -> f64 {
    let (mut s, mut c) = (0.0, 0.0);
    for a in angles {
        let (sa, ca) = a.to_radians().sin_cos();
        s += sa;
        c += ca;
    }
    if s == 0.0 && c == 0.0 {
        0.0
    } else {
        wrap_deg(s.atan2(c).to_degrees())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::euler_to_matrix;

    fn same_rotation(order: EulerOrder, a: [f64; 3], b: [f64; 3]) -> bool {
        let (ma, mb) = (euler_to_matrix(order, a), euler_to_matrix(order, b));
        (0..3).all(|i| (0..3).all(|j| (ma[i][j] - mb[i][j]).abs() < 1e-12))
    }

    #[test]
    fn a_branch_flip_near_the_lock_is_undone() {
        let order = EulerOrder::Zxy;
        // A smooth track through x = 89..91° (never exactly 90°, where only α ± γ is defined), stored as principal
        // triples the way a file writer stores it.
        let smooth: Vec<[f64; 3]> = (0..21)
            .map(|t| {
                let t = f64::from(t);
                [40.0 + t, 89.05 + 0.1 * t, -30.0 + 0.5 * t]
            })
            .collect();
        let mut stored: Vec<[f64; 3]> = smooth
            .iter()
            .map(|&e| crate::rotation::matrix_to_euler(order, &euler_to_matrix(order, e)))
            .collect();
        assert!(
            stored.iter().any(|e| (e[0] - smooth[0][0]).abs() > 90.0),
            "the writer flips"
        );
        make_continuous(order, &mut stored, true);
        for (s, e) in stored.iter().zip(&smooth) {
            assert!(same_rotation(order, *s, *e));
        }
        for w in stored.windows(2) {
            assert!((0..3).all(|i| (w[1][i] - w[0][i]).abs() < 2.0), "{w:?}");
        }
    }

    /// The shortcut that rules the alternative out keeps the full comparison's bits: random walks of triples,
    /// some steps jumping to the other branch, some near 90° (where both branches are close), some a turn away.
    #[test]
    fn ruling_the_alternative_out_keeps_the_full_comparisons_track() {
        // The comparison for every frame; how many frames took the alternative.
        fn full(order: EulerOrder, track: &mut [[f64; 3]]) -> usize {
            let mut taken = 0;
            for t in 1..track.len() {
                let prev = track[t - 1];
                let mut cur = track[t];
                let alt = euler_alternative(order, cur);
                if wrapped_distance2(alt, prev) < wrapped_distance2(cur, prev) {
                    cur = alt;
                    taken += 1;
                }
                track[t] = [0, 1, 2].map(|i| unwrap_near(cur[i], prev[i]));
            }
            taken
        }
        let mut state = crate::test_rng::lcg(5);
        let mut next = move || (state() >> 11) as f64 / (1_u64 << 53) as f64;
        let mut alternatives = 0;
        for step in [1.0, 20.0, 120.0] {
            let mut e = [0.0, 80.0, 0.0];
            let mut track = Vec::new();
            for _ in 0..2000 {
                e = [0, 1, 2].map(|i| e[i] + step * (next() - 0.5));
                e[1] = e[1].clamp(-95.0, 95.0);
                let stored = match (next() * 8.0) as u32 {
                    0 => euler_alternative(EulerOrder::Zxy, e),
                    1 => [e[0] + 360.0, e[1], e[2] - 360.0],
                    _ => e.map(wrap_deg),
                };
                track.push(stored);
            }
            let mut fast = track.clone();
            let mut slow = track;
            make_continuous(EulerOrder::Zxy, &mut fast, true);
            alternatives += full(EulerOrder::Zxy, &mut slow);
            for (t, (a, b)) in fast.iter().zip(&slow).enumerate() {
                assert!(
                    (0..3).all(|i| a[i].to_bits() == b[i].to_bits()),
                    "step {step}, frame {t}: {a:?} against {b:?}"
                );
            }
        }
        // Frames did take the other branch: the full comparison was exercised.
        assert!(alternatives > 0);
    }

    #[test]
    fn canonical_track_lands_near_the_reference() {
        let order = EulerOrder::Xyz;
        // The alternative of (10, 10, 10) and of (11, 9, 11), one angle a turn further.
        let mut track = vec![[190.0, 170.0, 550.0], [191.0, 171.0, 551.0]];
        let orig = track.clone();
        canonicalise(&mut track, [10.0, 10.0, 10.0], true);
        for (t, o) in track.iter().zip(&orig) {
            assert!(same_rotation(order, *t, *o));
        }
        assert!((track[0][0] - 10.0).abs() < 1e-9 && (track[0][1] - 10.0).abs() < 1e-9);
        assert!((track[0][2] - 10.0).abs() < 1e-9);
    }

    #[test]
    fn circular_mean_crosses_the_seam() {
        assert!((circular_mean([179.0, -179.0]) - 180.0).abs() < 1e-9);
        assert!((circular_mean([10.0, 30.0]) - 20.0).abs() < 1e-9);
    }
}
