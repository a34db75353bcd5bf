// Rotary delta stepper kinematics through clavel's C library (kinematics: clavel_rotary_delta)
//
// Each stepper's position is its arm's angle theta1 (rad), clavel's exact inverse kinematics of
// its leg (clavel_leg_angle_f64: the knee-out branch, which is the stock rotary_delta's), with
// the reachability checks the closed form of the stock module skips. Built by
// firmware/klipper/install.sh against the checkout's klippy/chelper headers and linked with
// clavel's static library into klippy/chelper/clavel/clavel_rotary_delta.so; the klippy module
// clavel_rotary_delta.py loads it.
//
// Frames: Klipper's (the bed, mm, z up from the bed) is clavel's (the shoulders' plane, in the
// robot's unit) turned by +30 degrees about z and raised by shoulder_height, so a toolhead
// position c is the platform position
//     p = Rz(-30 deg) (c.x, c.y, c.z - shoulder_height) / mm_per_unit
// (clavel.firmware.klipper.klipper_position_mm_to_p, the same operations in the same order, so
// the angles are the Python API's bit for bit when the robots are).
//
// A geometry is 42 doubles, 14 per leg, clavel's frame: shoulder[3], axis[3],
// zero_direction[3], upper_arm, forearm, platform_joint[3] (docs/CONVENTIONS.md, the as-built
// model); its joint limits (NULL for none) 30 doubles: actuator [lo, hi] per leg (6, rad),
// elbow_cone (3, rad), elbow_axis (9), platform_cone (3, rad), platform_axis (9), as
// clavel_limits_f64.

#include <float.h>  // DBL_MAX
#include <math.h>   // NAN, INFINITY
#include <stddef.h> // offsetof
#include <stdlib.h> // malloc
#include <string.h> // memset
#include "compiler.h"  // __visible, container_of
#include "itersolve.h" // struct stepper_kinematics
#include "trapq.h"     // struct move
#include "clavel.h"    // clavel_robot_f64, clavel_leg_angle_f64

#define COS30 0.8660254037844386 // sqrt(3) / 2, as clavel's Python (math.sqrt(3.0) / 2.0)
#define SIN30 0.5

// The robot's frame of a toolhead position (see the top of the file).
static inline void
to_robot(double shoulder_height, double mm_per_unit, double x, double y, double z,
         double p[3])
{
    double zz = z - shoulder_height;
    p[0] = (x * COS30 - y * -SIN30) / mm_per_unit;
    p[1] = (x * -SIN30 + y * COS30) / mm_per_unit;
    p[2] = zz / mm_per_unit;
}

// ... and back: c = Rz(+30 deg) (mm_per_unit p) + (0, 0, shoulder_height).
static inline void
to_klipper(double shoulder_height, double mm_per_unit, const double p[3], double c[3])
{
    double q0 = mm_per_unit * p[0], q1 = mm_per_unit * p[1], q2 = mm_per_unit * p[2];
    c[0] = q0 * COS30 - q1 * SIN30;
    c[1] = q0 * SIN30 + q1 * COS30;
    c[2] = q2 + shoulder_height;
}

// The robot of 42 doubles (and 30 of limits, or NULL), through the library's constructor
// (which validates them).
static int
robot_of(const double legs[42], const double *limits, clavel_robot_f64 *robot)
{
    clavel_limits_f64 lim;
    if (limits) {
        for (int i = 0; i < 3; i++) {
            lim.actuator[i][0] = limits[2 * i];
            lim.actuator[i][1] = limits[2 * i + 1];
            lim.elbow_cone[i] = limits[6 + i];
            lim.platform_cone[i] = limits[18 + i];
            for (int k = 0; k < 3; k++) {
                lim.elbow_axis[i][k] = limits[9 + 3 * i + k];
                lim.platform_axis[i][k] = limits[21 + 3 * i + k];
            }
        }
    }
    clavel_leg_f64 l[3];
    for (int i = 0; i < 3; i++) {
        const double *v = legs + 14 * i;
        for (int k = 0; k < 3; k++) {
            l[i].shoulder[k] = v[k];
            l[i].axis[k] = v[3 + k];
            l[i].zero_direction[k] = v[6 + k];
            l[i].platform_joint[k] = v[11 + k];
        }
        l[i].upper_arm = v[9];
        l[i].forearm = v[10];
    }
    return clavel_robot_from_legs_f64(l, limits ? &lim : NULL, robot);
}

