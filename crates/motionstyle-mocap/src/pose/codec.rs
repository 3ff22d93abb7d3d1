//! Encoding clips into feature matrices and decoding them back.

use std::ops::Range;

use ndarray::{Array2, ArrayView2};

use super::branch::{canonicalise, make_continuous};
use super::heading::{heading_of, turn_in_frame};
use super::{Coding, Encoded, Placement, PoseEncoder};
use crate::rotation::{
    EulerOrder, Mat3, Quat, axis_matrix, euler_to_matrix, mat_mul, mat_vec, matrix_to_euler,
};
use crate::{Clip, MocapError, Result};

/// Rotation vectors are learned in degrees, like the Euler channels they stand beside.
const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

/// Buffers of [`PoseEncoder::encode_into`] and [`PoseEncoder::decode_into`], kept from call to call so that
/// encoding or decoding ranges no longer than those before allocates nothing (a live stream's cycles).
#[derive(Clone, Debug, Default)]
pub struct CodecScratch {
    /// One entry per learned joint, as [`PoseEncoder::encode_into`] last made them.
    tracks: Vec<JointTrack>,
    /// The body's translation on each frame of the range.
    translation: Vec<[f64; 3]>,
    /// One joint's Euler track at a time.
    track: Vec<[f64; 3]>,
}

/// How one learned joint is encoded over a clip: what could be computed from the whole clip once, or what each
/// range needs to compute its part.
#[derive(Clone, Debug)]
enum JointTrack {
    /// A three-axis joint other than the body: continuous, canonical Euler triples, one per frame of the clip.
    Euler {
        track: Vec<[f64; 3]>,
        learned: [bool; 3],
    },
    /// The body joint as Euler angles: its track is turned by each range's heading before it is made continuous.
    BodyEuler {
        order: EulerOrder,
        columns: [usize; 3],
        learned: [bool; 3],
        reference: [f64; 3],
        allow_alternative: bool,
    },
    /// A three-axis joint as a rotation vector, computed per frame (the body joint's turned by the heading).
    RotationVector {
        order: EulerOrder,
        columns: [usize; 3],
        mean: Quat,
    },
    /// Unwrapped angles moved to the training reference, one track per learned column.
    Angles(Vec<Vec<f64>>),
}

impl PoseEncoder {
    /// Encodes frames `frames` (end exclusive) of `clip`.
    ///
    /// Angles are made continuous over the whole clip before the range is cut, so every cycle of a take gets the
    /// take's branch. With heading normalisation, the heading is the direction of the body's horizontal travel from
    /// the range's first to its last frame (0 when it does not travel), and both the displacement and the body
    /// joint's rotation are turned by minus the heading.
    ///
    /// Output shapes: `pose` is frames × [`PoseEncoder::n_pose_features`], `displacement` is frames × 3. To encode
    /// several ranges of one clip (the gait cycles of a take), [`PoseEncoder::encode_ranges`] does the whole-clip
    /// work once.
    ///
    /// # Errors
    /// [`MocapError::SkeletonMismatch`] when the clip's skeleton layout differs from the training one;
    /// [`MocapError::InvalidParameter`] (`frames`) for an empty range or one that reaches past the clip;
    /// [`MocapError::NonFinite`] for a NaN or infinite value in the clip; [`PoseEncoder::validate`]'s errors for a damaged encoder (read from a file).
    pub fn encode(&self, clip: &Clip, frames: Range<usize>) -> Result<Encoded> {
        let mut out = Encoded::default();
        self.encode_into(clip, frames, &mut CodecScratch::default(), &mut out)?;
        Ok(out)
    }

    /// [`PoseEncoder::encode`] into `out`, with the buffers of `scratch`: the same encoding to the bit, and no
    /// allocation once `scratch` and `out` have held a range of the clip's length (`out` may be
    /// [`Encoded::default`] at first).
    ///
    /// # Errors
    /// As [`PoseEncoder::encode`]; `out` is unspecified after an error.
    pub fn encode_into(
        &self,
        clip: &Clip,
        frames: Range<usize>,
        scratch: &mut CodecScratch,
        out: &mut Encoded,
    ) -> Result<()> {
        self.check_clip(clip, std::slice::from_ref(&frames))?;
        self.joint_tracks_into(clip, &mut scratch.tracks);
        let CodecScratch {
            tracks,
            translation,
            track,
        } = scratch;
        self.encode_range_into(clip, frames, tracks, translation, track, out);
        Ok(())
    }

