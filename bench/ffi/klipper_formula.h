/* The baseline of the speed bench: the arm angle of Klipper's rotary delta (its
 * kin_rotary_delta.c), transcribed as a formula in double precision, without any check
 * (no reachability test, no division guard, no joint limits), the way Klipper evaluates it for
 * every step. The constants are Klipper's per-stepper ones: shoulder_radius (R - r),
 * shoulder_height, the stepper's angle, the squared arm lengths. */
#ifndef CLAVEL_BENCH_KLIPPER_FORMULA_H
#define CLAVEL_BENCH_KLIPPER_FORMULA_H

struct klipper_arm {
    double cos_angle, sin_angle;   /* of the stepper's angle (bed frame) */
    double shoulder_radius;        /* R - r */
    double shoulder_height;        /* the shoulders' height above the bed */
    double upper2, lower2;         /* upper_arm_length^2, lower_arm_length^2 */
};

void klipper_arm_init(struct klipper_arm *arm, double shoulder_radius, double shoulder_height,
                      double angle_rad, double upper_arm, double lower_arm);

/* The stepper's arm angle (rad, positive up) for the toolhead at (x, y, z) in the bed frame. */
double klipper_arm_angle(const struct klipper_arm *arm, double x, double y, double z);

#endif
