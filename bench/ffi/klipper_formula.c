/* Klipper's rotary-delta arm angle as a formula (see klipper_formula.h).
 *
 * In the plane of one arm take u along the shoulder's radial line (from the shoulder outward),
 * w up from the shoulder and t across the plane. The elbow E = (eu, ew) lies on two circles:
 *     eu^2 + ew^2 = a^2                                      (the upper arm, length a)
 *     (u - eu)^2 + (w - ew)^2 = b^2 - t^2                    (the forearm b, projected on the plane)
 * Their difference is a line, eu u + ew w = k with k = (u^2 + w^2 + a^2 - (b^2 - t^2)) / 2,
 * written ew = c1 - c2 eu (c1 = k / w, c2 = u / w). Put into the first circle:
 *     (1 + c2^2) eu^2 - 2 c1 c2 eu + c1^2 - a^2 = 0,
 * whose larger root (the elbow outward) is eu = (c1 c2 + sqrt((1 + c2^2) a^2 - c1^2)) / (1 + c2^2).
 * The angle is atan2(ew, eu); atan2 does not need the common factor 1 / (1 + c2^2), so both
 * coordinates are kept scaled by (1 + c2^2): one division, one square root, one atan2. */
#include "klipper_formula.h"

#include <math.h>

void klipper_arm_init(struct klipper_arm *arm, double shoulder_radius, double shoulder_height,
                      double angle_rad, double upper_arm, double lower_arm)
{
    arm->cos_angle = cos(angle_rad);
    arm->sin_angle = sin(angle_rad);
    arm->shoulder_radius = shoulder_radius;
    arm->shoulder_height = shoulder_height;
    arm->upper2 = upper_arm * upper_arm;
    arm->lower2 = lower_arm * lower_arm;
}

double klipper_arm_angle(const struct klipper_arm *arm, double x, double y, double z)
{
    /* The toolhead in the arm's frame: across (t), radial from the shoulder (u), up (w). */
    double t = y * arm->cos_angle - x * arm->sin_angle;
    double u = x * arm->cos_angle + y * arm->sin_angle - arm->shoulder_radius;
    double w = z - arm->shoulder_height;
    double rho2 = arm->lower2 - t * t;          /* the forearm's projection on the plane, squared */
    double inv_w = 1.0 / w;
    double c1 = 0.5 * inv_w * (u * u + w * w + arm->upper2 - rho2);
    double c2 = u * inv_w;
    double s = 1.0 + c2 * c2;
    double eu = c1 * c2 + sqrt(s * arm->upper2 - c1 * c1);  /* scaled by s */
    double ew = c1 * s - c2 * eu;                            /* scaled by s */
    return atan2(ew, eu);
}
