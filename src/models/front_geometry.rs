//! McPherson front-assembly kinematics (paper §III-B/D, eqs 1–8 and 12–14), as corrected
//! in DOMAIN.md §2.1.
//!
//! Frame: x forward, y left, z up (ISO 8855), origin on the ground below the front-axle
//! centre. Suspension travel is frozen (ζ ≈ 0), so the steering (kingpin) axis is the fixed
//! line through the lower ball joint Q and the strut top mount C, `e = (C − Q)/|C − Q|`.
//! The rack moves the tie-rod inner point `W = W0 + ur·e_y`; the knuckle rotates by δ
//! about e so that the tie rod keeps its length `lb = |F0 − W0|`.

use nalgebra::{Matrix3, Vector3};

pub type V3 = Vector3<f64>;

/// Left-wheel hard points [m]; the right wheel is the mirror image (y → −y).
#[derive(Clone, Debug, PartialEq)]
pub struct HardPoints {
    /// Q: lower ball joint.
    pub lower_ball_joint: V3,
    /// C: strut top mount.
    pub strut_top: V3,
    /// F: tie-rod outer point (steering-arm end).
    pub tie_rod_outer: V3,
    /// W0: tie-rod inner point at ur = 0.
    pub tie_rod_inner: V3,
    pub contact_point: V3,
}

impl HardPoints {
    /// DOMAIN.md §2.3.
    pub fn domain_default() -> HardPoints {
        HardPoints {
            lower_ball_joint: V3::new(0.0105, 0.7131, 0.16),
            strut_top: V3::new(-0.0399, 0.5468, 0.88),
            tie_rod_outer: V3::new(-0.1295, 0.6735, 0.25),
            tie_rod_inner: V3::new(-0.1295, 0.36, 0.25),
            contact_point: V3::new(0.0, 0.76, 0.0),
        }
    }
}

/// The knuckle pose of one wheel at a rack position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// δ: rotation of the knuckle about the kingpin axis (positive = steers left) [rad].
    pub kingpin_angle: f64,
    /// δe: heading of the wheel in the road plane (positive = left) [rad].
    pub steer_angle: f64,
    /// γ: camber, positive when the top of the wheel leans outboard [rad].
    pub camber: f64,
    /// ∂δ/∂ur of eq (14) [rad/m].
    pub gear_ratio: f64,
    /// Wheel spin axis, pointing outboard.
    pub spin_axis: V3,
    /// The contact point carried by the knuckle.
    pub contact: V3,
}

fn skew(e: &V3) -> Matrix3<f64> {
    Matrix3::new(0.0, -e.z, e.y, e.z, 0.0, -e.x, -e.y, e.x, 0.0)
}

/// Rodrigues' rotation by `d` about the unit axis `e` (eq 6).
pub fn rotation(e: &V3, d: f64) -> Matrix3<f64> {
    let eet = e * e.transpose();
    eet + (Matrix3::identity() - eet) * d.cos() + skew(e) * d.sin()
}

/// The kinematics of one side.
#[derive(Clone, Debug)]
pub struct Side {
    /// +1 for the left wheel, −1 for the right one.
    pub sign: f64,
    pub q: V3,
    pub e: V3,
    r_qf: V3,
    w0: V3,
    r_qc: V3,
    lb: f64,
    /// Which root of eq (7) is continuous with δ(0) = 0 (±1).
    branch: f64,
    /// Rack positions between which that root exists and stays physical.
    pub reach: (f64, f64),
}

/// Why a rack position has no kinematic solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutOfReach {
    pub rack_position: f64,
}

impl Side {
    pub fn new(p: &HardPoints, left: bool) -> Result<Side, String> {
        let sign = if left { 1.0 } else { -1.0 };
        let m = |v: &V3| V3::new(v.x, sign * v.y, v.z);
        let q = m(&p.lower_ball_joint);
        let axis = m(&p.strut_top) - q;
        if axis.norm() < 1e-3 {
            return Err("the strut top and the lower ball joint coincide: no steering axis".into());
        }
        let e = axis.normalize();
        let f0 = m(&p.tie_rod_outer);
        let w0 = m(&p.tie_rod_inner);
        let lb = (f0 - w0).norm();
        if lb < 1e-3 {
            return Err("the tie rod has zero length".into());
        }
        let r_qf = f0 - q;
        if r_qf.cross(&e).norm() < 1e-3 {
            return Err(
                "the tie-rod outer point lies on the steering axis: no steering arm".into(),
            );
        }
        let mut side = Side {
            sign,
            q,
            e,
            r_qf,
            w0,
            r_qc: m(&p.contact_point) - q,
            lb,
            branch: 1.0,
            reach: (f64::NEG_INFINITY, f64::INFINITY),
        };
        let (phi, _) = side
            .angles(0.0)
            .map_err(|_| "no kinematic solution at ur = 0")?;
        side.branch = if phi > 0.0 { -1.0 } else { 1.0 };
        let d0 = side.kingpin_angle(0.0).expect("solvable at 0");
        if d0.abs() > 1e-9 {
            return Err(format!("δ(0) = {d0} rad, not 0: inconsistent hard points"));
        }
        side.reach = (side.reach_towards(-1.0), side.reach_towards(1.0));
        Ok(side)
    }

