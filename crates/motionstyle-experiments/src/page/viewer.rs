//! The stick-figure viewer's clips: a held-out neutral walk and its translations, as the points forward
//! kinematics gives, walking in place in the body's own frame.

use motionstyle_mocap::Clip;
use motionstyle_mocap::fk::{ForwardKinematics, Point, PointKind};
use motionstyle_mocap::signal::moving_average;
use motionstyle_pipeline::{LabelledClip, StyleModel, StyleModelParams, translate_style};
use serde::Serialize;

use crate::error::Result;

/// An input walk and its translations walking in place, the body's points per frame.
#[derive(Serialize)]
pub struct Viewer {
    /// Parent point of each point (−1 for the body's root).
    parents: Vec<i64>,
    /// Side of each point: 1 left, −1 right, 0 the middle.
    side: Vec<i8>,
    /// The top point and its parent, where the head is drawn.
    head: Option<[usize; 2]>,
    /// The head's radius.
    head_radius: f32,
    /// Frames per second.
    fps: f64,
    /// The clips: the input first.
    clips: Vec<ViewerClip>,
    /// What the translating model was trained on, for the page's text (not in the page's data).
    #[serde(skip)]
    pub(super) trained_on: String,
}

#[derive(Serialize)]
struct ViewerClip {
    name: String,
    /// Per frame, per point: [forward, left, up], rounded to a tenth of the length unit.
    frames: Vec<Vec<[f32; 3]>>,
}

/// The first neutral take and its translations into every style, as side and front views walking in place;
/// the model translating it is trained on every other take, so the page shows a held-out translation.
pub(super) fn viewer(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    neutral: &str,
) -> Result<Option<Viewer>> {
    let Some(input) = takes.iter().find(|t| t.style == neutral) else {
        return Ok(None);
    };
    let others: Vec<LabelledClip> = takes
        .iter()
        .filter(|t| !std::ptr::eq(*t, input))
        .cloned()
        .collect();
    let model = (params.clone().neutral(Some(neutral.to_owned()))).fit(&others)?;
    let mut clips = Vec::new();
    for style in model.translation_styles() {
        clips.push((
            style.to_owned(),
            translate_style(&model, &input.clip, style, 1.0)?,
        ));
    }
    let input = (format!("{neutral} (input)"), input.clip.clone());
    Viewer::new(&model, input, clips, "every other take").map(Some)
}

impl Viewer {
    /// The viewer of an `input` walk (its name and clip) and its `translations` by `model`, each walking in
    /// place in its body's own frame (the model's encoder knows the joint that carries the translation and the
    /// up axis); `trained_on` completes the page's sentence "translated by a model trained on ...".
    ///
    /// # Errors
    /// Forward kinematics of a translation whose motion does not fit the input's skeleton.
    pub fn new(
        model: &StyleModel,
        input: (String, Clip),
        translations: Vec<(String, Clip)>,
        trained_on: &str,
    ) -> Result<Self> {
        let sk = input.1.skeleton();
        let fps = input.1.fps();
        let up = model.encoder().up().index();
        let carrier = model
            .encoder()
            .translation_joint()
            .and_then(|name| sk.find(name));
        let fk = ForwardKinematics::new(sk);
        let mut views = Vec::with_capacity(1 + translations.len());
        for (name, clip) in std::iter::once(input).chain(translations) {
            let pos = fk.positions(clip.motion())?;
            // About a gait cycle: one second.
            let window = clip.fps().round().max(1.0) as usize;
            views.push((name, body_frames(&pos, fk.points(), carrier, up, window)));
        }
        let (_, first) = &views[0];
        let figure = figure_layout(&first.frames, &first.parents);
        Ok(Viewer {
            parents: first
                .parents
                .iter()
                .map(|p| p.map_or(-1, |p| p as i64))
                .collect(),
            side: figure.side,
            head: figure.head,
            head_radius: tenth(figure.head_radius),
            fps,
            clips: views
                .into_iter()
                .map(|(name, b)| ViewerClip {
                    name,
                    frames: b
                        .frames
                        .iter()
                        .map(|f| f.iter().map(|p| p.map(tenth)).collect())
                        .collect(),
                })
                .collect(),
            trained_on: trained_on.to_owned(),
        })
    }
}

/// The points a stick figure draws, per frame `[forward, left, up]`, and each point's parent among them.
struct BodyFrames {
    frames: Vec<Vec<[f64; 3]>>,
    parents: Vec<Option<usize>>,
}

