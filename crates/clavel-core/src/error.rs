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
    /// The paper's virtual tripod and intermediate Jacobians are defined for its robot (equal
    /// legs on a circle); this robot has general legs.
    NotIdealLegs = 11,
    /// A joint limit: the actuated angle is outside the actuator's range.
    ActuatorLimit = 12,
    /// A joint limit: the forearm leaves the cone of its arm-side (elbow) joint.
    ElbowConeLimit = 13,
    /// A joint limit: the forearm leaves the cone of its platform-side joint.
    PlatformConeLimit = 14,
}

impl Reason {
    /// Every reason, in code order.
    pub const ALL: [Reason; 14] = [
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
        Reason::NotIdealLegs,
        Reason::ActuatorLimit,
        Reason::ElbowConeLimit,
        Reason::PlatformConeLimit,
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
            Reason::NotIdealLegs => "not_ideal_legs",
            Reason::ActuatorLimit => "actuator_limit",
            Reason::ElbowConeLimit => "elbow_cone_limit",
            Reason::PlatformConeLimit => "platform_cone_limit",
        }
    }

    /// The unit of [`PoseError::by`] for this reason: `"rad"` for joint limits, `"m"` otherwise.
    pub fn miss_unit(self) -> &'static str {
        match self {
            Reason::ActuatorLimit | Reason::ElbowConeLimit | Reason::PlatformConeLimit => "rad",
            _ => "m",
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
            Reason::NotIdealLegs => {
                "defined for the paper's robot only (equal legs on a circle); this robot has general legs"
            }
            Reason::ActuatorLimit => "actuated angle theta1_i outside the actuator's range",
            Reason::ElbowConeLimit => "forearm outside the cone of its elbow joint",
            Reason::PlatformConeLimit => "forearm outside the cone of its platform joint",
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
    /// By how much the violated constraint is missed: metres, or radians for a joint limit
    /// ([`Reason::miss_unit`]); 0 where not applicable.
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
            write!(f, ", missed by {:.3e} {}", self.by, self.reason.miss_unit())?;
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
    /// Leg i's shoulder point A_i.
    Shoulder(u8),
    /// Leg i's actuator axis.
    Axis(u8),
    /// Leg i's upper-arm direction at theta1 = 0.
    ZeroDirection(u8),
    /// Leg i's upper arm a_i.
    LegUpperArm(u8),
    /// Leg i's forearm b_i.
    LegForearm(u8),
    /// Leg i's platform joint c_i.
    PlatformJoint(u8),
    /// Leg i's actuator range.
    ActuatorRange(u8),
    /// Leg i's elbow cone.
    ElbowCone(u8),
    /// Leg i's elbow joint axis.
    ElbowAxis(u8),
    /// Leg i's platform cone.
    PlatformCone(u8),
    /// Leg i's platform joint axis.
    PlatformAxis(u8),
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
            GeometryField::Shoulder(_) => "shoulder",
            GeometryField::Axis(_) => "axis",
            GeometryField::ZeroDirection(_) => "zero_direction",
            GeometryField::LegUpperArm(_) => "upper_arm",
            GeometryField::LegForearm(_) => "forearm",
            GeometryField::PlatformJoint(_) => "platform_joint",
            GeometryField::ActuatorRange(_) => "actuator_range",
            GeometryField::ElbowCone(_) => "elbow_cone",
            GeometryField::ElbowAxis(_) => "elbow_axis",
            GeometryField::PlatformCone(_) => "platform_cone",
            GeometryField::PlatformAxis(_) => "platform_axis",
        }
    }

    /// The 0-based leg a per-leg field belongs to (`None` for the paper's shared dimensions;
    /// `leg_angles[i]` is leg i's).
    pub fn leg(self) -> Option<u8> {
        match self {
            GeometryField::BaseRadius
            | GeometryField::PlatformRadius
            | GeometryField::UpperArm
            | GeometryField::Forearm => None,
            GeometryField::LegAngle(i)
            | GeometryField::Shoulder(i)
            | GeometryField::Axis(i)
            | GeometryField::ZeroDirection(i)
            | GeometryField::LegUpperArm(i)
            | GeometryField::LegForearm(i)
            | GeometryField::PlatformJoint(i)
            | GeometryField::ActuatorRange(i)
            | GeometryField::ElbowCone(i)
            | GeometryField::ElbowAxis(i)
            | GeometryField::PlatformCone(i)
            | GeometryField::PlatformAxis(i) => Some(i),
        }
    }
}

