//! Design screening: one candidate robot over many required points, reduced as it streams into a
//! [`Screen`] of fixed size (counts, the sum of 1/kappa, extrema), so that a sweep of many
//! designs x many points runs in constant memory. The per-point work is the full analysis of
//! [`crate::batch::analyse`] (inverse kinematics within the joint limits, J_p, J_theta, the
//! condition number of J = J_theta^-1 J_p and the singularity measure): nothing is recomputed
//! here, only reduced.
//!
//! The metrics over the required points (design problems, docs/DESIGN.md):
//!
//! * reachable fraction = reachable / count (reachable: status 0, within the joint limits);
//! * the region's conditioning index = (1/reachable) sum over reachable points of 1/kappa, the
//!   discrete form of Gosselin and Angeles' global conditioning index
//!   GCI = (integral of 1/kappa dV) / (integral of dV) over the sampled region (1/kappa = 0 at a
//!   type-1 singularity, where kappa is infinite);
//! * the worst (largest) condition number and the smallest singularity measure over the
//!   reachable points.

use crate::batch::{self, Analysis, CHUNK};
use crate::geometry::Geometry;
use crate::ik::Branch;

/// What one design's screening reduces to. Extrema are over reachable points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Screen {
    /// Points evaluated.
    pub count: u64,
    /// Points reachable on the branch within the joint limits (status 0).
    pub reachable: u64,
    /// Reachable points whose condition number is at most the screening bound.
    pub usable: u64,
    /// Reachable points whose singularity measure is at least the screening bound.
    pub clear: u64,
    /// The sum of 1/kappa over the reachable points (0 for a type-1 point).
    pub inverse_condition_sum: f64,
    /// The largest condition number over the reachable points (-inf while none).
    pub condition_worst: f64,
    /// The smallest singularity measure over the reachable points (+inf while none).
    pub measure_min: f64,
}

impl Default for Screen {
    fn default() -> Self {
        Screen::new()
    }
}

impl Screen {
    /// The screen of no point.
    pub const fn new() -> Screen {
        Screen {
            count: 0,
            reachable: 0,
            usable: 0,
            clear: 0,
            inverse_condition_sum: 0.0,
            condition_worst: f64::NEG_INFINITY,
            measure_min: f64::INFINITY,
        }
    }

    /// The region's conditioning index: the mean of 1/kappa over the reachable points (NaN when
    /// none is reachable).
    pub fn conditioning_index(&self) -> f64 {
        if self.reachable == 0 {
            f64::NAN
        } else {
            self.inverse_condition_sum / self.reachable as f64
        }
    }
}

/// The bounds a point must meet to count as usable and clear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenSettings {
    /// The branch of the inverse kinematics.
    pub branch: Branch,
    /// The classification tolerance of [`crate::batch::analyse`].
    pub tol: f64,
    /// A point is usable when its condition number is at most this.
    pub condition_max: f64,
    /// A point is clear when its singularity measure is at least this.
    pub measure_min: f64,
}

/// Screens design `g` over the points `p` (3N, m, base frame), in chunks of [`CHUNK`] points
/// on the stack; points are reduced in their order, so the result does not depend on how a
/// caller splits the designs.
// Always inlined, so that a caller compiled for a wider instruction set widens it.
#[inline(always)]
pub fn screen(g: &Geometry, settings: &ScreenSettings, p: &[f64]) -> Screen {
    let n = p.len() / 3;
    let mut out = Screen::new();
    let mut start = 0;
    let (mut t1, mut t2, mut t3) = ([0.0; 3 * CHUNK], [0.0; 3 * CHUNK], [0.0; 3 * CHUNK]);
    let (mut dp, mut dt, mut cond, mut lm, mut mu) = (
        [0.0; CHUNK],
        [0.0; CHUNK],
        [0.0; CHUNK],
        [0.0; CHUNK],
        [0.0; CHUNK],
    );
    let (mut kind, mut status) = ([0u8; CHUNK], [0u8; CHUNK]);
    while start < n {
        let m = CHUNK.min(n - start);
        batch::analyse(
            g,
            settings.branch,
            settings.tol,
            &p[3 * start..3 * (start + m)],
            Analysis {
                theta: [&mut t1[..3 * m], &mut t2[..3 * m], &mut t3[..3 * m]],
                det_direct: &mut dp[..m],
                det_inverse: &mut dt[..m],
                condition: &mut cond[..m],
                leg_measure_min: &mut lm[..m],
                measure: &mut mu[..m],
                kind: &mut kind[..m],
                status: &mut status[..m],
            },
        );
        out.count += m as u64;
        for i in 0..m {
            if status[i] != 0 {
                continue;
            }
            out.reachable += 1;
            // 1/kappa, 0 where kappa is infinite (type 1).
            out.inverse_condition_sum += 1.0 / cond[i];
            out.condition_worst = out.condition_worst.max(cond[i]);
            out.measure_min = out.measure_min.min(mu[i]);
            out.usable += u64::from(cond[i] <= settings.condition_max);
            out.clear += u64::from(mu[i] >= settings.measure_min);
        }
        start += m;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jacobian::Jacobians;

    #[test]
    fn screen_matches_the_pose_by_pose_analysis() {
        let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
        let mut p = [0.0; 3 * 150];
        for k in 0..150 {
            let t = k as f64 / 150.0;
            p[3 * k] = 0.6 * (t - 0.5);
            p[3 * k + 1] = 0.3 * (2.0 * t - 1.0) * (1.0 - t);
            p[3 * k + 2] = -0.2 - 0.9 * t;
        }
        let s = ScreenSettings {
            branch: Branch::OUT,
            tol: crate::DEFAULT_TOLERANCE,
            condition_max: 5.0,
            measure_min: 0.05,
        };
        let out = screen(&g, &s, &p);
        let (mut reach, mut sum, mut worst) = (0u64, 0.0, f64::NEG_INFINITY);
        for k in 0..150 {
            let q = [p[3 * k], p[3 * k + 1], p[3 * k + 2]];
            if let Ok(chain) = crate::ik::chain(&g, q, Branch::OUT) {
                let j = Jacobians::of(&g, &chain);
                let c = j.platform_to_joint_condition();
                reach += 1;
                sum += 1.0 / c;
                worst = worst.max(c);
            }
        }
        assert_eq!(out.count, 150);
        assert_eq!(out.reachable, reach);
        assert!(reach > 20 && reach < 150);
        assert!((out.inverse_condition_sum - sum).abs() <= 1e-12 * sum);
        assert!((out.condition_worst - worst).abs() <= 1e-12 * worst);
    }
}
