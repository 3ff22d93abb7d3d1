//! Rotations: Euler orders, Euler angles ↔ quaternions ↔ matrices, rotation vectors.
//!
//! Convention (BVH's): a joint whose rotation channels are listed `Z X Y` has local rotation
//! `R = Rz(z) · Rx(x) · Ry(y)` acting on column vectors, angles in degrees. Matrices are row-major
//! `[[f64; 3]; 3]` (`m[row][col]`), so `v' = R v` is `v'[i] = Σ_j m[i][j] v[j]`.
//!
//! All six orders are Tait-Bryan orders (three distinct axes). Every rotation away from gimbal lock has exactly two
//! Euler triples in (-180°, 180°]: the principal one returned by [`matrix_to_euler`] (middle angle in [-90°, 90°])
//! and the one [`euler_alternative`] gives.

use serde::{Deserialize, Serialize};

/// A 3×3 rotation matrix, row-major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];

/// The identity matrix.
pub const IDENTITY3: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The order in which a joint's three rotation channels are composed (as listed in the file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum EulerOrder {
    /// `Rx · Ry · Rz`.
    Xyz,
    /// `Rx · Rz · Ry`.
    Xzy,
    /// `Ry · Rx · Rz`.
    Yxz,
    /// `Ry · Rz · Rx`.
    Yzx,
    /// `Rz · Rx · Ry`.
    Zxy,
    /// `Rz · Ry · Rx`.
    Zyx,
}

impl EulerOrder {
    /// All six orders.
    pub const ALL: [EulerOrder; 6] = [
        Self::Xyz,
        Self::Xzy,
        Self::Yxz,
        Self::Yzx,
        Self::Zxy,
        Self::Zyx,
    ];

    /// The three axes (0 = x, 1 = y, 2 = z) in composition order.
    pub fn axes(self) -> [usize; 3] {
        match self {
            Self::Xyz => [0, 1, 2],
            Self::Xzy => [0, 2, 1],
            Self::Yxz => [1, 0, 2],
            Self::Yzx => [1, 2, 0],
            Self::Zxy => [2, 0, 1],
            Self::Zyx => [2, 1, 0],
        }
    }

    /// The order with these axes, if they are a permutation of 0, 1, 2.
    pub fn from_axes(axes: [usize; 3]) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.axes() == axes)
    }

    /// The axes as letters in composition order: `"XYZ"`, `"ZXY"`, ...
    pub fn name(self) -> &'static str {
        match self {
            Self::Xyz => "XYZ",
            Self::Xzy => "XZY",
            Self::Yxz => "YXZ",
            Self::Yzx => "YZX",
            Self::Zxy => "ZXY",
            Self::Zyx => "ZYX",
        }
    }

    /// +1 for the cyclic orders (XYZ, YZX, ZXY), −1 for the others.
    fn parity(self) -> f64 {
        match self {
            Self::Xyz | Self::Yzx | Self::Zxy => 1.0,
            Self::Xzy | Self::Yxz | Self::Zyx => -1.0,
        }
    }
}

impl std::fmt::Display for EulerOrder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Rotation by `angle_deg` degrees about coordinate axis `axis` (0 = x, 1 = y, 2 = z), right-handed.
///
/// # Panics
/// If `axis > 2`.
pub fn axis_matrix(axis: usize, angle_deg: f64) -> Mat3 {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut m = [[0.0; 3]; 3];
    m[axis][axis] = 1.0;
    m[p][p] = c;
    m[q][q] = c;
    m[q][p] = s;
    m[p][q] = -s;
    m
}

/// The matrix product `a · b`.
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    m
}

/// The matrix-vector product `m · v`.
pub fn mat_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// The transpose (the inverse, for a rotation).
pub fn transpose(m: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [m[0][i], m[1][i], m[2][i]])
}

/// `R = R_first · R_second · R_third`, where `angles_deg[i]` (degrees) is the angle about `order.axes()[i]`.
pub fn euler_to_matrix(order: EulerOrder, angles_deg: [f64; 3]) -> Mat3 {
    let [a, b, c] = order.axes();
    let m = mat_mul(
        &axis_matrix(a, angles_deg[0]),
        &axis_matrix(b, angles_deg[1]),
    );
    mat_mul(&m, &axis_matrix(c, angles_deg[2]))
}

/// The angle (degrees) of a matrix that is a pure rotation about `axis`.
fn axis_angle_of(m: &Mat3, axis: usize) -> f64 {
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    // Both off-diagonal pairs carry the angle; averaging them uses the whole residual.
    (m[q][p] - m[p][q]).atan2(m[p][p] + m[q][q]).to_degrees()
}

