//! Errors as values. A [`PoseError`] names the leg (when one leg is to blame), the reason and
//! by how much the constraint is violated; [`PoseError::code`] packs reason and leg into the one
//! byte that batch calls return per pose (0 = success).

use core::fmt;

/// Why a pose could not be computed. The discriminant is the low nibble of a status code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Reason {
    /// Inverse kinematics: `|p . y_i| > b`, the forearm cannot span the offset across the
    /// shoulder axis y_i.
    ForearmTooShortAcrossY = 1,
    /// Inverse kinematics: the wrist is farther from the shoulder, in the x_i z_i plane, than
    /// the upper arm plus the forearm's projection can reach.
    TooFarInLegPlane = 2,
    /// Inverse kinematics: the wrist is closer to the shoulder, in the x_i z_i plane, than the
    /// difference of the upper arm and the forearm's projection.
    TooCloseInLegPlane = 3,
    /// Inverse kinematics: the wrist lies on the shoulder axis, so theta1 is indeterminate.
    WristOnShoulderAxis = 4,
    /// Direct kinematics: the three spheres (or the tripod's) have no common point; the
    /// forearms cannot meet for these actuated angles.
    ForearmsCannotMeet = 5,
    /// Direct kinematics: the three sphere centres are collinear, the intersection is not a
    /// pair of points.
    CollinearSphereCentres = 6,
    /// An input coordinate or angle is NaN or infinite.
    NonFiniteInput = 7,
    /// A velocity or force map was asked for at a pose where the Jacobian it inverts is
    /// singular.
    SingularJacobian = 8,
    /// The virtual tripod's closed form (paper eq. 29) divides by zero (its eq. 32 holds).
    ClosedFormDegenerate = 9,
    /// The actuated angles and the platform position given together do not close a leg's loop
    /// (`|C_i - B_i| != b`).
    InconsistentPose = 10,
}

impl Reason {
    /// Every reason, in code order.
    pub const ALL: [Reason; 10] = [
        Reason::ForearmTooShortAcrossY,
        Reason::TooFarInLegPlane,
        Reason::TooCloseInLegPlane,
        Reason::WristOnShoulderAxis,
        Reason::ForearmsCannotMeet,
        Reason::CollinearSphereCentres,
        Reason::NonFiniteInput,
        Reason::SingularJacobian,
        Reason::ClosedFormDegenerate,
        Reason::InconsistentPose,
    ];

    /// The reason with this code, if any.
    pub fn from_code(code: u8) -> Option<Reason> {
        Reason::ALL.iter().copied().find(|r| *r as u8 == code)
    }

    /// A short stable identifier (`snake_case`), used by the Python layer and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Reason::ForearmTooShortAcrossY => "forearm_too_short_across_y",
            Reason::TooFarInLegPlane => "too_far_in_leg_plane",
            Reason::TooCloseInLegPlane => "too_close_in_leg_plane",
            Reason::WristOnShoulderAxis => "wrist_on_shoulder_axis",
            Reason::ForearmsCannotMeet => "forearms_cannot_meet",
            Reason::CollinearSphereCentres => "collinear_sphere_centres",
            Reason::NonFiniteInput => "non_finite_input",
            Reason::SingularJacobian => "singular_jacobian",
            Reason::ClosedFormDegenerate => "closed_form_degenerate",
            Reason::InconsistentPose => "inconsistent_pose",
        }
    }

    /// A sentence describing the reason, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Reason::ForearmTooShortAcrossY => "forearm too short across y_i (|p . y_i| > b)",
            Reason::TooFarInLegPlane => "out of reach in the x_i z_i plane (too far)",
            Reason::TooCloseInLegPlane => "out of reach in the x_i z_i plane (too close)",
            Reason::WristOnShoulderAxis => "wrist on the shoulder axis (theta1 indeterminate)",
            Reason::ForearmsCannotMeet => "the forearms cannot meet (no assembly)",
            Reason::CollinearSphereCentres => "the three sphere centres are collinear",
            Reason::NonFiniteInput => "input is NaN or infinite",
            Reason::SingularJacobian => "the Jacobian to invert is singular at this pose",
            Reason::ClosedFormDegenerate => "the closed form (29) divides by zero (eq. 32)",
            Reason::InconsistentPose => "theta1 and p do not close the leg's loop",
        }
    }
}

/// A failure to compute one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseError {
    /// What went wrong.
    pub reason: Reason,
    /// The leg to blame, 0-based, when the failure is one leg's.
    pub leg: Option<u8>,
    /// By how much the violated constraint is missed, in metres (0 where not applicable).
    pub by: f64,
}