    /// Encodes several frame ranges of one clip, each exactly as [`PoseEncoder::encode`] would, in their order.
    ///
    /// The work that depends on the whole clip (checks, continuous and canonical angle tracks of every joint but the
    /// body, whose track depends on each range's heading) is done once, so encoding a take's cycles costs about one
    /// pass over the take plus one per range.
    ///
    /// # Errors
    /// As [`PoseEncoder::encode`], for the first range at fault.
    pub fn encode_ranges(&self, clip: &Clip, ranges: &[Range<usize>]) -> Result<Vec<Encoded>> {
        self.check_clip(clip, ranges)?;
        let tracks = self.joint_tracks(clip);
        Ok(ranges
            .iter()
            .map(|frames| self.encode_range(clip, frames.clone(), &tracks))
            .collect())
    }

    /// The whole clip and each of `ranges`, encoded as [`PoseEncoder::encode`] would encode them, with the whole-clip
    /// work done once: what a translation needs (the cycles to translate, the take to rebuild).
    ///
    /// # Errors
    /// As [`PoseEncoder::encode`].
    pub fn encode_whole_and_ranges(
        &self,
        clip: &Clip,
        ranges: &[Range<usize>],
    ) -> Result<(Encoded, Vec<Encoded>)> {
        self.check_clip(clip, ranges)?;
        if clip.frames() == 0 {
            return Err(MocapError::InvalidParameter {
                name: "frames",
                reason: "a clip without frames has nothing to encode".into(),
            });
        }
        let tracks = self.joint_tracks(clip);
        let whole = self.encode_range(clip, 0..clip.frames(), &tracks);
        let parts = ranges
            .iter()
            .map(|frames| self.encode_range(clip, frames.clone(), &tracks))
            .collect();
        Ok((whole, parts))
    }

    /// The checks of [`PoseEncoder::encode_ranges`]: the encoder, the clip's layout, the ranges, finite values.
    fn check_clip(&self, clip: &Clip, ranges: &[Range<usize>]) -> Result<()> {
        // A deserialised encoder may be inconsistent: an error here, not an index out of bounds below.
        self.validate()?;
        if !clip.skeleton().same_layout(&self.skeleton) {
            return Err(MocapError::SkeletonMismatch {
                what: "the clip to encode",
                expected: "the training skeleton",
            });
        }
        if let Some(frames) = ranges
            .iter()
            .find(|r| r.start >= r.end || r.end > clip.frames())
        {
            return Err(MocapError::InvalidParameter {
                name: "frames",
                reason: format!(
                    "frames {}..{} of a {}-frame clip: the range must be non-empty and inside the clip",
                    frames.start,
                    frames.end,
                    clip.frames()
                ),
            });
        }
        if let Some((frame, channel)) = crate::skeleton::first_non_finite(clip.motion()) {
            return Err(MocapError::NonFinite { frame, channel });
        }
        Ok(())
    }

    /// One entry per learned joint: the tracks that do not depend on the range computed once (continuous, canonical
    /// Euler triples of a three-axis joint other than the body; the shifted unwrapped angles of a joint of single
    /// angles), and what the others need per range.
    fn joint_tracks(&self, clip: &Clip) -> Vec<JointTrack> {
        let mut tracks = Vec::new();
        self.joint_tracks_into(clip, &mut tracks);
        tracks
    }

    /// [`Self::joint_tracks`] into `tracks`, reusing the buffers of the entries it holds (those of an earlier call
    /// for this encoder are the same kinds in the same order).
    fn joint_tracks_into(&self, clip: &Clip, tracks: &mut Vec<JointTrack>) {
        let m = clip.motion();
        tracks.resize_with(self.joints.len(), || JointTrack::Angles(Vec::new()));
        for (lj, slot) in self.joints.iter().zip(tracks.iter_mut()) {
            let old = std::mem::replace(slot, JointTrack::Angles(Vec::new()));
            *slot = match &lj.coding {
                Coding::Euler {
                    order,
                    columns,
                    learned,
                    reference,
                    allow_alternative,
                } if lj.is_body => JointTrack::BodyEuler {
                    order: *order,
                    columns: *columns,
                    learned: *learned,
                    reference: *reference,
                    allow_alternative: *allow_alternative,
                },
                Coding::Euler {
                    order,
                    columns,
                    learned,
                    reference,
                    allow_alternative,
                } => {
                    let mut track = match old {
                        JointTrack::Euler { track, .. } => track,
                        _ => Vec::new(),
                    };
                    whole_track_into(clip, columns, None, &mut track);
                    make_continuous(*order, &mut track, *allow_alternative);
                    canonicalise(&mut track, *reference, *allow_alternative);
                    JointTrack::Euler {
                        track,
                        learned: *learned,
                    }
                }
                Coding::RotationVector {
                    order,
                    columns,
                    mean,
                    ..
                } => JointTrack::RotationVector {
                    order: *order,
                    columns: *columns,
                    mean: *mean,
                },
                Coding::Angles { columns, reference } => {
                    let mut angle_tracks = match old {
                        JointTrack::Angles(v) => v,
                        _ => Vec::new(),
                    };
                    angle_tracks.resize_with(columns.len(), Vec::new);
                    for ((track, &c), &reference) in
                        angle_tracks.iter_mut().zip(columns).zip(reference)
                    {
                        track.clear();
                        track.extend(m.column(c).iter().copied());
                        crate::edit::unwrap_degrees(track);
                        let mean = track.iter().sum::<f64>() / track.len() as f64;
                        let shift = ((reference - mean) / 360.0).round() * 360.0;
                        for v in track.iter_mut() {
                            *v += shift;
                        }
                    }
                    JointTrack::Angles(angle_tracks)
                }
            };
        }
    }

