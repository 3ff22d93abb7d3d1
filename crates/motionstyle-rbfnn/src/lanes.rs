//! Several networks of the same shape evaluated side by side, one network per vector lane: the prediction
//! layout of the ensembles, derived from their trained networks (never serialised).
//!
//! Network j of a pack reads column j of an R × J input and writes column j of an S × J output (rows =
//! frames, as everywhere in this crate), so a translation reads its neutral sequence and writes its result in
//! place, without transposing either. Lanes of four networks share every load and every instruction; the
//! loops have no horizontal sums, so they vectorise at any vector width, and the result does not depend on
//! the width (no fused multiply-adds, a fixed order of operations per lane).

// A dense numeric kernel: the lane packs index their interleaved centre, width and weight buffers within the
// layout `LanePack::new` builds from the networks; iterators would obscure the algebra (see the crate docs).
#![allow(clippy::indexing_slicing)]

use std::fmt;

use ndarray::ArrayView2;

use crate::kernel::exp_neg;
use crate::network::RbfNetwork;

/// Networks per lane group: one AVX register (two SSE registers) of doubles.
const LANES: usize = 4;

/// Neurons whose distances are summed at once: five running sums per lane group keep the adder busy without
/// running out of registers (2 × 5 + 2 of SSE's sixteen).
const NEURON_BLOCK: usize = 5;

/// Outputs accumulated at once: four independent running sums per lane group, sharing the loads of the
/// activations (one running sum would be bound by the adder's latency).
const OUTPUT_BLOCK: usize = 4;

/// The networks of an ensemble, interleaved by lane.
///
/// Padding (neurons beyond a network's own count, including a whole block when no network has a neuron, and
/// lanes beyond the last network) has zero centres and zero weights: it adds exactly 0 to the outputs, which are computed as bias + Σₖ aₖ·wₖ in the network's own
/// neuron order, as [`RbfNetwork::predict`] does.
#[derive(Clone, PartialEq)]
pub(crate) struct LanePack {
    nets: usize,
    inputs: usize,
    outputs: usize,
    /// Neurons per network after padding, a multiple of [`NEURON_BLOCK`].
    neurons: usize,
    /// `[group][neuron block][input][neuron in block][lane]`.
    centres: Vec<f64>,
    /// `[group][output block][neuron][output in block][lane]`, outputs padded to whole blocks.
    weights: Vec<f64>,
    /// `[group][output][lane]`, outputs padded to whole blocks.
    bias: Vec<f64>,
    /// `[group][lane]`.
    widths: Vec<f64>,
}

impl fmt::Debug for LanePack {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The matrices are copies of the networks' own; their sizes say enough.
        f.debug_struct("LanePack")
            .field("nets", &self.nets)
            .field("inputs", &self.inputs)
            .field("outputs", &self.outputs)
            .field("neurons", &self.neurons)
            .finish_non_exhaustive()
    }
}

/// Reusable buffers of [`LanePack::predict`].
#[derive(Debug, Clone, Default)]
pub(crate) struct LaneScratch {
    inputs: Vec<f64>,
    activations: Vec<f64>,
}