/// The principal Euler triple (degrees) of rotation matrix `m` in `order`: the middle angle in [-90°, 90°], the
/// outer two in (-180°, 180°].
///
/// At gimbal lock (middle angle ±90°) only the sum or difference of the outer angles is defined; the third angle
/// is then set to 0. Away from it the third angle is taken from the residual `R_b(β)ᵀ R_a(α)ᵀ m`, so that
/// `euler_to_matrix(order, matrix_to_euler(order, m))` reproduces `m` to rounding even close to the lock.
///
/// `m` should be orthonormal; other matrices give the angles of some nearby rotation.
pub fn matrix_to_euler(order: EulerOrder, m: &Mat3) -> [f64; 3] {
    let [a, b, c] = order.axes();
    let s = order.parity();
    let sin_b = s * m[a][c];
    let cos_b = m[a][a].hypot(m[a][b]);
    let beta = sin_b.atan2(cos_b).to_degrees();
    let alpha = if cos_b > 1e-12 {
        (-s * m[b][c]).atan2(m[c][c]).to_degrees()
    } else {
        // Locked: put everything into the first angle (γ = 0), so R·R_b(β)ᵀ = R_a(α).
        let r = mat_mul(m, &transpose(&axis_matrix(b, beta)));
        return [wrap_deg(axis_angle_of(&r, a)), beta, 0.0];
    };
    let resid = mat_mul(
        &transpose(&axis_matrix(b, beta)),
        &mat_mul(&transpose(&axis_matrix(a, alpha)), m),
    );
    [wrap_deg(alpha), beta, wrap_deg(axis_angle_of(&resid, c))]
}

/// The other Euler triple of the same rotation: `(α + 180°, 180° − β, γ + 180°)`, each wrapped into (-180°, 180°].
///
/// Why it holds for every Tait-Bryan order `a b c`: a half turn about `a` reverses axis `b`, so
/// `R_a(π) R_b(π − β) = R_b(β − π) R_a(π)`, and two half turns about the perpendicular axes `a` and `c` make a half
/// turn about `b`; together `R_a(α+π) R_b(π−β) R_c(γ+π) = R_a(α) R_b(β) R_c(γ)`. The order therefore does not
/// change the formula; it is taken for symmetry with the other functions.
pub fn euler_alternative(order: EulerOrder, angles_deg: [f64; 3]) -> [f64; 3] {
    let _ = order;
    let [a, b, c] = angles_deg;
    [
        wrap_deg(a + 180.0),
        wrap_deg(180.0 - b),
        wrap_deg(c + 180.0),
    ]
}

/// `angle` (degrees) wrapped into (-180°, 180°].
#[inline]
pub fn wrap_deg(angle: f64) -> f64 {
    let w = rem_360(angle + 180.0) - 180.0;
    if w == -180.0 { 180.0 } else { w }
}

/// `x.rem_euclid(360.0)`, bit for bit, without the library `fmod` for the values angles take (|x| < 720°):
/// there the remainder is `x`, `x + 360` or `x − 360`, each exact (Sterbenz), and `rem_euclid` adds 360 to a
/// negative remainder just as the second branch does. `−360` itself is left to `rem_euclid`, whose `fmod` gives
/// `−0` there.
#[inline]
fn rem_360(x: f64) -> f64 {
    if (0.0..360.0).contains(&x) {
        x
    } else if x > -360.0 && x < 0.0 {
        x + 360.0
    } else if (360.0..720.0).contains(&x) {
        x - 360.0
    } else {
        x.rem_euclid(360.0)
    }
}

/// A quaternion `w + x i + y j + z k`; rotations use unit quaternions, `q` and `−q` being the same rotation.
///
/// Rotating a column vector `v` is `q v q*` (the same action as [`Quat::to_matrix`]); the product `p * q` rotates
/// by `q` first, then by `p`, like the matrix product.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quat {
    /// Scalar part (cos of half the angle, for a unit quaternion).
    pub w: f64,
    /// i component.
    pub x: f64,
    /// j component.
    pub y: f64,
    /// k component.
    pub z: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl std::ops::Mul for Quat {
    type Output = Quat;
    /// The Hamilton product.
    fn mul(self, q: Quat) -> Quat {
        let p = self;
        Quat {
            w: p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z,
            x: p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
            y: p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x,
            z: p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w,
        }
    }
}

impl std::ops::Neg for Quat {
    type Output = Quat;
    /// The negated quaternion (the same rotation).
    fn neg(self) -> Quat {
        self.scale(-1.0)
    }
}