static int
frame_ok(double shoulder_height, double mm_per_unit)
{
    return isfinite(shoulder_height) && isfinite(mm_per_unit) && mm_per_unit > 0.;
}


/****************************************************************
 * The stepper callback
 ****************************************************************/

struct clavel_rotary_stepper {
    struct stepper_kinematics sk;
    clavel_robot_f64 robot;
    int leg;
    double shoulder_height, mm_per_unit;
    // Calls the library answered with a status other than CLAVEL_OK, and the last such status
    // (written by the step generation thread, read by the klippy module's timer).
    int failures, last_status;
};
_Static_assert(offsetof(struct clavel_rotary_stepper, sk) == 0,
               "free(sk) must free the whole struct");

// The arm angle at the move's position at move_time. Where the leg cannot reach the position
// (or the input is not finite) the stepper holds its last commanded angle and the failure is
// counted (clavel_rotary_delta_stepper_failures), instead of a NaN entering the step solver.
static double
clavel_rotary_stepper_calc_position(struct stepper_kinematics *sk, struct move *m,
                                    double move_time)
{
    struct clavel_rotary_stepper *rs = container_of(sk, struct clavel_rotary_stepper, sk);
    // The move's position at move_time: start_pos + axes_r (start_v + half_accel t) t
    // (trapq.h's move_get_coord, which c_helper.so does not export).
    double d = (m->start_v + m->half_accel * move_time) * move_time;
    double p[3], theta1;
    to_robot(rs->shoulder_height, rs->mm_per_unit, m->start_pos.x + m->axes_r.x * d,
             m->start_pos.y + m->axes_r.y * d, m->start_pos.z + m->axes_r.z * d, p);
    int status = clavel_leg_angle_f64(&rs->robot, rs->leg, p[0], p[1], p[2], &theta1);
    if (status != CLAVEL_OK) {
        __atomic_add_fetch(&rs->failures, 1, __ATOMIC_RELAXED);
        __atomic_store_n(&rs->last_status, status, __ATOMIC_RELAXED);
        return sk->commanded_pos;
    }
    return theta1;
}

// The stepper kinematics of leg `leg` (0, 1, 2: stepper_a, b, c) of the general geometry
// `legs` (42 doubles, above) with joint limits `limits` (30 doubles, or NULL), Klipper's frame
// given by shoulder_height (mm) and mm_per_unit (1000 for a robot in metres). NULL when the
// geometry is not a robot or an argument is bad. Freed with free() (sk is the first member,
// as Klipper's stock kinematics do it).
struct stepper_kinematics * __visible
clavel_rotary_delta_stepper_alloc(const double legs[42], const double *limits, int leg,
                                  double shoulder_height, double mm_per_unit)
{
    if (!legs || leg < 0 || leg > 2 || !frame_ok(shoulder_height, mm_per_unit))
        return NULL;
    struct clavel_rotary_stepper *rs = malloc(sizeof(*rs));
    if (!rs)
        return NULL;
    memset(rs, 0, sizeof(*rs));
    if (robot_of(legs, limits, &rs->robot) != CLAVEL_OK) {
        free(rs);
        return NULL;
    }
    rs->leg = leg;
    rs->shoulder_height = shoulder_height;
    rs->mm_per_unit = mm_per_unit;
    rs->last_status = CLAVEL_OK;
    rs->sk.calc_position_cb = clavel_rotary_stepper_calc_position;
    rs->sk.active_flags = AF_X | AF_Y | AF_Z;
    return &rs->sk;
}

// How many positions the stepper could not reach since it was made; the last one's status in
// *last_status (when not NULL).
int __visible
clavel_rotary_delta_stepper_failures(struct stepper_kinematics *sk, int *last_status)
{
    struct clavel_rotary_stepper *rs = container_of(sk, struct clavel_rotary_stepper, sk);
    if (last_status)
        *last_status = __atomic_load_n(&rs->last_status, __ATOMIC_RELAXED);
    return __atomic_load_n(&rs->failures, __ATOMIC_RELAXED);
}


/****************************************************************
 * The kinematics module's queries, in Klipper's frame
 ****************************************************************/

struct clavel_klipper {
    clavel_robot_f64 robot;
    double shoulder_height, mm_per_unit;
    double *rin, *rout; // the certified envelope's table (owned), or NULL
    clavel_envelope_f64 envelope;
};

