//! Clips on another skeleton than the model's (issue 18 item 4): retargeted onto the model's skeleton through the
//! canonical humanoid ([`motionstyle_mocap::retarget`]), classified or translated there, and a translation carried
//! back onto the clip's own skeleton.
//!
//! Both skeletons are mapped by name ([`JointMap::auto`]: Bandai, CMU, Mixamo, SMPL and the synthetic walkers'
//! names). The way back is the retarget from the model's skeleton onto the clip's, so the output has the clip's
//! skeleton, joint names, channel order and frame time; the joints of the clip that play no canonical role and
//! lead to none (fingers, a prop) keep the clip's own channels, taken from the input frame each output frame
//! comes from (the nearest in time when the translation changed the timing). The way back does not keep feet
//! planted by itself (the clip's legs have other proportions than the model's), so the output's feet are planted
//! again on the clip's own skeleton ([`plant_feet`]), in the frames where the translation on the model's skeleton
//! has them planted.

use motionstyle_mocap::contact::{ContactParams, foot_contacts, plant_feet};
use motionstyle_mocap::retarget::{HumanJoint, JointMap, Retargeter, detect_up};
use motionstyle_mocap::{Clip, Skeleton};

use crate::model::StyleModel;
use crate::{PipelineError, Result};

/// The two retargets between a clip's skeleton and a model's.
pub(crate) struct Across {
    there: Retargeter,
    back: Retargeter,
    /// The vertical of the model's world and of the clip's (read from the clip, else the model's).
    model_up: usize,
    clip_up: usize,
}

impl Across {
    /// The retargets for `clip`, or `None` when it is on the model's skeleton already. `what` names the clip in
    /// errors.
    ///
    /// # Errors
    /// [`PipelineError::NotRetargetable`] when either skeleton does not map to the canonical humanoid.
    pub(crate) fn new(model: &StyleModel, clip: &Clip, what: &str) -> Result<Option<Self>> {
        let own = clip.skeleton();
        let theirs = model.encoder.skeleton();
        if own.same_layout(theirs) {
            return Ok(None);
        }
        let model_up = model.encoder.up().index();
        let clip_up = detect_up(&[clip]).map_or(model_up, |a| a.index());
        let plan = || -> motionstyle_mocap::Result<Self> {
            let from = JointMap::auto(own)?;
            let to = JointMap::auto(theirs)?;
            Ok(Self {
                there: Retargeter::new(own, &from, theirs, &to)?,
                back: Retargeter::new(theirs, &to, own, &from)?,
                model_up,
                clip_up,
            })
        };
        plan()
            .map(Some)
            .map_err(|source| PipelineError::NotRetargetable {
                what: what.to_owned(),
                source,
            })
    }

    /// The clip on the model's skeleton.
    pub(crate) fn onto_model(&self, clip: &Clip) -> Result<Clip> {
        Ok(self.there.run(clip)?)
    }

    /// Each joint of the model's skeleton that follows a joint of the clip: its canonical role, the clip's joint
    /// and the model's joint.
    pub(crate) fn mapped(&self) -> &[(HumanJoint, String, String)] {
        self.there.mapped()
    }

    /// `out` (a translation on the model's skeleton of [`Self::onto_model`] of `input`) back on `input`'s skeleton,
    /// the joints the retarget does not move keeping `input`'s channels.
    pub(crate) fn back_onto(&self, input: &Clip, out: &Clip) -> Result<Clip> {
        let back = self.plant_like(out, self.back.run(out)?)?;
        let sk = input.skeleton();
        let kept = unmoved_joints(sk, self.back.mapped());
        if kept.iter().all(|&k| !k) {
            return Ok(back);
        }
        let (n_in, n_out) = (input.frames(), back.frames());
        let mut motion = back.motion().to_owned();
        let source = input.motion();
        for (t, mut row) in motion.rows_mut().into_iter().enumerate() {
            // The input frame at the same relative time (the translation keeps a take's start and end).
            let s = if n_out > 1 && n_in > 1 {
                ((t as f64) * (n_in - 1) as f64 / (n_out - 1) as f64).round() as usize
            } else {
                0
            };
            let s = s.min(n_in.saturating_sub(1));
            for (j, _) in kept.iter().enumerate().filter(|(_, k)| **k) {
                for c in sk.channel_range(j) {
                    row[c] = source[[s, c]];
                }
            }
        }
        Ok(back.with_motion(motion)?)
    }
}

impl Across {
    /// `back` (the retarget of `out` onto the clip's skeleton) with its feet planted in the frames where `out`'s
    /// feet are in contact, at `back`'s own foot heights; unchanged when either skeleton has no recognisable feet
    /// or a take too short to find contacts in.
    fn plant_like(&self, out: &Clip, back: Clip) -> Result<Clip> {
        let on_model = foot_contacts(out, &ContactParams::new().up_axis(self.model_up));
        let own = foot_contacts(&back, &ContactParams::new().up_axis(self.clip_up));
        let (Ok(on_model), Ok(mut own)) = (on_model, own) else {
            return Ok(back);
        };
        own.contact = on_model.contact;
        Ok(plant_feet(
            &back,
            self.back.carrier(),
            &own,
            self.clip_up,
            Some(0.1),
        )?)
    }
}

/// The joints of `skeleton` that the retarget onto it leaves at rest: not mapped (by the target names in
/// `mapped`), and no mapped joint below them.
fn unmoved_joints(skeleton: &Skeleton, mapped: &[(HumanJoint, String, String)]) -> Vec<bool> {
    let mut moved: Vec<bool> = skeleton
        .joints()
        .iter()
        .map(|j| mapped.iter().any(|(_, _, name)| *name == j.name))
        .collect();
    // Joints come parents first: walking backwards, a moved joint marks its parent.
    for j in (0..skeleton.len()).rev() {
        if let (true, Some(p)) = (moved[j], skeleton.joint(j).parent) {
            moved[p] = true;
        }
    }
    moved.into_iter().map(|m| !m).collect()
}

impl StyleModel {
    /// How `clip`'s skeleton is mapped onto the model's when it is another one: each joint of the model's skeleton
    /// that follows a joint of the clip, as (canonical role, the clip's joint, the model's joint), in the model's
    /// joint order; `None` when the clip is on the model's skeleton. [`crate::classify_style`] and
    /// [`crate::translate_style`] retarget such a clip this way.
    ///
    /// # Errors
    /// [`PipelineError::NotRetargetable`] when either skeleton does not map to the canonical humanoid.
    pub fn joint_mapping(&self, clip: &Clip) -> Result<Option<Vec<(HumanJoint, String, String)>>> {
        Ok(Across::new(self, clip, "the clip")?.map(|a| a.mapped().to_vec()))
    }
}
