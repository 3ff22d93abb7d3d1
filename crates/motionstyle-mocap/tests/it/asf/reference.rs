//! An independent implementation of the ASF semantics stated in `motionstyle_mocap::asf`: bone-by-bone world
//! positions straight from the raw AMC values, with its own rotation matrices.

use motionstyle_mocap::Clip;
use motionstyle_mocap::asf::{self, AngleUnit, Asf, Dof};
use motionstyle_mocap::fk::ForwardKinematics;

type M3 = [[f64; 3]; 3];

/// Right-handed rotation about a coordinate axis (degrees), written out per axis so it shares nothing with the
/// crate's rotation module.
fn about(axis: usize, deg: f64) -> M3 {
    let (s, c) = deg.to_radians().sin_cos();
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn apply(m: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| m[i][k] * v[k]).sum())
}

fn transposed(m: &M3) -> M3 {
    [0, 1, 2].map(|i| [m[0][i], m[1][i], m[2][i]])
}

const I3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Rotations about fixed axes, the first listed applied first.
fn fixed(turns: &[(usize, f64)]) -> M3 {
    turns
        .iter()
        .fold(I3, |m, &(a, deg)| mul(&about(a, deg), &m))
}

/// Start of every bone and end of every bone, per the ASF semantics stated in `motionstyle_mocap::asf`, computed
/// bone by bone from the raw AMC values (lengths times `scale`). Index 0 of `starts` is the root's position.
fn asf_fk(
    asf: &Asf,
    row: &[f64],
    amc_angle: AngleUnit,
    scale: f64,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let deg = |v: f64| asf.units.angle.to_degrees(v);
    let mut k = 0;
    let mut translation = asf.root.position;
    let mut turns = Vec::new();
    for d in &asf.root.order {
        match d {
            Dof::Tx => translation[0] += row[k],
            Dof::Ty => translation[1] += row[k],
            Dof::Tz => translation[2] += row[k],
            Dof::Rx => turns.push((0, amc_angle.to_degrees(row[k]))),
            Dof::Ry => turns.push((1, amc_angle.to_degrees(row[k]))),
            Dof::Rz => turns.push((2, amc_angle.to_degrees(row[k]))),
            Dof::L => unreachable!("roots have no length"),
        }
        k += 1;
    }
    let o: Vec<(usize, f64)> = (0..3)
        .map(|i| {
            (
                asf.root.axis_order[i],
                deg(asf.root.orientation[asf.root.axis_order[i]]),
            )
        })
        .collect();
    let root_w = mul(&fixed(&o), &fixed(&turns));
    let root_p = translation.map(|v| v * scale);
    let mut world: Vec<M3> = Vec::new();
    let mut starts = vec![root_p];
    let mut ends: Vec<[f64; 3]> = Vec::new();
    for bone in &asf.bones {
        let c_turns: Vec<(usize, f64)> = bone
            .axis_order
            .iter()
            .map(|&a| (a, deg(bone.axis[a])))
            .collect();
        let c = fixed(&c_turns);
        let (mut t, mut l, mut m_turns) = ([0.0; 3], 0.0, Vec::new());
        for d in &bone.dof {
            let v = row[k];
            k += 1;
            match d {
                Dof::Tx => t[0] = v,
                Dof::Ty => t[1] = v,
                Dof::Tz => t[2] = v,
                Dof::L => l = v,
                Dof::Rx => m_turns.push((0, amc_angle.to_degrees(v))),
                Dof::Ry => m_turns.push((1, amc_angle.to_degrees(v))),
                Dof::Rz => m_turns.push((2, amc_angle.to_degrees(v))),
            }
        }
        let (parent_w, start) = match bone.parent {
            None => (root_w, root_p),
            Some(p) => (world[p], ends[p]),
        };
        let w = mul(&parent_w, &mul(&c, &mul(&fixed(&m_turns), &transposed(&c))));
        let shift = apply(&mul(&parent_w, &c), t);
        let along = apply(&w, bone.direction.map(|d| d * (bone.length + l)));
        ends.push([0, 1, 2].map(|a| start[a] + (shift[a] + along[a]) * scale));
        starts.push(start);
        world.push(w);
    }
    (starts, ends)
}

/// Largest distance between the clip's FK (joints, and the End Sites of leaves) and the ASF reference.
pub(super) fn worst_difference(asf: &Asf, amc: &asf::Amc, clip: &Clip, scale: f64) -> f64 {
    let fk = ForwardKinematics::new(clip.skeleton());
    let ours = fk.positions(clip.motion()).unwrap();
    let mut worst: f64 = 0.0;
    for (f, row) in amc.values().rows().into_iter().enumerate() {
        let (starts, ends) = asf_fk(asf, row.as_slice().unwrap(), amc.angle(), scale);
        let mut pairs: Vec<(usize, [f64; 3])> = starts.iter().copied().enumerate().collect();
        for (b, end) in ends.iter().enumerate() {
            if let Some(p) = fk.end_site_of(b + 1) {
                pairs.push((p, *end));
            }
        }
        for (point, reference) in pairs {
            let d = (0..3)
                .map(|a| (ours[[f, point, a]] - reference[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = worst.max(d);
        }
    }
    worst
}