/// The body of `pos` (frames × points × 3, [`ForwardKinematics::positions`]) walking in place in its own frame.
///
/// The body is the subtree of `carrier`, the joint that carries the translation (Bandai's hips, below a root
/// that never moves), or every point when there is none; End Sites at their joint's position are left out.
/// Forward is the direction of the body's own horizontal travel (the least-squares line through the track of
/// the carrier, or of the mean of the body's points, over time); without travel (a walk on the spot) it is
/// across the body's widest horizontal spread. Left is `up × forward`. The track's moving average over
/// `window` frames (about a gait cycle) is subtracted, so the walk stays in place, through starts, stops and
/// changes of speed, but keeps the sway and surge within a step.
fn body_frames(
    pos: &ndarray::Array3<f64>,
    points: &[Point],
    carrier: Option<usize>,
    up: usize,
    window: usize,
) -> BodyFrames {
    let (n, m) = (pos.shape()[0], pos.shape()[1]);
    // Keep the carrier's subtree (points are ordered parents first).
    let mut keep = vec![carrier.is_none(); m];
    if let Some(c) = carrier {
        keep[c] = true;
    }
    for (i, p) in points.iter().enumerate() {
        if let Some(q) = p.parent
            && keep[q]
        {
            keep[i] = true;
        }
        if keep[i] && matches!(p.kind, PointKind::EndSite(_)) && n > 0 {
            let q = p.parent.unwrap_or(i);
            let d: f64 = (0..3)
                .map(|a| (pos[[0, i, a]] - pos[[0, q, a]]).powi(2))
                .sum();
            if d.sqrt() < 1e-6 {
                keep[i] = false;
            }
        }
    }
    let kept: Vec<usize> = (0..m).filter(|&i| keep[i]).collect();
    let mut index = vec![None; m];
    for (k, &i) in kept.iter().enumerate() {
        index[i] = Some(k);
    }
    let parents = kept
        .iter()
        .map(|&i| points[i].parent.and_then(|q| index[q]))
        .collect();
    let horizontal: Vec<usize> = (0..3).filter(|&a| a != up).collect();
    let (a, b) = (horizontal[0], horizontal[1]);
    let track = |axis: usize| -> Vec<f64> {
        (0..n)
            .map(|t| match carrier {
                Some(c) => pos[[t, c, axis]],
                None => {
                    kept.iter().map(|&i| pos[[t, i, axis]]).sum::<f64>() / kept.len().max(1) as f64
                }
            })
            .collect()
    };
    let (ta, tb) = (track(a), track(b));
    let ((_, a1), (_, b1)) = (line_fit(&ta), line_fit(&tb));
    let height = (0..n)
        .map(|t| {
            let ups = kept.iter().map(|&i| pos[[t, i, up]]);
            ups.clone().fold(f64::NEG_INFINITY, f64::max) - ups.fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / n.max(1) as f64;
    let travel = (a1 * a1 + b1 * b1).sqrt() * n.saturating_sub(1) as f64;
    let (fa, fb) = if travel > 0.1 * height {
        let len = (a1 * a1 + b1 * b1).sqrt();
        (a1 / len, b1 / len)
    } else {
        // Across the widest horizontal spread of the body about its track.
        let (mut saa, mut sab, mut sbb) = (0.0, 0.0, 0.0);
        for t in 0..n {
            for &i in &kept {
                let (x, z) = (pos[[t, i, a]] - ta[t], pos[[t, i, b]] - tb[t]);
                saa += x * x;
                sab += x * z;
                sbb += z * z;
            }
        }
        // The major axis' angle; forward is perpendicular to it.
        let theta = 0.5 * (2.0 * sab).atan2(saa - sbb);
        (-theta.sin(), theta.cos())
    };
    let mut forward = [0.0; 3];
    forward[a] = fa;
    forward[b] = fb;
    let mut vertical = [0.0; 3];
    vertical[up] = 1.0;
    let left = cross(vertical, forward);
    let (ma, mb) = (
        moving_average(&ta, window / 2),
        moving_average(&tb, window / 2),
    );
    let frames = (0..n)
        .map(|t| {
            kept.iter()
                .map(|&i| {
                    let mut p = [pos[[t, i, 0]], pos[[t, i, 1]], pos[[t, i, 2]]];
                    p[a] -= ma[t];
                    p[b] -= mb[t];
                    [dot(p, forward), dot(p, left), p[up]]
                })
                .collect()
        })
        .collect();
    BodyFrames { frames, parents }
}

/// Intercept and slope of the least-squares line through `(t, v[t])`.
fn line_fit(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.len() < 2 {
        return (v.first().copied().unwrap_or(0.0), 0.0);
    }
    let mt = (n - 1.0) / 2.0;
    let mv = v.iter().sum::<f64>() / n;
    let (mut stv, mut stt) = (0.0, 0.0);
    for (t, x) in v.iter().enumerate() {
        let dt = t as f64 - mt;
        stv += dt * (x - mv);
        stt += dt * dt;
    }
    let slope = stv / stt;
    (mv - slope * mt, slope)
}

fn cross(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn dot(u: [f64; 3], v: [f64; 3]) -> f64 {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

/// What the viewer needs besides positions: each point's side, and where the head is.
struct FigureLayout {
    /// 1 left, −1 right, 0 the middle, from the point's mean `left` coordinate or its parent's side.
    side: Vec<i8>,
    /// (top point, its parent): the highest point of the body on average, and the point it hangs from.
    head: Option<[usize; 2]>,
    /// A sixteenth of the body's mean height.
    head_radius: f64,
}

fn figure_layout(frames: &[Vec<[f64; 3]>], parents: &[Option<usize>]) -> FigureLayout {
    let m = parents.len();
    let n = frames.len().max(1) as f64;
    let mean = |k: usize, axis: usize| frames.iter().map(|f| f[k][axis]).sum::<f64>() / n;
    let height = frames
        .iter()
        .map(|f| {
            let ups = f.iter().map(|p| p[2]);
            ups.clone().fold(f64::NEG_INFINITY, f64::max) - ups.fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / n;
    let centre = (0..m)
        .find(|&k| parents[k].is_none())
        .map_or(0.0, |r| mean(r, 1));
    // A point off the middle is on its side, and so is everything below it (a narrow stance's legs).
    let mut side: Vec<i8> = Vec::with_capacity(m);
    for (k, parent) in parents.iter().enumerate() {
        let inherited = parent.map_or(0, |p| side.get(p).copied().unwrap_or(0));
        let l = mean(k, 1) - centre;
        side.push(if inherited != 0 {
            inherited
        } else if l > 0.025 * height {
            1
        } else if l < -0.025 * height {
            -1
        } else {
            0
        });
    }
    let head = (0..m)
        .filter(|&k| parents[k].is_some())
        .max_by(|&x, &y| mean(x, 2).total_cmp(&mean(y, 2)))
        .and_then(|k| parents[k].map(|p| [k, p]));
    FigureLayout {
        side,
        head,
        head_radius: height / 16.0,
    }
}

fn tenth(v: f64) -> f32 {
    ((v * 10.0).round() / 10.0) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bandai's layout: a root that never moves, hips that carry the travel (here along −x, y up), a head above
    /// them, and a left and a right foot swinging forward and back.
    #[test]
    fn bodies_walk_in_place_facing_their_own_travel() {
        let point = |name: &str, parent: Option<usize>, joint: usize| Point {
            name: name.to_owned(),
            kind: PointKind::Joint(joint),
            parent,
        };
        let points = vec![
            point("root", None, 0),
            point("hips", Some(0), 1),
            point("head", Some(1), 2),
            point("foot_l", Some(1), 3),
            point("foot_r", Some(1), 4),
        ];
        let n = 90;
        let mut pos = ndarray::Array3::<f64>::zeros((n, 5, 3));
        for t in 0..n {
            let phase = t as f64 / 30.0 * std::f64::consts::TAU;
            let hips = [-2.0 * t as f64, 90.0 + 2.0 * phase.cos(), 0.0];
            for (k, d) in [
                [0.0, 0.0, 0.0],
                [0.0, 70.0, 0.0],
                [20.0 * phase.sin(), -85.0, 10.0],
                [-20.0 * phase.sin(), -85.0, -10.0],
            ]
            .iter()
            .enumerate()
            {
                for a in 0..3 {
                    pos[[t, k + 1, a]] = hips[a] + d[a];
                }
            }
        }
        let body = body_frames(&pos, &points, Some(1), 1, 30);
        // The still root is not drawn; the hips are the body's root.
        assert_eq!(body.parents, [None, Some(0), Some(0), Some(0)]);
        for f in &body.frames[15..75] {
            // In place: the hips stay over the origin (the mean over a cycle is taken out).
            assert!(f[0][0].abs() < 1e-9 && f[0][1].abs() < 1e-9, "{f:?}");
        }
        // Forward is −x, so left (up × forward) is +z: the +z foot is the left one, and its swing is
        // along forward, the feet are apart across it.
        let f = &body.frames[37];
        let swing = 20.0 * (37.0 / 30.0 * std::f64::consts::TAU).sin();
        assert!((f[2][0] - (-swing)).abs() < 1e-9, "{f:?}");
        assert!(
            (f[2][1] - 10.0).abs() < 1e-9 && (f[3][1] + 10.0).abs() < 1e-9,
            "{f:?}"
        );
        assert!((f[1][2] - f[0][2] - 70.0).abs() < 1e-9);
        let layout = figure_layout(&body.frames, &body.parents);
        assert_eq!(layout.side, [0, 0, 1, -1]);
        assert_eq!(layout.head, Some([1, 0]));
    }
}