impl LanePack {
    /// Packs `nets`; `None` unless there is at least one network and all of them map R-vectors to S-vectors
    /// with R, S ≥ 1.
    pub(crate) fn new(nets: &[RbfNetwork]) -> Option<Self> {
        let first = nets.first()?;
        let (r, s) = (first.n_inputs(), first.n_outputs());
        if r == 0 || s == 0 || nets.iter().any(|n| n.n_inputs() != r || n.n_outputs() != s) {
            return None;
        }
        // At least one (padding) block, even when no network has a neuron: the loops take whole blocks.
        let most = nets.iter().map(RbfNetwork::n_neurons).max()?.max(1);
        let neurons = most.div_ceil(NEURON_BLOCK) * NEURON_BLOCK;
        let groups = nets.len().div_ceil(LANES);
        let s_pad = s.div_ceil(OUTPUT_BLOCK) * OUTPUT_BLOCK;
        let mut pack = Self {
            nets: nets.len(),
            inputs: r,
            outputs: s,
            neurons,
            centres: vec![0.0; groups * neurons * r * LANES],
            weights: vec![0.0; groups * s_pad * neurons * LANES],
            bias: vec![0.0; groups * s_pad * LANES],
            widths: vec![0.0; groups * LANES],
        };
        let blocks = neurons / NEURON_BLOCK;
        for (j, net) in nets.iter().enumerate() {
            let (g, l) = (j / LANES, j % LANES);
            pack.widths[g * LANES + l] = net.width();
            for (k, (c, w)) in net
                .centres()
                .rows()
                .into_iter()
                .zip(net.weights().rows())
                .enumerate()
            {
                let (b, kk) = (k / NEURON_BLOCK, k % NEURON_BLOCK);
                for (t, v) in c.iter().enumerate() {
                    pack.centres[(((g * blocks + b) * r + t) * NEURON_BLOCK + kk) * LANES + l] = *v;
                }
                for (o, v) in w.iter().enumerate() {
                    let (ob, q) = (o / OUTPUT_BLOCK, o % OUTPUT_BLOCK);
                    let block = g * s_pad / OUTPUT_BLOCK + ob;
                    pack.weights[((block * neurons + k) * OUTPUT_BLOCK + q) * LANES + l] = *v;
                }
            }
            for (o, v) in net.bias().iter().enumerate() {
                pack.bias[(g * s_pad + o) * LANES + l] = *v;
            }
        }
        Some(pack)
    }

    /// Number of networks J.
    pub(crate) fn nets(&self) -> usize {
        self.nets
    }