// The robot of `legs` and `limits` (NULL: none) in Klipper's frame; NULL (and the library's
// status in *status) when the geometry is not a robot. Freed with clavel_klipper_free.
struct clavel_klipper * __visible
clavel_klipper_alloc(const double legs[42], const double *limits, double shoulder_height,
                     double mm_per_unit, int *status)
{
    int res = CLAVEL_BAD_INPUT;
    struct clavel_klipper *k = NULL;
    if (legs && frame_ok(shoulder_height, mm_per_unit)) {
        k = malloc(sizeof(*k));
        if (k) {
            memset(k, 0, sizeof(*k));
            res = robot_of(legs, limits, &k->robot);
            if (res != CLAVEL_OK) {
                free(k);
                k = NULL;
            } else {
                k->shoulder_height = shoulder_height;
                k->mm_per_unit = mm_per_unit;
            }
        }
    }
    if (status)
        *status = res;
    return k;
}

void __visible
clavel_klipper_free(struct clavel_klipper *k)
{
    if (!k)
        return;
    free(k->rin);
    free(k->rout);
    free(k);
}

// Takes a copy of a certified envelope's table (clavel's frame, the robot's unit): `len`
// pieces each of rin and rout, slab-major (clavel_envelope_f64). CLAVEL_BAD_INPUT unless the
// table fits its layout.
int __visible
clavel_klipper_set_envelope(struct clavel_klipper *k, double z0, double dz, int slabs,
                            int sectors, const double *rin, const double *rout, int len)
{
    if (!k || !rin || !rout || len <= 0 || slabs <= 0 || sectors <= 0)
        return CLAVEL_BAD_INPUT;
    double *a = malloc(sizeof(double) * (size_t)len), *b = malloc(sizeof(double) * (size_t)len);
    if (!a || !b) {
        free(a);
        free(b);
        return CLAVEL_BAD_INPUT;
    }
    memcpy(a, rin, sizeof(double) * (size_t)len);
    memcpy(b, rout, sizeof(double) * (size_t)len);
    clavel_envelope_f64 env = {z0, dz, (size_t)slabs, (size_t)sectors, a, b, (size_t)len};
    double probe[3] = {0., 0., z0};
    int inside;
    // The library checks the table's layout and lengths on every query: ask one.
    int res = clavel_envelope_contains_f64(&env, probe, &inside);
    if (res != CLAVEL_OK) {
        free(a);
        free(b);
        return res;
    }
    free(k->rin);
    free(k->rout);
    k->rin = a;
    k->rout = b;
    k->envelope = env;
    return CLAVEL_OK;
}

// The arm angle of leg `leg` at the toolhead position (x, y, z).
int __visible
clavel_klipper_leg_angle(const struct clavel_klipper *k, int leg, double x, double y,
                         double z, double *theta1)
{
    if (!k || !theta1)
        return CLAVEL_BAD_INPUT;
    double p[3];
    to_robot(k->shoulder_height, k->mm_per_unit, x, y, z, p);
    return clavel_leg_angle_f64(&k->robot, leg, p[0], p[1], p[2], theta1);
}

// The toolhead position of the arm angles (the platform below the shoulders).
int __visible
clavel_klipper_fk(const struct clavel_klipper *k, const double theta1[3], double pos[3])
{
    if (!k || !theta1 || !pos)
        return CLAVEL_BAD_INPUT;
    double p[3];
    int res = clavel_fk_f64(&k->robot, theta1, 0, p);
    if (res != CLAVEL_OK)
        return res;
    to_klipper(k->shoulder_height, k->mm_per_unit, p, pos);
    return CLAVEL_OK;
}