    /// Whether the branch is physical at `ur`: solvable, |δ| < 80°, and the steering-gear
    /// ratio keeps its sign at ur = 0 (no toggle of the steering arm).
    fn physical(&self, ur: f64, ratio_sign: f64) -> bool {
        match self.angles(ur) {
            Ok((phi, ac)) => {
                let d = phi + self.branch * ac;
                let g = self.gear_ratio_at(ur, d);
                d.abs() < 80f64.to_radians() && g * ratio_sign > 0.0 && g.is_finite()
            }
            Err(_) => false,
        }
    }

    /// The rack position where the physical branch ends, marching from 0 in `dir`.
    fn reach_towards(&self, dir: f64) -> f64 {
        let sign0 = self.gear_ratio_at(0.0, 0.0).signum();
        let step = 5e-4;
        let mut inside: f64 = 0.0;
        while inside.abs() < 0.5 {
            let next = inside + dir * step;
            if !self.physical(next, sign0) {
                let mut outside = next;
                for _ in 0..40 {
                    let mid = 0.5 * (inside + outside);
                    if self.physical(mid, sign0) {
                        inside = mid;
                    } else {
                        outside = mid;
                    }
                }
                return inside;
            }
            inside = next;
        }
        inside
    }

    fn gear_ratio_at(&self, ur: f64, delta: f64) -> f64 {
        let r_qf = rotation(&self.e, delta) * self.r_qf;
        let r_wf = self.q + r_qf - self.tie_rod_inner(ur);
        r_wf.y / r_wf.dot(&self.e.cross(&r_qf))
    }

    fn tie_rod_inner(&self, ur: f64) -> V3 {
        self.w0 + V3::new(0.0, ur, 0.0)
    }

    /// a1 cos δ + a2 sin δ = a3 (eq 7, signs as in DOMAIN.md §2.1) solved as
    /// δ = φ ± acos(a3/√(a1²+a2²)); returns (φ, acos(...)).
    fn angles(&self, ur: f64) -> Result<(f64, f64), OutOfReach> {
        let e = &self.e;
        let r_qw = self.tie_rod_inner(ur) - self.q;
        let proj = Matrix3::identity() - e * e.transpose();
        let a1 = r_qw.dot(&(proj * self.r_qf));
        let a2 = r_qw.dot(&e.cross(&self.r_qf));
        let a3 = 0.5 * (self.r_qf.norm_squared() + r_qw.norm_squared() - self.lb * self.lb)
            - r_qw.dot(e) * e.dot(&self.r_qf);
        let r = a1.hypot(a2);
        let c = a3 / r;
        if !(-1.0..=1.0).contains(&c) {
            return Err(OutOfReach { rack_position: ur });
        }
        Ok((a2.atan2(a1), c.acos()))
    }

    /// δ(ur), on the branch continuous with δ(0) = 0.
    pub fn kingpin_angle(&self, ur: f64) -> Result<f64, OutOfReach> {
        if !(self.reach.0..=self.reach.1).contains(&ur) {
            return Err(OutOfReach { rack_position: ur });
        }
        let (phi, ac) = self.angles(ur)?;
        Ok(phi + self.branch * ac)
    }

    /// Points carried by the knuckle, rotated by δ about the kingpin axis.
    pub fn carried(&self, r_from_q: &V3, delta: f64) -> V3 {
        self.q + rotation(&self.e, delta) * r_from_q
    }

    /// The contact point carried by the knuckle at δ.
    pub fn contact_at(&self, delta: f64) -> V3 {
        self.carried(&self.r_qc, delta)
    }

    pub fn pose(&self, ur: f64) -> Result<Pose, OutOfReach> {
        let delta = self.kingpin_angle(ur)?;
        let rot = rotation(&self.e, delta);
        let s = self.sign;
        let spin = rot * V3::new(0.0, s, 0.0);
        // tan δe = −(j·x)/(j·y) with j outboard (DOMAIN.md §2.1), per side
        let steer = (-spin.x * s).atan2(spin.y * s);
        // top outboard: the outboard spin axis tilts down
        let camber = -spin.z.clamp(-1.0, 1.0).asin();
        // eq (14): ∂δ/∂ur = (r_wf·e_y) / (r_wf·(e × r_qf(δ)))
        let gear_ratio = self.gear_ratio_at(ur, delta);
        Ok(Pose {
            kingpin_angle: delta,
            steer_angle: steer,
            camber,
            gear_ratio,
            spin_axis: spin,
            contact: self.q + rot * self.r_qc,
        })
    }

    /// Moment about the kingpin axis of a wrench (force `f` at point `at`, moment `m`).
    pub fn kingpin_moment(&self, at: &V3, f: &V3, m: &V3) -> f64 {
        self.e.dot(&((at - self.q).cross(f) + m))
    }
}