    /// Evaluates every network: column j of `x` (R × J) through network j into column j of `out` (S × J,
    /// row-major).
    ///
    /// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2 (no FMA: the same bits).
    ///
    /// # Panics
    /// If `x` or `out` has another length (an internal contract).
    pub(crate) fn predict(
        &self,
        x: ArrayView2<'_, f64>,
        out: &mut [f64],
        scratch: &mut LaneScratch,
    ) {
        assert_eq!(x.dim(), (self.inputs, self.nets));
        assert_eq!(out.len(), self.outputs * self.nets);
        let (r, groups) = (self.inputs, self.nets.div_ceil(LANES));
        // Lanes beyond the last network keep whatever they held: their outputs are never stored, and lanes
        // do not mix, so they need no clearing.
        scratch.inputs.resize(groups * r * LANES, 0.0);
        scratch.activations.resize(self.neurons * LANES, 0.0);
        // The inputs, lane-interleaved per group.
        match x.as_slice() {
            Some(rows) => {
                for (t, row) in rows.chunks_exact(self.nets).enumerate() {
                    for (g, lanes) in row.chunks(LANES).enumerate() {
                        let at = (g * r + t) * LANES;
                        let dst = &mut scratch.inputs[at..at + lanes.len()];
                        // A fixed-size copy is a register move; a variable-size one a call.
                        match (
                            <&mut [f64; LANES]>::try_from(&mut *dst),
                            <&[f64; LANES]>::try_from(lanes),
                        ) {
                            (Ok(d), Ok(v)) => *d = *v,
                            _ => dst.copy_from_slice(lanes),
                        }
                    }
                }
            }
            None => {
                for (j, col) in x.columns().into_iter().enumerate() {
                    let (g, l) = (j / LANES, j % LANES);
                    let lane = scratch.inputs[g * r * LANES..(g + 1) * r * LANES].iter_mut();
                    for (d, v) in lane.skip(l).step_by(LANES).zip(col) {
                        *d = *v;
                    }
                }
            }
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above), the only requirement of `predict_avx2`.
            unsafe { self.predict_avx2(out, scratch) };
            return;
        }
        self.predict_portable(out, scratch);
    }

    /// [`LanePack::predict_portable`] compiled for AVX2 (but not FMA, which would change the rounding).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn predict_avx2(&self, out: &mut [f64], scratch: &mut LaneScratch) {
        self.predict_portable(out, scratch);
    }

    /// [`LanePack::predict`] for any target; always inlined, so that each caller compiles it for its own
    /// features. `scratch` holds the interleaved inputs, and room for the activations.
    #[inline(always)]
    fn predict_portable(&self, out: &mut [f64], scratch: &mut LaneScratch) {
        let (j_count, r, s, m) = (self.nets, self.inputs, self.outputs, self.neurons);
        let blocks = m / NEURON_BLOCK;
        let block_len = r * NEURON_BLOCK * LANES;
        for g in 0..j_count.div_ceil(LANES) {
            let xs = &scratch.inputs[g * r * LANES..(g + 1) * r * LANES];
            let act = &mut scratch.activations[..m * LANES];
            let centres = &self.centres[g * blocks * block_len..(g + 1) * blocks * block_len];
            for (cb, ab) in centres
                .chunks_exact(block_len)
                .zip(act.chunks_exact_mut(NEURON_BLOCK * LANES))
            {
                block_distances(xs, cb, ab);
            }
            let widths = &self.widths[g * LANES..(g + 1) * LANES];
            for a in act.chunks_exact_mut(LANES) {
                for (v, w) in a.iter_mut().zip(widths) {
                    let n = v.sqrt() * w;
                    *v = exp_neg(-(n * n));
                }
            }
            let act = &scratch.activations[..m * LANES];
            let lanes = LANES.min(j_count - g * LANES);
            let blocks_out = s.div_ceil(OUTPUT_BLOCK);
            let block_w = m * OUTPUT_BLOCK * LANES;
            let weights = &self.weights[g * blocks_out * block_w..(g + 1) * blocks_out * block_w];
            let bias = &self.bias[g * blocks_out * OUTPUT_BLOCK * LANES..];
            for (ob, (w, b)) in weights
                .chunks_exact(block_w)
                .zip(bias.chunks_exact(OUTPUT_BLOCK * LANES))
                .enumerate()
            {
                let mut y = [[0.0; LANES]; OUTPUT_BLOCK];
                for (yq, bq) in y.iter_mut().zip(b.chunks_exact(LANES)) {
                    yq.copy_from_slice(bq);
                }
                for (wk, ak) in w
                    .chunks_exact(OUTPUT_BLOCK * LANES)
                    .zip(act.chunks_exact(LANES))
                {
                    let Ok(ak) = <&[f64; LANES]>::try_from(ak) else {
                        continue;
                    };
                    for (yq, wq) in y.iter_mut().zip(wk.chunks_exact(LANES)) {
                        if let Ok(wq) = <&[f64; LANES]>::try_from(wq) {
                            for l in 0..LANES {
                                yq[l] += ak[l] * wq[l];
                            }
                        }
                    }
                }
                for (q, yq) in y.iter().enumerate() {
                    let o = ob * OUTPUT_BLOCK + q;
                    if o >= s {
                        break;
                    }
                    // Fixed-size stores keep `y` in registers; only the last group can be partial.
                    let at = o * j_count + g * LANES;
                    let dst = &mut out[at..at + lanes];
                    match <&mut [f64; LANES]>::try_from(&mut *dst) {
                        Ok(full) => *full = *yq,
                        Err(_) => dst.iter_mut().zip(yq).for_each(|(d, v)| *d = *v),
                    }
                }
            }
        }
    }
}

