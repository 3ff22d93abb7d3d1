//! The check of a deserialised encoder: its tables fit its skeleton, so encoding and decoding cannot index out of
//! bounds or compute with nonsense.

use super::{Coding, PoseEncoder};
use crate::{MocapError, Result};

impl PoseEncoder {
    /// Checks the encoder's invariants, for one read from a file: a finite frame time > 0; one drop flag per
    /// joint; one constant flag and one finite write-back value per channel of the skeleton; a root chain that
    /// starts at the root and goes down parent to child, with finite parent rotations, position columns inside
    /// the skeleton and its translation joint on it; learned joints in skeleton order whose channel columns
    /// belong to the joint, whose references (and mean rotations) are finite, and whose features follow one
    /// another and add up to the pose feature names.
    ///
    /// [`PoseEncoder::encode`] and [`PoseEncoder::decode`] run it first, so a damaged encoder is an error there,
    /// never a panic. Once it has passed, later calls return at once (an encoder cannot change).
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] whose name is the field at fault (`frame_time`, `dropped`, `constant`,
    /// `write_back`, `chain`, `joints`, `pose_names`) and whose reason says what is wrong.
    pub fn validate(&self) -> Result<()> {
        if self.checked.0.get().is_some() {
            return Ok(());
        }
        self.check_invariants()?;
        let _ = self.checked.0.set(());
        Ok(())
    }

    /// The checks of [`PoseEncoder::validate`], every time.
    fn check_invariants(&self) -> Result<()> {
        let bad =
            |name: &'static str, reason: String| Err(MocapError::InvalidParameter { name, reason });
        let sk = &self.skeleton;
        let (nj, nc) = (sk.len(), sk.num_channels());
        if !(self.frame_time.is_finite() && self.frame_time > 0.0) {
            return bad(
                "frame_time",
                format!("{} is not a positive number of seconds", self.frame_time),
            );
        }
        if self.dropped.len() != nj {
            return bad(
                "dropped",
                format!("{} flags, the skeleton has {nj} joints", self.dropped.len()),
            );
        }
        if self.constant.len() != nc {
            return bad(
                "constant",
                format!(
                    "{} flags, the skeleton has {nc} channels",
                    self.constant.len()
                ),
            );
        }
        if self.write_back.len() != nc {
            return bad(
                "write_back",
                format!(
                    "{} values, the skeleton has {nc} channels",
                    self.write_back.len()
                ),
            );
        }
        if let Some(c) = self.write_back.iter().position(|v| !v.is_finite()) {
            return bad("write_back", format!("value {c} is {}", self.write_back[c]));
        }
        self.validate_chain()?;
        let mut feature = 0;
        for (i, lj) in self.joints.iter().enumerate() {
            let at = |reason: String| bad("joints", format!("learned joint {i}: {reason}"));
            if lj.joint >= nj {
                return at(format!("joint {} of a {nj}-joint skeleton", lj.joint));
            }
            if i > 0 && lj.joint <= self.joints[i - 1].joint {
                return at("joints are not in skeleton order".into());
            }
            if lj.is_body && !(self.normalise_heading && lj.joint == self.chain.body()) {
                return at(
                    "marked as the body joint, but it is not the heading-normalised body".into(),
                );
            }
            if lj.first_feature != feature {
                return at(format!(
                    "first feature {}, expected {feature}",
                    lj.first_feature
                ));
            }
            let own = sk.channel_range(lj.joint);
            let order = sk.joint(lj.joint).rotation_order();
            let (columns, references, features): (&[usize], &[f64], usize) = match &lj.coding {
                Coding::Euler {
                    columns,
                    learned,
                    reference,
                    ..
                } => (columns, reference, learned.iter().filter(|&&l| l).count()),
                Coding::RotationVector {
                    columns,
                    reference,
                    mean,
                    ..
                } => {
                    let q = [mean.w, mean.x, mean.y, mean.z];
                    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if !(norm - 1.0).abs().le(&1e-6) {
                        return at(format!("mean rotation {q:?} is not a unit quaternion"));
                    }
                    (columns, reference, 3)
                }
                Coding::Angles { columns, reference } => {
                    if columns.len() != reference.len() {
                        return at(format!(
                            "{} columns, {} references",
                            columns.len(),
                            reference.len()
                        ));
                    }
                    (columns, reference, columns.len())
                }
            };
            let three_axes = match &lj.coding {
                Coding::Euler { order: o, .. } | Coding::RotationVector { order: o, .. } => {
                    Some(*o)
                }
                Coding::Angles { .. } => None,
            };
            if let Some(coded) = three_axes {
                let Some(own_order) = order else {
                    return at(format!(
                        "`{}` has no three rotation channels",
                        sk.joint(lj.joint).name
                    ));
                };
                // Encoding reads a three-axis joint's angles from these columns and decoding writes them back,
                // each in the coded order: they must be the joint's own rotation channels, in its order.
                let rotation = sk.rotation_columns(lj.joint);
                if columns != rotation.as_slice() || coded != own_order {
                    return at(format!(
                        "columns {columns:?} in order {coded:?}, but the joint's rotation channels are \
                         {rotation:?} in order {own_order:?}"
                    ));
                }
            }
            if features == 0 {
                return at("learns no feature".into());
            }
            if let Some(c) = columns.iter().find(|c| !own.contains(c)) {
                return at(format!(
                    "column {c} is not one of the joint's channels {own:?}"
                ));
            }
            if references.iter().any(|v| !v.is_finite()) {
                return at(format!("non-finite reference {references:?}"));
            }
            feature += features;
        }
        if feature != self.pose_names.len() {
            return bad(
                "pose_names",
                format!(
                    "{} names, the learned joints have {feature} features",
                    self.pose_names.len()
                ),
            );
        }
        if self.normalise_heading && sk.joint(self.chain.body()).rotation_order().is_none() {
            return bad(
                "chain",
                "the body joint has no three rotation channels to turn to the heading".into(),
            );
        }
        Ok(())
    }

    fn validate_chain(&self) -> Result<()> {
        let bad = |reason: String| {
            Err(MocapError::InvalidParameter {
                name: "chain",
                reason,
            })
        };
        let ch = &self.chain;
        let (nj, nc) = (self.skeleton.len(), self.skeleton.num_channels());
        if ch.joints.first() != Some(&0) {
            return bad("the root chain does not start at the root joint".into());
        }
        for w in ch.joints.windows(2) {
            if w[1] >= nj || self.skeleton.joint(w[1]).parent != Some(w[0]) {
                return bad(format!(
                    "joint {} does not follow its parent {} in the root chain",
                    w[1], w[0]
                ));
            }
        }
        let n = ch.joints.len();
        if ch.parent_rotation.len() != n || ch.position_columns.len() != n {
            return bad(format!(
                "{} parent rotations and {} position-column triples for {n} chain joints",
                ch.parent_rotation.len(),
                ch.position_columns.len()
            ));
        }
        if ch
            .parent_rotation
            .iter()
            .flatten()
            .flatten()
            .any(|v| !v.is_finite())
        {
            return bad("a parent rotation is not finite".into());
        }
        if let Some(c) = ch
            .position_columns
            .iter()
            .flatten()
            .flatten()
            .find(|&&c| c >= nc)
        {
            return bad(format!("position column {c} of a {nc}-channel skeleton"));
        }
        if let Some(k) = ch.translation_joint.filter(|&k| k >= n) {
            return bad(format!("translation joint {k} of a {n}-joint chain"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use ndarray::Array2;
    use serde_json::{Value, json};

    use super::*;
    use crate::pose::{PoseEncoderParams, Representation};
    use crate::{ChannelKind::*, Clip, Joint, Skeleton};

    fn clip() -> Clip {
        let joint = |name: &str, parent, channels| Joint {
            name: name.into(),
            parent,
            offset: [0.0, 10.0, 0.0],
            channels,
            end_site: None,
        };
        let skeleton = Skeleton::new(vec![
            joint(
                "Hips",
                None,
                vec![
                    XPosition, YPosition, ZPosition, ZRotation, XRotation, YRotation,
                ],
            ),
            joint("Spine", Some(0), vec![ZRotation, XRotation, YRotation]),
            joint("Knee", Some(0), vec![XRotation]),
        ])
        .unwrap();
        let motion = Array2::from_shape_fn((30, 10), |(t, c)| {
            let t = t as f64;
            match c {
                1 => 90.0,
                2 => -3.0 * t,
                5 => 180.0,
                6 => 10.0 * (t / 5.0).sin(),
                7 => 80.0,
                9 => 20.0 * (t / 4.0).cos(),
                _ => 0.0,
            }
        });
        Clip::new(skeleton, 1.0 / 30.0, motion).unwrap()
    }

    fn encoders() -> Vec<PoseEncoder> {
        let c = clip();
        [Representation::Euler, Representation::RotationVector]
            .map(|r| {
                PoseEncoderParams::new()
                    .drop(Vec::<String>::new())
                    .representation(r)
                    .fit(&[&c])
                    .unwrap()
            })
            .into()
    }

    /// One damage to an encoder's JSON form.
    type Edit = Box<dyn Fn(&mut Value)>;

    /// The encoder with `edit` applied to its JSON form: the reason of the error its validation gives.
    fn damaged(e: &PoseEncoder, edit: impl FnOnce(&mut Value)) -> (PoseEncoder, String) {
        let mut v = serde_json::to_value(e).unwrap();
        edit(&mut v);
        let e: PoseEncoder = serde_json::from_value(v).unwrap();
        match e.validate() {
            Err(MocapError::InvalidParameter { name, reason }) => {
                let msg = format!("{name}: {reason}");
                (e, msg)
            }
            other => panic!("expected an invalid encoder, got {other:?}"),
        }
    }

    #[test]
    fn fitted_encoders_are_valid() {
        for e in encoders() {
            e.validate().unwrap();
        }
    }

    /// Remembering a passed validation is not part of an encoder's value: a checked encoder equals its copy read
    /// back from JSON, which is unchecked and is checked on its own.
    #[test]
    fn a_checked_encoder_equals_its_unchecked_copy() {
        for e in encoders() {
            let read: PoseEncoder =
                serde_json::from_value(serde_json::to_value(&e).unwrap()).unwrap();
            e.validate().unwrap();
            assert!(e.checked.0.get().is_some() && read.checked.0.get().is_none());
            assert_eq!(e, read);
            read.validate().unwrap();
        }
    }

    /// Issue 14: a truncated `write_back` made `decode` index out of bounds.
    #[test]
    fn truncated_write_back_is_an_error_not_a_panic() {
        let c = clip();
        for e in encoders() {
            let enc = e.encode(&c, 0..30).unwrap();
            let (bad, msg) = damaged(&e, |v| {
                v["write_back"].as_array_mut().unwrap().truncate(4);
            });
            assert!(msg.starts_with("write_back: 4 values"), "{msg}");
            let write_back = |r: Result<_>| {
                matches!(
                    r,
                    Err(MocapError::InvalidParameter {
                        name: "write_back",
                        ..
                    })
                )
            };
            assert!(write_back(
                bad.decode(enc.pose.view(), enc.displacement.view(), &enc.placement)
                    .map(|_| ())
            ));
            assert!(write_back(bad.encode(&c, 0..30).map(|_| ())));
        }
    }

    #[test]
    fn damaged_tables_name_their_field() {
        let e = &encoders()[0];
        let cases: Vec<(&str, Edit)> = vec![
            ("frame_time", Box::new(|v| v["frame_time"] = json!(-1.0))),
            ("dropped", Box::new(|v| v["dropped"] = json!([false]))),
            (
                "constant",
                Box::new(|v| {
                    v["constant"].as_array_mut().unwrap().push(json!(true));
                }),
            ),
            ("chain", Box::new(|v| v["chain"]["joints"] = json!([1]))),
            (
                "chain",
                Box::new(|v| v["chain"]["position_columns"][0] = json!([99, null, null])),
            ),
            (
                "chain",
                Box::new(|v| v["chain"]["translation_joint"] = json!(5)),
            ),
            ("joints", Box::new(|v| v["joints"][0]["joint"] = json!(7))),
            (
                "joints",
                Box::new(|v| v["joints"][1]["first_feature"] = json!(0)),
            ),
            (
                "joints",
                Box::new(|v| v["joints"][0]["coding"]["Euler"]["columns"] = json!([3, 4, 9])),
            ),
            (
                "joints",
                Box::new(|v| {
                    let c = &mut v["joints"][0]["coding"]["Euler"]["columns"];
                    let (a, b) = (c[0].clone(), c[1].clone());
                    (c[0], c[1]) = (b, a);
                }),
            ),
            (
                "pose_names",
                Box::new(|v| {
                    v["pose_names"].as_array_mut().unwrap().pop();
                }),
            ),
        ];
        for (field, edit) in cases {
            let (_, msg) = damaged(e, edit);
            assert!(msg.starts_with(field), "{field}: {msg}");
        }
        let rv = &encoders()[1];
        let (_, msg) = damaged(rv, |v| {
            v["joints"][0]["coding"]["RotationVector"]["mean"] =
                json!({"w": 2.0, "x": 0.0, "y": 0.0, "z": 0.0});
        });
        assert!(msg.contains("unit quaternion"), "{msg}");
    }
}