impl Quat {
    /// The identity rotation.
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// A quaternion from its components, as given (not normalised).
    pub const fn new(w: f64, x: f64, y: f64, z: f64) -> Self {
        Self { w, x, y, z }
    }

    /// The vector part `[x, y, z]`.
    pub fn vector(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// Rotation by `angle_deg` degrees about coordinate axis `axis` (0 = x, 1 = y, 2 = z).
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn from_axis(axis: usize, angle_deg: f64) -> Self {
        let (s, c) = (0.5 * angle_deg.to_radians()).sin_cos();
        let mut v = [0.0; 3];
        v[axis] = s;
        Self::new(c, v[0], v[1], v[2])
    }

    /// The rotation of [`euler_to_matrix`]: `q_first · q_second · q_third`, `angles_deg[i]` about `order.axes()[i]`.
    pub fn from_euler(order: EulerOrder, angles_deg: [f64; 3]) -> Self {
        let [a, b, c] = order.axes();
        Self::from_axis(a, angles_deg[0])
            * Self::from_axis(b, angles_deg[1])
            * Self::from_axis(c, angles_deg[2])
    }

    /// The principal Euler triple, as [`matrix_to_euler`].
    pub fn to_euler(self, order: EulerOrder) -> [f64; 3] {
        matrix_to_euler(order, &self.to_matrix())
    }

    /// The four-dimensional dot product (the cosine of half the angle between two unit rotations, up to sign).
    pub fn dot(self, q: Quat) -> f64 {
        self.w * q.w + self.x * q.x + self.y * q.y + self.z * q.z
    }

    /// The Euclidean norm.
    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }

    /// This quaternion divided by its norm; the identity for a zero or non-finite norm.
    pub fn normalized(self) -> Self {
        let n = self.norm();
        if n > 0.0 && n.is_finite() {
            self.scale(1.0 / n)
        } else {
            Self::IDENTITY
        }
    }

    /// The conjugate `w − x i − y j − z k` (the inverse of a unit quaternion).
    pub fn conjugate(self) -> Self {
        Self::new(self.w, -self.x, -self.y, -self.z)
    }

    fn scale(self, k: f64) -> Self {
        Self::new(self.w * k, self.x * k, self.y * k, self.z * k)
    }

    /// Rotates vector `v` (`q v q*`); `self` must be a unit quaternion.
    pub fn rotate(self, v: [f64; 3]) -> [f64; 3] {
        // v + 2w (u × v) + 2 u × (u × v), u the vector part: cheaper than two products.
        let u = self.vector();
        let t = cross(u, v).map(|c| 2.0 * c);
        let ut = cross(u, t);
        [0, 1, 2].map(|i| v[i] + self.w * t[i] + ut[i])
    }