/// Squared distances from the lane inputs `xs` (`[input][lane]`) to one block of centres (`[input][neuron in
/// block][lane]`) into `out` (`[neuron in block][lane]`), each summed over the inputs in order.
#[inline(always)]
fn block_distances(xs: &[f64], centres: &[f64], out: &mut [f64]) {
    let mut acc = [[0.0; LANES]; NEURON_BLOCK];
    for (xt, ct) in xs
        .chunks_exact(LANES)
        .zip(centres.chunks_exact(NEURON_BLOCK * LANES))
    {
        let Ok(xt) = <&[f64; LANES]>::try_from(xt) else {
            continue;
        };
        for (acc_k, ck) in acc.iter_mut().zip(ct.chunks_exact(LANES)) {
            if let Ok(ck) = <&[f64; LANES]>::try_from(ck) {
                for l in 0..LANES {
                    let d = xt[l] - ck[l];
                    acc_k[l] += d * d;
                }
            }
        }
    }
    for (o, acc_k) in out.chunks_exact_mut(LANES).zip(&acc) {
        o.copy_from_slice(acc_k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    /// Seven networks (a full lane group and a partial one) with 3, 7 and 11 neurons (one, two and three
    /// neuron blocks, each partly padding).
    fn nets() -> Vec<RbfNetwork> {
        (0..7)
            .map(|j| {
                let x =
                    Array2::from_shape_fn((12, 9), |(q, t)| ((q * 9 + t + j) as f64 * 0.37).sin());
                let y = Array2::from_shape_fn((12, 6), |(q, o)| {
                    ((q * 6 + o) as f64 * 0.71 + j as f64).cos()
                });
                RbfNetwork::params(1.5 + 0.1 * j as f64)
                    .max_neurons([3, 7, 11][j % 3])
                    .fit(x.view(), y.view())
                    .unwrap()
            })
            .collect()
    }

    #[test]
    fn pack_agrees_with_each_network_and_the_avx2_build_with_the_portable_one() {
        let nets = nets();
        let pack = LanePack::new(&nets).unwrap();
        let x = Array2::from_shape_fn((9, 7), |(t, j)| ((t + 3 * j) as f64 * 0.23).cos());
        let mut out = vec![0.0; 6 * 7];
        let mut scratch = LaneScratch::default();
        pack.predict(x.view(), &mut out, &mut scratch);
        for (j, net) in nets.iter().enumerate() {
            let xj = x.column(j).to_owned().insert_axis(ndarray::Axis(0));
            let yj = net.predict(xj.view()).unwrap();
            let scale = net
                .bias()
                .iter()
                .chain(net.weights().iter())
                .map(|v| v.abs())
                .sum::<f64>();
            for o in 0..6 {
                let d = (out[o * 7 + j] - yj[[0, o]]).abs();
                assert!(
                    d <= 256.0 * f64::EPSILON * scale,
                    "net {j}, output {o}: off by {d}"
                );
            }
        }
        // The same inputs through the baseline build: the same bits.
        let mut portable = vec![0.0; 6 * 7];
        pack.predict(x.view(), &mut portable, &mut scratch);
        pack.predict_portable(&mut portable, &mut scratch);
        assert_eq!(out, portable);
        // A column-major input is gathered the other way, into the same lanes.
        let mut from_columns = vec![0.0; 6 * 7];
        pack.predict(
            x.t().as_standard_layout().t(),
            &mut from_columns,
            &mut scratch,
        );
        assert_eq!(out, from_columns);
    }

    #[test]
    fn networks_without_neurons_output_their_bias() {
        // No network has a neuron: the pack still has one (padding) block, and outputs the biases exactly.
        let nets: Vec<RbfNetwork> = (0..5)
            .map(|j| {
                let bias = ndarray::Array1::from_shape_fn(3, |o| (j * 3 + o) as f64 - 4.5);
                RbfNetwork::constant(2, bias, 1.0).unwrap()
            })
            .collect();
        let pack = LanePack::new(&nets).unwrap();
        let x = Array2::from_shape_fn((2, 5), |(t, j)| (t * 5 + j) as f64);
        let mut out = vec![f64::NAN; 3 * 5];
        pack.predict(x.view(), &mut out, &mut LaneScratch::default());
        for (j, net) in nets.iter().enumerate() {
            for o in 0..3 {
                assert_eq!(out[o * 5 + j], net.bias()[o]);
            }
        }
    }

    #[test]
    fn networks_of_other_shapes_are_not_packed() {
        let mut nets = nets();
        assert!(LanePack::new(&[]).is_none());
        let x = Array2::from_shape_fn((5, 4), |(q, t)| (q + t) as f64);
        nets.push(RbfNetwork::params(1.0).fit(x.view(), x.view()).unwrap());
        assert!(LanePack::new(&nets).is_none());
    }
}