    /// One range of a checked clip, with the tracks [`Self::joint_tracks`] made of it.
    fn encode_range(&self, clip: &Clip, frames: Range<usize>, tracks: &[JointTrack]) -> Encoded {
        let mut out = Encoded::default();
        let (mut translation, mut body) = (Vec::new(), Vec::new());
        self.encode_range_into(clip, frames, tracks, &mut translation, &mut body, &mut out);
        out
    }

    /// [`Self::encode_range`] into `out`, with buffers for the body's translation and its Euler track.
    fn encode_range_into(
        &self,
        clip: &Clip,
        frames: Range<usize>,
        tracks: &[JointTrack],
        translation: &mut Vec<[f64; 3]>,
        body: &mut Vec<[f64; 3]>,
        out: &mut Encoded,
    ) {
        let m = clip.motion();
        let n = frames.len();
        let up = self.up.index();
        translation.clear();
        translation.extend(frames.clone().map(|t| self.chain.translation(m.row(t))));
        let start = translation[0];
        let heading_deg = if self.normalise_heading {
            let end = translation[n - 1];
            let scale = start
                .iter()
                .chain(&end)
                .fold(0.0_f64, |s, v| s.max(v.abs()));
            heading_of([0, 1, 2].map(|i| end[i] - start[i]), up, scale)
        } else {
            0.0
        };
        let unturn = axis_matrix(up, -heading_deg);
        let displacement = &mut out.displacement;
        zeroed(displacement, (n, 3));
        for (mut row, t) in displacement.rows_mut().into_iter().zip(translation.iter()) {
            let d = mat_vec(&unturn, [0, 1, 2].map(|i| t[i] - start[i]));
            for i in 0..3 {
                row[i] = d[i];
            }
        }
        let body_turn = turn_in_frame(&self.chain.body_parent_rotation(), up, -heading_deg);
        let pose = &mut out.pose;
        zeroed(pose, (n, self.pose_names.len()));
        let copy_learned =
            |pose: &mut Array2<f64>, f: usize, track: &[[f64; 3]], learned: &[bool; 3]| {
                for (k, i) in (0..3).filter(|&i| learned[i]).enumerate() {
                    for (r, t) in frames.clone().enumerate() {
                        pose[[r, f + k]] = track[t][i];
                    }
                }
            };
        for (lj, track) in self.joints.iter().zip(tracks) {
            let f = lj.first_feature;
            match track {
                JointTrack::Euler { track, learned } => copy_learned(pose, f, track, learned),
                JointTrack::BodyEuler {
                    order,
                    columns,
                    learned,
                    reference,
                    allow_alternative,
                } => {
                    whole_track_into(clip, columns, Some((*order, &body_turn)), body);
                    make_continuous(*order, body, *allow_alternative);
                    canonicalise(body, *reference, *allow_alternative);
                    copy_learned(pose, f, body, learned);
                }
                JointTrack::RotationVector {
                    order,
                    columns,
                    mean,
                } => {
                    let inv_mean = mean.conjugate();
                    for (r, t) in frames.clone().enumerate() {
                        let row = m.row(t);
                        let mut rot = euler_to_matrix(*order, columns.map(|c| row[c]));
                        if lj.is_body {
                            rot = mat_mul(&body_turn, &rot);
                        }
                        let v = (inv_mean * Quat::from_matrix(&rot)).to_rotation_vector();
                        for i in 0..3 {
                            pose[[r, f + i]] = v[i] * DEG_PER_RAD;
                        }
                    }
                }
                JointTrack::Angles(angle_tracks) => {
                    for (k, track) in angle_tracks.iter().enumerate() {
                        for (r, t) in frames.clone().enumerate() {
                            pose[[r, f + k]] = track[t];
                        }
                    }
                }
            }
        }
        out.placement = Placement {
            heading_deg,
            start,
            frame_time: clip.frame_time(),
        };
        out.pose_names = std::sync::Arc::clone(&self.pose_names);
    }