    /// The rotation matrix of a unit quaternion.
    pub fn to_matrix(self) -> Mat3 {
        let Quat { w, x, y, z } = self;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// The unit quaternion of rotation matrix `m` (with `w ≥ 0`).
    ///
    /// Uses the largest of the four diagonal combinations (Shepperd's method), which keeps full precision for every
    /// angle, including half turns.
    pub fn from_matrix(m: &Mat3) -> Self {
        let tr = m[0][0] + m[1][1] + m[2][2];
        let cand = [tr, m[0][0], m[1][1], m[2][2]];
        let mut k = 0;
        for i in 1..4 {
            if cand[i] > cand[k] {
                k = i;
            }
        }
        let q = if k == 0 {
            let s = 2.0 * (1.0 + tr).max(0.0).sqrt();
            Self::new(
                0.25 * s,
                (m[2][1] - m[1][2]) / s,
                (m[0][2] - m[2][0]) / s,
                (m[1][0] - m[0][1]) / s,
            )
        } else {
            let i = k - 1;
            let (j, l) = ((i + 1) % 3, (i + 2) % 3);
            let s = 2.0 * (1.0 + m[i][i] - m[j][j] - m[l][l]).max(0.0).sqrt();
            let mut v = [0.0; 3];
            v[i] = 0.25 * s;
            v[j] = (m[j][i] + m[i][j]) / s;
            v[l] = (m[l][i] + m[i][l]) / s;
            Self::new((m[l][j] - m[j][l]) / s, v[0], v[1], v[2])
        };
        let q = q.normalized();
        if q.w < 0.0 { -q } else { q }
    }

    /// Spherical linear interpolation from `self` (t = 0) to `q` (t = 1) along the shorter arc.
    ///
    /// Falls back to normalised linear interpolation when the two are within ~0.06° of each other, where the
    /// spherical formula divides by a vanishing sine.
    pub fn slerp(self, q: Quat, t: f64) -> Self {
        let mut d = self.dot(q);
        let q = if d < 0.0 {
            d = -d;
            -q
        } else {
            q
        };
        let (k0, k1) = if d > 1.0 - 1e-12 {
            (1.0 - t, t)
        } else {
            let theta = d.min(1.0).acos();
            let s = theta.sin();
            (((1.0 - t) * theta).sin() / s, (t * theta).sin() / s)
        };
        Self::new(
            k0 * self.w + k1 * q.w,
            k0 * self.x + k1 * q.x,
            k0 * self.y + k1 * q.y,
            k0 * self.z + k1 * q.z,
        )
        .normalized()
    }

    /// The rotation vector (axis × angle, radians, angle in [0, π]) of a unit quaternion: the logarithm map.
    ///
    /// `q` and `−q` give the same vector. Stable near the identity (first-order series) and near a half turn (the
    /// angle comes from `atan2`, not from `acos(w)`).
    pub fn to_rotation_vector(self) -> [f64; 3] {
        let q = if self.w < 0.0 { -self } else { self };
        let v = q.vector();
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let k = if n < 1e-8 {
            // atan2(n, w) ≈ n / w − n³/(3w³): the cubic term is below rounding here.
            2.0 / q.w
        } else {
            2.0 * n.atan2(q.w) / n
        };
        v.map(|c| c * k)
    }

    /// The unit quaternion of rotation vector `r` (axis × angle, radians): the exponential map.
    pub fn from_rotation_vector(r: [f64; 3]) -> Self {
        let theta = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let half = 0.5 * theta;
        let k = if theta < 1e-4 {
            // sin(θ/2)/θ = 1/2 − θ²/48 + θ⁴/3840 − ...: the θ⁴ term is below 1e-19 here.
            0.5 - theta * theta / 48.0
        } else {
            half.sin() / theta
        };
        Self::new(half.cos(), r[0] * k, r[1] * k, r[2] * k).normalized()
    }

    /// The rotation angle in radians, in [0, π].
    pub fn angle(self) -> f64 {
        let v = self.vector();
        2.0 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .sqrt()
            .atan2(self.w.abs())
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_remainder_is_rem_euclid_bit_for_bit() {
        let edges = [
            0.0,
            -0.0,
            360.0,
            -360.0,
            720.0,
            -720.0,
            359.999_999_999_999_94,
            -359.999_999_999_999_94,
            719.999_999_999_999_9,
            1e-300,
            -1e-300,
            f64::MIN_POSITIVE,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // A deterministic sweep over ±2000°, at steps that are not multiples of anything in particular.
        let sweep = (0..200_000).map(|i| -2000.0 + f64::from(i) * 0.020_000_317);
        for x in edges.into_iter().chain(sweep) {
            assert_eq!(
                rem_360(x).to_bits(),
                x.rem_euclid(360.0).to_bits(),
                "x = {x:e}"
            );
        }
        assert!(rem_360(f64::NAN).is_nan());
    }

    #[test]
    fn axis_matrices_are_right_handed() {
        // A quarter turn about z takes x to y; about x takes y to z; about y takes z to x.
        let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(&b).all(|(p, q)| (p - q).abs() < 1e-15);
        assert!(close(
            mat_vec(&axis_matrix(2, 90.0), [1.0, 0.0, 0.0]),
            [0.0, 1.0, 0.0]
        ));
        assert!(close(
            mat_vec(&axis_matrix(0, 90.0), [0.0, 1.0, 0.0]),
            [0.0, 0.0, 1.0]
        ));
        assert!(close(
            mat_vec(&axis_matrix(1, 90.0), [0.0, 0.0, 1.0]),
            [1.0, 0.0, 0.0]
        ));
    }

    #[test]
    fn names_spell_the_axes() {
        for o in EulerOrder::ALL {
            let axes: Vec<usize> = o.name().bytes().map(|b| usize::from(b - b'X')).collect();
            assert_eq!(axes, o.axes(), "{o}");
        }
    }

    #[test]
    fn wrap_keeps_half_open_interval() {
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(540.0), 180.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(0.0), 0.0);
    }

    #[test]
    fn gimbal_lock_keeps_the_matrix() {
        for order in EulerOrder::ALL {
            let m = euler_to_matrix(order, [30.0, 90.0, 40.0]);
            let e = matrix_to_euler(order, &m);
            assert_eq!(e[2], 0.0);
            let m2 = euler_to_matrix(order, e);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((m[i][j] - m2[i][j]).abs() < 1e-12, "{order:?}");
                }
            }
        }
    }
}