/// A field named with its leg, "leg 2 forearm", for messages.
struct Named(GeometryField);

impl fmt::Display for Named {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            GeometryField::LegAngle(_) => f.write_str(self.0.name()),
            field => match field.leg() {
                Some(i) => write!(f, "leg {} {}", i + 1, field.name()),
                None => f.write_str(field.name()),
            },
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
    /// A length outside [`crate::consts::LENGTH_RANGE`], where fourth powers of the lengths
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
    /// A direction (an axis) is zero.
    ZeroVector {
        /// The field.
        field: GeometryField,
    },
    /// A leg's zero direction is not perpendicular to its axis.
    NotPerpendicular {
        /// The leg, 0-based.
        leg: u8,
        /// The cosine of the angle between them.
        cos: f64,
    },
    /// An actuator range whose lower end is not below its upper end.
    EmptyRange {
        /// The leg, 0-based.
        leg: u8,
        /// Lower end, radians.
        lo: f64,
        /// Upper end, radians.
        hi: f64,
    },
    /// A cone angle that is not positive.
    BadCone {
        /// The field.
        field: GeometryField,
        /// Its value, radians.
        value: f64,
    },
    /// General legs with which no actuated angles close the three loops.
    LegsCannotAssemble {
        /// The largest `upper_arm + forearm`, metres.
        reach: f64,
        /// The largest |A_i - c_i|, metres.
        offset: f64,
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
            | GeometryError::OutOfRange { field, .. }
            | GeometryError::ZeroVector { field }
            | GeometryError::BadCone { field, .. } => field,
            GeometryError::NotPerpendicular { leg, .. } => GeometryField::ZeroDirection(leg),
            GeometryError::EmptyRange { leg, .. } => GeometryField::ActuatorRange(leg),
            GeometryError::CoincidentLegs { second, .. } => GeometryField::LegAngle(second),
            GeometryError::CannotAssemble { .. } => GeometryField::Forearm,
            GeometryError::LegsCannotAssemble { .. } => GeometryField::LegForearm(0),
        }
    }
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            GeometryError::NotFinite { field } => match field {
                GeometryField::LegAngle(i) => write!(f, "leg_angles[{i}] is not finite"),
                _ => write!(f, "{} is not finite", Named(field)),
            },
            GeometryError::NotPositive { field, value } => {
                write!(f, "{} must be positive (got {value} m)", Named(field))
            }
            GeometryError::OutOfRange { field, value } => {
                let [lo, hi] = crate::consts::LENGTH_RANGE;
                match field {
                    GeometryField::Shoulder(_) | GeometryField::PlatformJoint(_) => write!(
                        f,
                        "{}: coordinates must not exceed {hi:e} m in magnitude (got {value:e} m)",
                        Named(field)
                    ),
                    _ => write!(
                        f,
                        "{} must be between {lo:e} and {hi:e} m (got {value:e} m)",
                        Named(field)
                    ),
                }
            }
            GeometryError::ZeroVector { field } => {
                write!(f, "{} must be a non-zero direction", Named(field))
            }
            GeometryError::NotPerpendicular { leg, cos } => write!(
                f,
                "leg {}: zero_direction must be perpendicular to the axis (cos of the angle \
                 between them is {cos:e})",
                leg + 1
            ),
            GeometryError::EmptyRange { leg, lo, hi } => write!(
                f,
                "leg {}: actuator_range must have its lower end below its upper end \
                 (got {lo} to {hi} rad)",
                leg + 1
            ),
            GeometryError::BadCone { field, value } => {
                write!(
                    f,
                    "{} must be a positive angle (got {value} rad)",
                    Named(field)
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
            GeometryError::LegsCannotAssemble { reach, offset } => write!(
                f,
                "the legs cannot be assembled anywhere: no actuated angles close the three loops \
                 (largest upper_arm + forearm = {reach} m, largest |shoulder - platform_joint| \
                 = {offset} m)"
            ),
        }
    }
}