/// Rack force of the road-on-tyre wrenches by virtual power (eqs 10–14):
/// `Fr = −Σ (∂δ_i/∂ur)·e_i·(r_QC,i × F_i + M_i)`, positive when it resists +ur.
pub fn rack_force(
    poses: &[Pose; 2],
    sides: &[Side; 2],
    forces: &[V3; 2],
    moments: &[V3; 2],
) -> f64 {
    (0..2)
        .map(|i| {
            -poses[i].gear_ratio
                * sides[i].kingpin_moment(&poses[i].contact, &forces[i], &moments[i])
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sides() -> [Side; 2] {
        let p = HardPoints::domain_default();
        [Side::new(&p, true).unwrap(), Side::new(&p, false).unwrap()]
    }

    /// DOMAIN.md §2.3 table, to 0.05°.
    #[test]
    fn matches_domain_table_2_3() {
        let [l, r] = sides();
        #[rustfmt::skip]
        let table: [[f64; 8]; 10] = [
            [-80.0, 42.79, 41.29, 5.98, 35.83, 34.89, 0.09, -14.70],
            [-70.0, 35.36, 34.16, 4.56, 31.10, 30.29, -0.21, -11.66],
            [-50.0, 23.60, 22.85, 2.61, 21.97, 21.40, -0.55, -9.27],
            [-30.0, 13.62, 13.22, 1.27, 13.13, 12.78, -0.56, -8.28],
            [-10.0, 4.44, 4.31, 0.34, 4.39, 4.27, -0.26, -7.81],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -7.70],
            [30.0, -13.13, -12.78, -0.56, -13.62, -13.22, 1.27, -7.65],
            [50.0, -21.97, -21.40, -0.55, -23.60, -22.85, 2.61, -7.82],
            [70.0, -31.10, -30.29, -0.21, -35.36, -34.16, 4.56, -8.15],
            [80.0, -35.83, -34.89, 0.09, -42.79, -41.29, 5.98, -8.37],
        ];
        for row in table {
            let ur = row[0] * 1e-3;
            let pl = l.pose(ur).unwrap();
            let pr = r.pose(ur).unwrap();
            let got = [
                pl.kingpin_angle,
                pl.steer_angle,
                pl.camber,
                pr.kingpin_angle,
                pr.steer_angle,
                pr.camber,
            ];
            for (k, g) in got.iter().enumerate() {
                let want = row[k + 1];
                assert!(
                    (g.to_degrees() - want).abs() <= 0.05,
                    "ur = {} mm, column {}: {} vs {want}",
                    row[0],
                    k + 1,
                    g.to_degrees()
                );
            }
            assert!(
                (pl.gear_ratio - row[7]).abs() <= 0.01 * row[7].abs(),
                "{}",
                pl.gear_ratio
            );
        }
    }

    #[test]
    fn gear_ratio_matches_central_differences_over_the_travel() {
        let h = 1e-6;
        for s in sides() {
            let mut ur = -0.08;
            while ur <= 0.08 + 1e-12 {
                let fd = (s.kingpin_angle(ur + h).unwrap() - s.kingpin_angle(ur - h).unwrap())
                    / (2.0 * h);
                let eq14 = s.pose(ur).unwrap().gear_ratio;
                assert!(
                    (fd - eq14).abs() <= 1e-6 * eq14.abs(),
                    "ur {ur}: {fd} vs {eq14}"
                );
                ur += 0.0025;
            }
        }
    }

    #[test]
    fn tie_rod_length_is_kept() {
        for s in sides() {
            for ur in [-0.08, -0.03, 0.0, 0.02, 0.075] {
                let d = s.kingpin_angle(ur).unwrap();
                let f = s.carried(&s.r_qf, d);
                assert!(((f - s.tie_rod_inner(ur)).norm() - s.lb).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn out_of_reach_is_reported() {
        for s in sides() {
            assert_eq!(s.pose(0.5).unwrap_err(), OutOfReach { rack_position: 0.5 });
            assert_eq!(
                s.pose(-0.5).unwrap_err(),
                OutOfReach {
                    rack_position: -0.5
                }
            );
            // the physical branch covers the rack travel of DOMAIN.md §2.3 and ends where
            // the steering arm would toggle or the kingpin angle becomes absurd
            assert!(s.reach.0 < -0.08 && s.reach.1 > 0.08, "{:?}", s.reach);
            assert!(s.reach.0 > -0.3 && s.reach.1 < 0.3, "{:?}", s.reach);
            assert!(s.pose(s.reach.1 * 0.999).is_ok());
        }
    }

    #[test]
    fn degenerate_geometry_is_refused() {
        let mut p = HardPoints::domain_default();
        p.strut_top = p.lower_ball_joint;
        assert!(
            Side::new(&p, true)
                .unwrap_err()
                .contains("no steering axis")
        );
        let mut p = HardPoints::domain_default();
        p.tie_rod_inner = p.tie_rod_outer;
        assert!(Side::new(&p, true).unwrap_err().contains("zero length"));
    }
}