    /// Decodes feature matrices back into a clip with the training skeleton.
    ///
    /// `pose` is frames × [`PoseEncoder::n_pose_features`], `displacement` frames × 3 (both as [`Encoded`] holds
    /// them); `placement` turns the body to its heading and puts it at its start (use [`Encoded::placement`] to
    /// invert an encoding, or another heading and start to place the motion elsewhere). Channels that are not learned
    /// get their training value (constant channels) or training mean (dropped joints: their mean rotation); learned
    /// rotations are written in each joint's own Euler order, continuous in time.
    ///
    /// # Errors
    /// [`MocapError::ChannelMismatch`] when `pose` or `displacement` has the wrong number of columns;
    /// [`MocapError::InvalidParameter`] (`displacement`) when the row counts differ, (`pose`) when there is no row,
    /// (`placement`) for a non-finite placement; [`MocapError::NonFinite`] for a NaN or infinite feature (its
    /// `channel` counts pose columns first, then displacement columns); [`PoseEncoder::validate`]'s errors for a
    /// damaged encoder (read from a file).
    pub fn decode(
        &self,
        pose: ArrayView2<'_, f64>,
        displacement: ArrayView2<'_, f64>,
        placement: &Placement,
    ) -> Result<Clip> {
        let mut motion = Array2::zeros((0, 0));
        let mut scratch = CodecScratch::default();
        self.decode_into(pose, displacement, placement, &mut scratch, &mut motion)?;
        Clip::with_finite_values(self.skeleton.clone(), placement.frame_time, motion)
    }