// The largest speed (mm/s) and tangential acceleration (mm/s^2) of the straight move from
// start to end keeping every arm's rate within max_rate (rad/s) and its acceleration within
// max_accel (rad/s^2), each INFINITY for no limit (then INFINITY comes back). The
// acceleration limit is shared: half for the speed's part (theta'' v^2 <= max_accel / 2,
// clavel_segment_speed_f64's acceleration limit at a constant feed rate) and half for the
// tangential part (|theta'| a <= max_accel / 2, which is clavel_segment_speed_f64's rate
// limit with max_accel / 2 for the rate), so that any speed up to *speed with any
// acceleration up to *accel keeps |theta' a + theta'' v^2| <= max_accel. Sampled along the
// move with a first-order bound between the samples (clavel_segment_speed_f64).
int __visible
clavel_klipper_segment_limits(const struct clavel_klipper *k, const double start[3],
                              const double end[3], double max_rate, double max_accel,
                              double *speed, double *accel)
{
    if (!k || !start || !end || !speed || !accel)
        return CLAVEL_BAD_INPUT;
    double p0[3], p1[3];
    to_robot(k->shoulder_height, k->mm_per_unit, start[0], start[1], start[2], p0);
    to_robot(k->shoulder_height, k->mm_per_unit, end[0], end[1], end[2], p1);
    double half = .5 * max_accel; // INFINITY stays INFINITY
    double rate3[3] = {max_rate, max_rate, max_rate}, half3[3] = {half, half, half};
    double none3[3] = {INFINITY, INFINITY, INFINITY};
    double v = DBL_MAX, a = DBL_MAX;
    int res = CLAVEL_OK;
    if (max_rate != INFINITY || half != INFINITY)
        res = clavel_segment_speed_f64(&k->robot, p0, p1, rate3, half3, 0, &v);
    if (res == CLAVEL_OK && half != INFINITY)
        res = clavel_segment_speed_f64(&k->robot, p0, p1, half3, none3, 0, &a);
    if (res != CLAVEL_OK)
        return res;
    // DBL_MAX: no limit binds.
    *speed = v == DBL_MAX ? INFINITY : v * k->mm_per_unit;
    *accel = a == DBL_MAX ? INFINITY : a * k->mm_per_unit;
    return CLAVEL_OK;
}

// Whether the straight move from start to end stays in the certified envelope: CLAVEL_OK
// (out = end) when it does (or no envelope is set), else CLAVEL_OUTSIDE_ENVELOPE with out the
// last certified point of the move (NaN when start is outside).
int __visible
clavel_klipper_clip(const struct clavel_klipper *k, const double start[3], const double end[3],
                    double out[3])
{
    if (!k || !start || !end || !out)
        return CLAVEL_BAD_INPUT;
    memcpy(out, end, 3 * sizeof(double));
    if (!k->rin)
        return CLAVEL_OK;
    double p0[3], p1[3], q[3];
    to_robot(k->shoulder_height, k->mm_per_unit, start[0], start[1], start[2], p0);
    to_robot(k->shoulder_height, k->mm_per_unit, end[0], end[1], end[2], p1);
    int res = clavel_envelope_clip_f64(&k->envelope, p0, p1, q);
    if (res == CLAVEL_OUTSIDE_ENVELOPE) { // the move starts outside
        out[0] = out[1] = out[2] = NAN;
        return res;
    }
    if (res != CLAVEL_OK)
        return res;
    if (q[0] == p1[0] && q[1] == p1[1] && q[2] == p1[2])
        return CLAVEL_OK; // the whole move is inside
    to_klipper(k->shoulder_height, k->mm_per_unit, q, out);
    return CLAVEL_OUTSIDE_ENVELOPE;
}

// The paper's legs at leg angles 0, 120, 240 degrees (Klipper's default stepper angles 30,
// 150, 270) of radii R, r and each leg's arm lengths, as 42 doubles: the library's own sines
// and cosines (clavel_paper_robot_f64), so the robot is clavel's Python API's bit for bit.
int __visible
clavel_klipper_paper_legs(double base_radius, double platform_radius, const double upper[3],
                          const double lower[3], double legs[42])
{
    if (!upper || !lower || !legs)
        return CLAVEL_BAD_INPUT;
    clavel_robot_f64 r;
    int res = clavel_paper_robot_f64(base_radius, platform_radius, upper[0], lower[0], &r);
    if (res != CLAVEL_OK)
        return res;
    for (int i = 0; i < 3; i++) {
        double *v = legs + 14 * i;
        const clavel_leg_f64 *l = &r.legs[i];
        for (int k = 0; k < 3; k++) {
            v[k] = l->shoulder[k];
            v[3 + k] = l->axis[k];
            v[6 + k] = l->zero_direction[k];
            v[11 + k] = l->platform_joint[k];
        }
        v[9] = upper[i];
        v[10] = lower[i];
    }
    return CLAVEL_OK;
}

// The name of a status code, for messages.
const char * __visible
clavel_klipper_status_name(int status)
{
    switch (status) {
    case CLAVEL_OK: return "ok";
    case CLAVEL_UNREACHABLE: return "unreachable";
    case CLAVEL_JOINT_LIMIT: return "outside a joint limit";
    case CLAVEL_SINGULAR: return "singular";
    case CLAVEL_NEAR_SINGULAR: return "near a singularity";
    case CLAVEL_BAD_INPUT: return "bad input";
    case CLAVEL_OUTSIDE_ENVELOPE: return "outside the certified envelope";
    default: return "unknown status";
    }
}