impl PoseError {
    /// A failure of one leg.
    pub fn leg(reason: Reason, leg: usize, by: f64) -> PoseError {
        PoseError {
            reason,
            leg: Some(leg as u8),
            by,
        }
    }
    /// A failure of the whole pose.
    pub fn pose(reason: Reason) -> PoseError {
        PoseError {
            reason,
            leg: None,
            by: 0.0,
        }
    }
    /// The status byte: `reason` in the low nibble, `leg + 1` (0 = no leg) in the high nibble.
    pub fn code(&self) -> u8 {
        let leg = match self.leg {
            Some(l) => l + 1,
            None => 0,
        };
        (self.reason as u8) | (leg << 4)
    }
    /// Splits a status byte into its reason and 0-based leg. `None` for 0 (success) or an
    /// unknown code.
    pub fn decode(code: u8) -> Option<(Reason, Option<u8>)> {
        let reason = Reason::from_code(code & 0x0f)?;
        let leg = match code >> 4 {
            0 => None,
            l => Some(l - 1),
        };
        Some((reason, leg))
    }
}

impl fmt::Display for PoseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.leg {
            Some(l) => {
                // The leg's own axes: "y_i" becomes "y_2" for leg 2.
                write!(f, "leg {}: ", l + 1)?;
                let mut parts = self.reason.describe().split("_i");
                if let Some(first) = parts.next() {
                    f.write_str(first)?;
                }
                for part in parts {
                    write!(f, "_{}{part}", l + 1)?;
                }
            }
            None => f.write_str(self.reason.describe())?,
        }
        if self.by > 0.0 {
            write!(f, ", missed by {:.3e} m", self.by)?;
        }
        Ok(())
    }
}

/// The geometry field an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometryField {
    /// `base_radius`, R.
    BaseRadius,
    /// `platform_radius`, r.
    PlatformRadius,
    /// `upper_arm`, a.
    UpperArm,
    /// `forearm`, b.
    Forearm,
    /// `leg_angles[i]`, 0-based.
    LegAngle(u8),
}

impl GeometryField {
    /// The field's name as the Python API spells it.
    pub fn name(self) -> &'static str {
        match self {
            GeometryField::BaseRadius => "base_radius",
            GeometryField::PlatformRadius => "platform_radius",
            GeometryField::UpperArm => "upper_arm",
            GeometryField::Forearm => "forearm",
            GeometryField::LegAngle(_) => "leg_angles",
        }
    }
}

/// Why a set of dimensions is not a Delta robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GeometryError {
    /// A length or angle is NaN or infinite.
    NotFinite {
        /// The field.
        field: GeometryField,
    },
    /// A length is zero or negative.
    NotPositive {
        /// The field.
        field: GeometryField,
        /// Its value, metres.
        value: f64,
    },
    /// A length outside [`crate::geometry::LENGTH_RANGE`], where fourth powers of the lengths
    /// would leave the range of doubles.
    OutOfRange {
        /// The field.
        field: GeometryField,
        /// Its value, metres.
        value: f64,
    },
    /// Two legs point the same way.
    CoincidentLegs {
        /// First leg, 0-based.
        first: u8,
        /// Second leg, 0-based.
        second: u8,
    },
    /// No actuated angles close the three loops: the arms are too short for the offset
    /// `|R - r|` between shoulders and platform joints.
    CannotAssemble {
        /// `upper_arm + forearm`, metres.
        reach: f64,
        /// `|base_radius - platform_radius|`, metres.
        offset: f64,
    },
}

impl GeometryError {
    /// The field to change.
    pub fn field(&self) -> GeometryField {
        match *self {
            GeometryError::NotFinite { field }
            | GeometryError::NotPositive { field, .. }
            | GeometryError::OutOfRange { field, .. } => field,
            GeometryError::CoincidentLegs { second, .. } => GeometryField::LegAngle(second),
            GeometryError::CannotAssemble { .. } => GeometryField::Forearm,
        }
    }
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            GeometryError::NotFinite { field } => match field {
                GeometryField::LegAngle(i) => write!(f, "leg_angles[{i}] is not finite"),
                _ => write!(f, "{} is not finite", field.name()),
            },
            GeometryError::NotPositive { field, value } => {
                write!(f, "{} must be positive (got {value} m)", field.name())
            }
            GeometryError::OutOfRange { field, value } => {
                let [lo, hi] = crate::geometry::LENGTH_RANGE;
                write!(
                    f,
                    "{} must be between {lo:e} and {hi:e} m (got {value:e} m)",
                    field.name()
                )
            }
            GeometryError::CoincidentLegs { first, second } => write!(
                f,
                "leg_angles[{first}] and leg_angles[{second}] point the same way (legs coincide)"
            ),
            GeometryError::CannotAssemble { reach, offset } => write!(
                f,
                "forearm too short: the robot cannot be assembled anywhere \
                 (upper_arm + forearm = {reach} m < |base_radius - platform_radius| = {offset} m, \
                 and no actuated angles close the three loops)"
            ),
        }
    }
}