    /// [`PoseEncoder::decode`]'s motion (frames × the training skeleton's channels) into `motion`, with the
    /// buffers of `scratch`: the same values to the bit, and no allocation once `motion` and `scratch` have held
    /// as many frames.
    ///
    /// # Errors
    /// As [`PoseEncoder::decode`], and [`MocapError::NonFinite`] for a decoded value that is not finite (a
    /// displacement so large that placing it overflows); `motion` is unspecified after an error.
    pub fn decode_into(
        &self,
        pose: ArrayView2<'_, f64>,
        displacement: ArrayView2<'_, f64>,
        placement: &Placement,
        scratch: &mut CodecScratch,
        motion: &mut Array2<f64>,
    ) -> Result<()> {
        self.validate()?;
        let np = self.pose_names.len();
        if pose.ncols() != np {
            return Err(MocapError::ChannelMismatch {
                expected: np,
                got: pose.ncols(),
            });
        }
        if displacement.ncols() != 3 {
            return Err(MocapError::ChannelMismatch {
                expected: 3,
                got: displacement.ncols(),
            });
        }
        let n = pose.nrows();
        if displacement.nrows() != n {
            return Err(MocapError::InvalidParameter {
                name: "displacement",
                reason: format!("{} rows, but pose has {n}", displacement.nrows()),
            });
        }
        if n == 0 {
            return Err(MocapError::InvalidParameter {
                name: "pose",
                reason: "no frame to decode".into(),
            });
        }
        if let Some((frame, channel)) = crate::skeleton::first_non_finite(pose) {
            return Err(MocapError::NonFinite { frame, channel });
        }
        if let Some((frame, c)) = crate::skeleton::first_non_finite(displacement) {
            return Err(MocapError::NonFinite {
                frame,
                channel: np + c,
            });
        }
        if !(placement.heading_deg.is_finite() && placement.start.iter().all(|v| v.is_finite())) {
            return Err(MocapError::InvalidParameter {
                name: "placement",
                reason: format!("non-finite heading or start: {placement:?}"),
            });
        }
        let up = self.up.index();
        let heading_deg = if self.normalise_heading {
            placement.heading_deg
        } else {
            0.0
        };
        let body_turn = turn_in_frame(&self.chain.body_parent_rotation(), up, heading_deg);
        // Every frame starts as the written-back values, copied row by row (the indexed fill was a measurable
        // share of a stream's decoding).
        let channels = self.skeleton.num_channels();
        let mut values = std::mem::take(motion).into_raw_vec_and_offset().0;
        values.clear();
        values.reserve(n * channels);
        for _ in 0..n {
            values.extend_from_slice(&self.write_back);
        }
        *motion = Array2::from_shape_vec((n, channels), values).map_err(|e| {
            MocapError::InvalidParameter {
                name: "pose",
                reason: e.to_string(),
            }
        })?;
        // One joint's Euler track at a time, in one buffer.
        let track = &mut scratch.track;
        for lj in &self.joints {
            let f = lj.first_feature;
            track.clear();
            match &lj.coding {
                Coding::Euler {
                    order,
                    columns,
                    learned,
                    ..
                } => {
                    // Each angle's source, learned features in order: a feature column or the written-back
                    // value. Resolved once per joint (the per-frame `[0, 1, 2].map` with its counter was not
                    // inlined).
                    let mut next = f;
                    let source = [0, 1, 2].map(|i| {
                        if learned[i] {
                            next += 1;
                            Ok(next - 1)
                        } else {
                            Err(self.write_back[columns[i]])
                        }
                    });
                    let value = |r: usize, i: usize| match source[i] {
                        Ok(k) => pose[[r, k]],
                        Err(v) => v,
                    };
                    track.extend((0..n).map(|r| [value(r, 0), value(r, 1), value(r, 2)]));
                    if lj.is_body {
                        for e in track.iter_mut() {
                            *e = matrix_to_euler(
                                *order,
                                &mat_mul(&body_turn, &euler_to_matrix(*order, *e)),
                            );
                        }
                        make_continuous(*order, track, true);
                    }
                    write_track(motion, columns, track);
                }
                Coding::RotationVector {
                    order,
                    columns,
                    mean,
                    reference,
                } => {
                    track.extend((0..n).map(|r| {
                        let v = [0, 1, 2].map(|i| pose[[r, f + i]] / DEG_PER_RAD);
                        let mut rot = (*mean * Quat::from_rotation_vector(v)).to_matrix();
                        if lj.is_body {
                            rot = mat_mul(&body_turn, &rot);
                        }
                        matrix_to_euler(*order, &rot)
                    }));
                    make_continuous(*order, track, true);
                    if !lj.is_body {
                        canonicalise(track, *reference, true);
                    }
                    write_track(motion, columns, track);
                }
                Coding::Angles { columns, .. } => {
                    for (i, &c) in columns.iter().enumerate() {
                        motion.column_mut(c).assign(&pose.column(f + i));
                    }
                }
            }
        }
        let turn = axis_matrix(up, heading_deg);
        for (mut row, d) in motion.rows_mut().into_iter().zip(displacement.rows()) {
            let w = mat_vec(&turn, [d[0], d[1], d[2]]);
            let t = [0, 1, 2].map(|i| placement.start[i] + w[i]);
            if let Some(slice) = row.as_slice_mut() {
                self.chain.set_translation(slice, t);
            }
        }
        match crate::skeleton::first_non_finite(motion.view()) {
            Some((frame, channel)) => Err(MocapError::NonFinite { frame, channel }),
            None => Ok(()),
        }
    }
}

/// A three-axis joint's Euler triples over the whole clip, read from its rotation `columns` (validated to be the
/// joint's, in its order); the body joint's turned (`body`: its order and the turn) first.
/// The track goes into `track`, replacing what it held.
fn whole_track_into(
    clip: &Clip,
    columns: &[usize; 3],
    body: Option<(EulerOrder, &Mat3)>,
    track: &mut Vec<[f64; 3]>,
) {
    let m = clip.motion();
    let read = |t: usize| [m[[t, columns[0]]], m[[t, columns[1]]], m[[t, columns[2]]]];
    track.clear();
    match body {
        None => track.extend((0..m.nrows()).map(read)),
        Some((order, turn)) => track.extend(
            (0..m.nrows())
                .map(|t| matrix_to_euler(order, &mat_mul(turn, &euler_to_matrix(order, read(t))))),
        ),
    }
}

/// `a` as a `shape` array of zeros, in its own storage when that is large enough.
fn zeroed(a: &mut Array2<f64>, shape: (usize, usize)) {
    let mut values = std::mem::take(a).into_raw_vec_and_offset().0;
    if values.capacity() < shape.0 * shape.1 {
        // Fresh zeroed memory is cheaper than writing zeros.
        *a = Array2::zeros(shape);
        return;
    }
    values.clear();
    values.resize(shape.0 * shape.1, 0.0);
    *a = Array2::from_shape_vec(shape, values).unwrap_or_else(|_| Array2::zeros(shape));
}

fn write_track(motion: &mut Array2<f64>, columns: &[usize; 3], track: &[[f64; 3]]) {
    for (r, e) in track.iter().enumerate() {
        for i in 0..3 {
            motion[[r, columns[i]]] = e[i];
        }
    }
}
