/* The C library against the conformance vectors of the Python package (python3 -m
 * clavel.conformance OUT.json): every function, f64 to 1e-12 and f32 to its documented bound,
 * every status, and arbitrary bytes in the robot structs.
 *
 *   conformance VECTORS.json
 *
 * Prints one line per kind of check ("ik_f64: 2368 checks, 0 failed") and a total; exits 0 when
 * nothing failed, 1 otherwise (the first failures are described on stderr), 2 on a usage or
 * file error. Built by tests/c/test_c_library.py with -std=c11 -Wall -Wextra -Werror under
 * AddressSanitizer and UBSan. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clavel.h"
#include "json.h"

/* The families of functions checked: every one the header declares (a missing function is a
 * compile error). */
#define CLAVEL_TEST_F32 1
#define CLAVEL_TEST_JACOBIANS 1
#define CLAVEL_TEST_ENVELOPE 1
#define CLAVEL_TEST_ENVELOPE_F32 1
#define CLAVEL_TEST_FIRMWARE 1

/* f64: the Python API's answers to 1e-12 (absolute, radians and metres; relative for values
 * above 1). */
#define F64_TOL 1e-12
/* f32: the documented bound of an answer the f32 functions give (docs/FFI.md): 1 urad and
 * 1 um (the vectors' lengths are in metres), where they answer at all; near a singularity they
 * answer CLAVEL_NEAR_SINGULAR instead. */
#define F32_ANGLE_TOL 1e-6
#define F32_LENGTH_TOL 1e-6

/* -- tallies ---------------------------------------------------------------------------------- */
enum kind { K_STATUS_NAMES, K_CTOR_F64, K_CTOR_F32, K_IK_F64, K_IK_F32, K_FK_F64, K_FK_F32, K_LEG_F64, K_LEG_F32,
            K_JAC_F64, K_JAC_F32, K_SEG_F64, K_SEG_F32, K_ENV_F64, K_ENV_F32, K_BAD, K_BYTES, K_COUNT };
static const char *const kind_name[K_COUNT] = {"status_names", "constructors_f64", "constructors_f32", "ik_f64",
                                               "ik_f32", "fk_f64", "fk_f32", "leg_angle_f64", "leg_angle_f32",
                                               "jacobians_f64", "jacobians_f32", "segment_speed_f64",
                                               "segment_speed_f32", "envelope_f64", "envelope_f32",
                                               "bad_input", "arbitrary_bytes"};
static long checks[K_COUNT], failures[K_COUNT];
static long shown;
static const char *robot_name = "";

static int check(enum kind k, int ok, const char *fmt, ...)
{
    checks[k]++;
    if (ok)
        return 1;
    failures[k]++;
    if (shown++ < 40) {
        va_list ap;
        va_start(ap, fmt);
        fprintf(stderr, "FAIL %s [%s]: ", kind_name[k], robot_name);
        vfprintf(stderr, fmt, ap);
        fputc('\n', stderr);
        va_end(ap);
    }
    return 0;
}

/* -- reading the vectors ---------------------------------------------------------------------- */
static int bad_file;

static double num(const struct json *v)
{
    if (v && v->kind == JSON_NUMBER)
        return v->number;
    if (v && v->kind == JSON_STRING) {
        if (strcmp(v->string, "nan") == 0)
            return NAN;
        if (strcmp(v->string, "inf") == 0)
            return INFINITY;
        if (strcmp(v->string, "-inf") == 0)
            return -INFINITY;
    }
    bad_file = 1;
    return NAN;
}

static void vec(const struct json *v, double *out, size_t n)
{
    if (!v || v->kind != JSON_ARRAY || v->len != n) {
        bad_file = 1;
        for (size_t i = 0; i < n; i++)
            out[i] = NAN;
        return;
    }
    for (size_t i = 0; i < n; i++)
        out[i] = num(&v->items[i]);
}

static const char *str(const struct json *v)
{
    if (v && v->kind == JSON_STRING)
        return v->string;
    bad_file = 1;
    return "";
}

static long integer(const struct json *v)
{
    if (v && v->kind == JSON_NUMBER)
        return (long)v->number;
    bad_file = 1;
    return 0;
}

static const struct json *field(const struct json *obj, const char *key)
{
    const struct json *v = json_get(obj, key);
    if (!v)
        bad_file = 1;
    return v;
}

static size_t count(const struct json *arr)
{
    return arr && arr->kind == JSON_ARRAY ? arr->len : 0;
}

/* -- statuses --------------------------------------------------------------------------------- */
static const struct {
    const char *name;
    int code;
} statuses[] = {
    {"CLAVEL_OK", CLAVEL_OK},
    {"CLAVEL_UNREACHABLE", CLAVEL_UNREACHABLE},
    {"CLAVEL_JOINT_LIMIT", CLAVEL_JOINT_LIMIT},
    {"CLAVEL_SINGULAR", CLAVEL_SINGULAR},
    {"CLAVEL_NEAR_SINGULAR", CLAVEL_NEAR_SINGULAR},
    {"CLAVEL_BAD_INPUT", CLAVEL_BAD_INPUT},
    {"CLAVEL_OUTSIDE_ENVELOPE", CLAVEL_OUTSIDE_ENVELOPE},
};
#define N_STATUSES (sizeof statuses / sizeof statuses[0])

static int status_code(const char *name)
{
    for (size_t i = 0; i < N_STATUSES; i++)
        if (strcmp(statuses[i].name, name) == 0)
            return statuses[i].code;
    bad_file = 1;
    return -1;
}

static const char *status_text(int code)
{
    for (size_t i = 0; i < N_STATUSES; i++)
        if (statuses[i].code == code)
            return statuses[i].name;
    return "(not a status)";
}

static void check_status_names(const struct json *root)
{
    const struct json *names = field(root, "status_names");
    check(K_STATUS_NAMES, count(names) == N_STATUSES && CLAVEL_STATUS_COUNT == (int)N_STATUSES,
          "the vectors name %zu statuses, the header %d", count(names), CLAVEL_STATUS_COUNT);
    for (size_t i = 0; i < count(names); i++) {
        const char *name = str(json_at(names, i));
        check(K_STATUS_NAMES, status_code(name) == (int)i, "%s is %d in the header, %zu in the vectors", name,
              status_code(name), i);
        const char *lib = clavel_status_name((int)i);
        check(K_STATUS_NAMES, lib && strcmp(lib, name) == 0, "clavel_status_name(%zu) = %s, not %s", i,
              lib ? lib : "NULL", name);
    }
    const char *unknown[2] = {clavel_status_name(-1), clavel_status_name(CLAVEL_STATUS_COUNT)};
    for (int i = 0; i < 2; i++)
        check(K_STATUS_NAMES, unknown[i] && strcmp(unknown[i], "CLAVEL_UNKNOWN_STATUS") == 0,
              "clavel_status_name of an unknown status is %s", unknown[i] ? unknown[i] : "NULL");
}

/* -- comparisons ------------------------------------------------------------------------------ */
static int close64(double got, double want)
{
    double scale = fabs(want) > 1.0 ? fabs(want) : 1.0;
    return isfinite(got) && fabs(got - want) <= F64_TOL * scale;
}

static double worst_abs(const double *got, const double *want, size_t n)
{
    double w = 0.0;
    for (size_t i = 0; i < n; i++) {
        double e = fabs(got[i] - want[i]);
        if (!(e <= w))
            w = e; /* NaN propagates as the worst */
    }
    return w;
}

static int all_close64(const double *got, const double *want, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!close64(got[i], want[i]))
            return 0;
    return 1;
}

/* Where the f64 answer is `want`, the f32 function may give the same status, or
 * CLAVEL_NEAR_SINGULAR instead of an answer it cannot give to its bound. */
static inline int f32_status_ok(int got, int want)
{
    return got == want || got == CLAVEL_NEAR_SINGULAR;
}

/* The largest f32 errors seen where the f32 functions answered (reported, and bounded). */
static double f32_angle_err, f32_length_err;
static long f32_near_singular, f32_answers;

#define SENTINEL 12345.0

/* -- robots ----------------------------------------------------------------------------------- */
struct robots {
    clavel_robot_f64 r64;
    clavel_robot_f32 r32;
    int ok;   /* the f64 robot is built */
    int ok32; /* the f32 robot is built */
};

static void read_legs(const struct json *entry, clavel_leg_f64 legs[3], clavel_leg_f32 legs32[3])
{
    const struct json *arr = field(entry, "legs");
    for (size_t i = 0; i < 3; i++) {
        const struct json *leg = json_at(arr, i);
        clavel_leg_f64 *l = &legs[i];
        vec(field(leg, "shoulder"), l->shoulder, 3);
        vec(field(leg, "axis"), l->axis, 3);
        vec(field(leg, "zero_direction"), l->zero_direction, 3);
        l->upper_arm = num(field(leg, "upper_arm"));
        l->forearm = num(field(leg, "forearm"));
        vec(field(leg, "platform_joint"), l->platform_joint, 3);
        clavel_leg_f32 *m = &legs32[i];
        for (int j = 0; j < 3; j++) {
            m->shoulder[j] = (float)l->shoulder[j];
            m->axis[j] = (float)l->axis[j];
            m->zero_direction[j] = (float)l->zero_direction[j];
            m->platform_joint[j] = (float)l->platform_joint[j];
        }
        m->upper_arm = (float)l->upper_arm;
        m->forearm = (float)l->forearm;
    }
}

/* 0: no limits in the vectors; 1: filled. */
static int read_limits(const struct json *entry, clavel_limits_f64 *lim, clavel_limits_f32 *lim32)
{
    const struct json *v = json_get(entry, "limits");
    if (!v || v->kind == JSON_NULL)
        return 0;
    for (size_t i = 0; i < 3; i++) {
        vec(json_at(field(v, "actuator"), i), lim->actuator[i], 2);
        lim->elbow_cone[i] = num(json_at(field(v, "elbow_cone"), i));
        lim->platform_cone[i] = num(json_at(field(v, "platform_cone"), i));
        vec(json_at(field(v, "elbow_axis"), i), lim->elbow_axis[i], 3);
        vec(json_at(field(v, "platform_axis"), i), lim->platform_axis[i], 3);
        for (int j = 0; j < 2; j++)
            lim32->actuator[i][j] = (float)lim->actuator[i][j];
        lim32->elbow_cone[i] = (float)lim->elbow_cone[i];
        lim32->platform_cone[i] = (float)lim->platform_cone[i];
        for (int j = 0; j < 3; j++) {
            lim32->elbow_axis[i][j] = (float)lim->elbow_axis[i][j];
            lim32->platform_axis[i][j] = (float)lim->platform_axis[i][j];
        }
    }
    return 1;
}

static struct robots build(const struct json *entry)
{
    struct robots out;
    memset(&out, 0, sizeof out);
    clavel_leg_f64 legs[3];
    clavel_leg_f32 legs32[3];
    clavel_limits_f64 lim;
    clavel_limits_f32 lim32;
    read_legs(entry, legs, legs32);
    int limited = read_limits(entry, &lim, &lim32);
    int s = clavel_robot_from_legs_f64(legs, limited ? &lim : NULL, &out.r64);
    check(K_CTOR_F64, s == CLAVEL_OK, "clavel_robot_from_legs_f64: %s", status_text(s));
#if CLAVEL_TEST_F32
    int s32 = clavel_robot_from_legs_f32(legs32, limited ? &lim32 : NULL, &out.r32);
    check(K_CTOR_F32, s32 == CLAVEL_OK, "clavel_robot_from_legs_f32: %s", status_text(s32));
    out.ok32 = s32 == CLAVEL_OK;
#endif
    out.ok = s == CLAVEL_OK;

    const struct json *paper = json_get(entry, "paper");
    if (paper && paper->kind == JSON_OBJECT && out.ok) {
        /* The paper's constructor: the robot the Python API computes with, bit for bit; it
         * replaces the from-legs robot (equal to 1e-12) for the checks. */
        double R = num(field(paper, "base_radius")), r = num(field(paper, "platform_radius"));
        double a = num(field(paper, "upper_arm")), b = num(field(paper, "forearm"));
        clavel_robot_f64 p64;
        s = clavel_paper_robot_f64(R, r, a, b, &p64);
        if (check(K_CTOR_F64, s == CLAVEL_OK, "clavel_paper_robot_f64: %s", status_text(s))) {
            for (int i = 0; i < 3; i++) {
                const clavel_leg_f64 *x = &p64.legs[i], *y = &out.r64.legs[i];
                check(K_CTOR_F64,
                      all_close64(x->shoulder, y->shoulder, 3) && all_close64(x->axis, y->axis, 3)
                          && all_close64(x->zero_direction, y->zero_direction, 3)
                          && all_close64(x->platform_joint, y->platform_joint, 3) && close64(x->upper_arm, y->upper_arm)
                          && close64(x->forearm, y->forearm),
                      "clavel_paper_robot_f64's leg %d is not the vectors' leg", i);
            }
            out.r64 = p64;
        }
#if CLAVEL_TEST_F32
        clavel_robot_f32 p32;
        s32 = clavel_paper_robot_f32((float)R, (float)r, (float)a, (float)b, &p32);
        if (check(K_CTOR_F32, s32 == CLAVEL_OK, "clavel_paper_robot_f32: %s", status_text(s32))) {
            out.r32 = p32;
            out.ok32 = 1;
        }
#endif
    }
    return out;
}

#if CLAVEL_TEST_FIRMWARE
/* -- robots from firmware parameter sets ------------------------------------------------------ */
static int legs_equal64(const clavel_robot_f64 *r, const clavel_robot_f64 *want)
{
    for (int i = 0; i < 3; i++) {
        const clavel_leg_f64 *x = &r->legs[i], *y = &want->legs[i];
        if (!(all_close64(x->shoulder, y->shoulder, 3) && all_close64(x->axis, y->axis, 3)
              && all_close64(x->zero_direction, y->zero_direction, 3) && all_close64(x->platform_joint, y->platform_joint, 3)
              && close64(x->upper_arm, y->upper_arm) && close64(x->forearm, y->forearm)))
            return 0;
        for (int j = 0; j < 2; j++) /* +-INFINITY: no limit */
            if (!(r->limits.actuator[i][j] == want->limits.actuator[i][j]
                  || close64(r->limits.actuator[i][j], want->limits.actuator[i][j])))
                return 0;
    }
    return 1;
}

static int legs_close32(const clavel_robot_f32 *r, const clavel_robot_f64 *want)
{
    for (int i = 0; i < 3; i++) {
        const clavel_leg_f32 *x = &r->legs[i];
        const clavel_leg_f64 *y = &want->legs[i];
        double e = fmax(fabs((double)x->upper_arm - y->upper_arm), fabs((double)x->forearm - y->forearm));
        for (int j = 0; j < 3; j++) {
            e = fmax(e, fabs((double)x->shoulder[j] - y->shoulder[j]));
            e = fmax(e, fabs((double)x->platform_joint[j] - y->platform_joint[j]));
        }
        if (!(e <= 1e-6 * (1.0 + want->reach)))
            return 0;
    }
    return 1;
}

/* The firmware constructors give the robot the Python package reads from the same settings. */
static void check_firmware(const struct robots *rb, const struct json *entry)
{
    const struct json *fw = json_get(entry, "firmware");
    if (!fw || fw->kind != JSON_OBJECT)
        return;
    const char *kind = str(field(fw, "kind"));
    clavel_robot_f64 r;
    clavel_robot_f32 r32;
    int s = -1, s32 = -1;
    if (strcmp(kind, "klipper") == 0) {
        double up[3], low[3], ang[3];
        vec(field(fw, "upper_arm"), up, 3);
        vec(field(fw, "lower_arm"), low, 3);
        vec(field(fw, "angles"), ang, 3);
        double sr = num(field(fw, "shoulder_radius"));
        s = clavel_klipper_robot_f64(sr, up, low, ang, 0.0, &r);
        s32 = clavel_klipper_robot_f32(sr, up, low, ang, 0.0, &r32);
    } else if (strcmp(kind, "rrf") == 0) {
        double U[3], L[3], H[3], A[2], xyz[3];
        vec(field(fw, "U"), U, 3);
        vec(field(fw, "L"), L, 3);
        vec(field(fw, "H"), H, 3);
        vec(field(fw, "A"), A, 2);
        xyz[0] = num(field(fw, "X"));
        xyz[1] = num(field(fw, "Y"));
        xyz[2] = num(field(fw, "Z"));
        const struct json *limited = field(fw, "arm_angle_limits");
        const double *a = limited && limited->kind == JSON_BOOL && limited->number != 0.0 ? A : NULL;
        double R = num(field(fw, "R"));
        s = clavel_rrf_robot_f64(R, U, L, H, xyz, a, 0.0, &r);
        s32 = clavel_rrf_robot_f32(R, U, L, H, xyz, a, 0.0, &r32);
    } else if (strcmp(kind, "fluidnc") == 0) {
        double c = num(field(fw, "crank_mm")), f = num(field(fw, "base_triangle_mm"));
        double l = num(field(fw, "linkage_mm")), e = num(field(fw, "end_effector_triangle_mm"));
        s = clavel_fluidnc_robot_f64(c, f, l, e, &r);
        s32 = clavel_fluidnc_robot_f32(c, f, l, e, &r32);
    } else if (strcmp(kind, "grblhal") == 0) {
        double settings[4] = {num(field(fw, "$641")), num(field(fw, "$642")), num(field(fw, "$643")),
                              num(field(fw, "$644"))};
        const struct json *home = json_get(fw, "$646"), *top = json_get(fw, "$648");
        double h = home ? num(home) : NAN, m = top ? num(top) : 0.0;
        s = clavel_grblhal_robot_f64(settings, h, m, &r);
        s32 = clavel_grblhal_robot_f32(settings, h, m, &r32);
    } else {
        check(K_CTOR_F64, 0, "unknown firmware kind %s", kind);
        return;
    }
    if (check(K_CTOR_F64, s == CLAVEL_OK, "clavel_%s_robot_f64: %s", kind, status_text(s)))
        check(K_CTOR_F64, legs_equal64(&r, &rb->r64), "clavel_%s_robot_f64 is not the Python package's robot", kind);
    if (check(K_CTOR_F32, s32 == CLAVEL_OK, "clavel_%s_robot_f32: %s", kind, status_text(s32)))
        check(K_CTOR_F32, legs_close32(&r32, &rb->r64), "clavel_%s_robot_f32 is not the Python package's robot", kind);
}
#endif

/* -- inverse kinematics, direct kinematics, one leg ----------------------------------------- */
static void check_ik(const struct robots *rb, const struct json *vectors)
{
    for (size_t n = 0; n < count(vectors); n++) {
        const struct json *e = json_at(vectors, n);
        double p[3], want[3] = {0, 0, 0}, got[3] = {SENTINEL, SENTINEL, SENTINEL};
        vec(field(e, "p"), p, 3);
        unsigned branch = (unsigned)integer(field(e, "branch"));
        int status = status_code(str(field(e, "status")));
        if (status == CLAVEL_OK)
            vec(field(e, "theta1"), want, 3);
        int s = clavel_ik_f64(&rb->r64, p, branch, got);
        if (check(K_IK_F64, s == status, "clavel_ik_f64(p = (%.17g, %.17g, %.17g), branch %u): %s, expected %s", p[0],
                  p[1], p[2], branch, status_text(s), status_text(status))) {
            if (status == CLAVEL_OK)
                check(K_IK_F64, all_close64(got, want, 3), "clavel_ik_f64(p = (%.17g, %.17g, %.17g), branch %u) is off by %.3g rad",
                      p[0], p[1], p[2], branch, worst_abs(got, want, 3));
            else
                check(K_IK_F64, got[0] == SENTINEL && got[1] == SENTINEL && got[2] == SENTINEL,
                      "clavel_ik_f64 wrote theta1 on %s", status_text(s));
        }
#if CLAVEL_TEST_F32
        if (rb->ok32) {
        float p32[3] = {(float)p[0], (float)p[1], (float)p[2]}, g32[3] = {(float)SENTINEL, (float)SENTINEL, (float)SENTINEL};
        s = clavel_ik_f32(&rb->r32, p32, branch, g32);
        if (check(K_IK_F32, f32_status_ok(s, status), "clavel_ik_f32(p = (%.9g, %.9g, %.9g), branch %u): %s, expected %s",
                  (double)p32[0], (double)p32[1], (double)p32[2], branch, status_text(s), status_text(status))) {
            if (s == CLAVEL_OK) {
                double g[3] = {g32[0], g32[1], g32[2]};
                double err = worst_abs(g, want, 3);
                f32_answers++;
                if (err > f32_angle_err)
                    f32_angle_err = err;
                check(K_IK_F32, err <= F32_ANGLE_TOL, "clavel_ik_f32(p = (%.9g, %.9g, %.9g), branch %u) is off by %.3g rad",
                      (double)p32[0], (double)p32[1], (double)p32[2], branch, err);
            } else {
                f32_near_singular += s == CLAVEL_NEAR_SINGULAR && status == CLAVEL_OK;
                check(K_IK_F32, g32[0] == (float)SENTINEL && g32[1] == (float)SENTINEL && g32[2] == (float)SENTINEL,
                      "clavel_ik_f32 wrote theta1 on %s", status_text(s));
            }
        }
        }
#endif
    }
}

static void check_fk(const struct robots *rb, const struct json *vectors)
{
    for (size_t n = 0; n < count(vectors); n++) {
        const struct json *e = json_at(vectors, n);
        double t[3], want[3] = {0, 0, 0}, got[3] = {SENTINEL, SENTINEL, SENTINEL};
        vec(field(e, "theta1"), t, 3);
        int assembly = (int)integer(field(e, "assembly"));
        int status = status_code(str(field(e, "status")));
        if (status == CLAVEL_OK)
            vec(field(e, "p"), want, 3);
        int s = clavel_fk_f64(&rb->r64, t, assembly, got);
        if (check(K_FK_F64, s == status, "clavel_fk_f64(theta1 = (%.17g, %.17g, %.17g), assembly %d): %s, expected %s",
                  t[0], t[1], t[2], assembly, status_text(s), status_text(status))) {
            if (status == CLAVEL_OK)
                check(K_FK_F64, all_close64(got, want, 3), "clavel_fk_f64(theta1 = (%.17g, %.17g, %.17g), %d) is off by %.3g m",
                      t[0], t[1], t[2], assembly, worst_abs(got, want, 3));
            else
                check(K_FK_F64, got[0] == SENTINEL && got[1] == SENTINEL && got[2] == SENTINEL,
                      "clavel_fk_f64 wrote p on %s", status_text(s));
        }
#if CLAVEL_TEST_F32
        if (rb->ok32) {
        float t32[3] = {(float)t[0], (float)t[1], (float)t[2]}, g32[3] = {(float)SENTINEL, (float)SENTINEL, (float)SENTINEL};
        s = clavel_fk_f32(&rb->r32, t32, assembly, g32);
        if (check(K_FK_F32, f32_status_ok(s, status), "clavel_fk_f32(theta1 = (%.9g, %.9g, %.9g), assembly %d): %s, expected %s",
                  (double)t32[0], (double)t32[1], (double)t32[2], assembly, status_text(s), status_text(status))) {
            if (s == CLAVEL_OK) {
                double g[3] = {g32[0], g32[1], g32[2]};
                double err = worst_abs(g, want, 3);
                f32_answers++;
                if (err > f32_length_err)
                    f32_length_err = err;
                check(K_FK_F32, err <= F32_LENGTH_TOL, "clavel_fk_f32(theta1 = (%.9g, %.9g, %.9g), %d) is off by %.3g m",
                      (double)t32[0], (double)t32[1], (double)t32[2], assembly, err);
            } else {
                f32_near_singular += s == CLAVEL_NEAR_SINGULAR && status == CLAVEL_OK;
                check(K_FK_F32, g32[0] == (float)SENTINEL, "clavel_fk_f32 wrote p on %s", status_text(s));
            }
        }
        }
#endif
    }
}

static void check_leg_angle(const struct robots *rb, const struct json *vectors)
{
    for (size_t n = 0; n < count(vectors); n++) {
        const struct json *e = json_at(vectors, n);
        double p[3], want = 0.0, got = SENTINEL;
        vec(field(e, "p"), p, 3);
        int leg = (int)integer(field(e, "leg"));
        int status = status_code(str(field(e, "status")));
        if (status == CLAVEL_OK)
            want = num(field(e, "theta1"));
        int s = clavel_leg_angle_f64(&rb->r64, leg, p[0], p[1], p[2], &got);
        if (check(K_LEG_F64, s == status, "clavel_leg_angle_f64(leg %d, %.17g, %.17g, %.17g): %s, expected %s", leg, p[0],
                  p[1], p[2], status_text(s), status_text(status))) {
            if (status == CLAVEL_OK)
                check(K_LEG_F64, close64(got, want), "clavel_leg_angle_f64(leg %d, %.17g, %.17g, %.17g) is off by %.3g rad", leg,
                      p[0], p[1], p[2], fabs(got - want));
            else
                check(K_LEG_F64, got == SENTINEL, "clavel_leg_angle_f64 wrote theta1 on %s", status_text(s));
        }
#if CLAVEL_TEST_F32
        if (rb->ok32) {
        float g32 = (float)SENTINEL;
        s = clavel_leg_angle_f32(&rb->r32, leg, (float)p[0], (float)p[1], (float)p[2], &g32);
        if (check(K_LEG_F32, f32_status_ok(s, status), "clavel_leg_angle_f32(leg %d, %.9g, %.9g, %.9g): %s, expected %s", leg,
                  (double)(float)p[0], (double)(float)p[1], (double)(float)p[2], status_text(s), status_text(status))) {
            if (s == CLAVEL_OK) {
                double err = fabs((double)g32 - want);
                if (err > f32_angle_err)
                    f32_angle_err = err;
                check(K_LEG_F32, err <= F32_ANGLE_TOL, "clavel_leg_angle_f32(leg %d, ...) is off by %.3g rad", leg, err);
            } else {
                check(K_LEG_F32, g32 == (float)SENTINEL, "clavel_leg_angle_f32 wrote theta1 on %s", status_text(s));
            }
        }
        }
#endif
    }
}

#if CLAVEL_TEST_JACOBIANS
/* -- Jacobians and the singularity measure ---------------------------------------------------- */
/* f32 Jacobians: J_p's rows are unit vectors and the leg measures are in [0, 1], so their f32
 * error is absolute; d theta1/dp and the condition number scale with 1 / J_theta, so theirs is
 * relative (to the largest entry). Bounds: docs/FFI.md. */
#define F32_JAC_ABS 1e-5
#define F32_JAC_REL 1e-4

static double worst_rel(const double *got, const double *want, size_t n)
{
    double scale = 0.0;
    for (size_t i = 0; i < n; i++)
        scale = fmax(scale, fabs(want[i]));
    return worst_abs(got, want, n) / (scale > 0.0 ? scale : 1.0);
}

static void check_jacobians(const struct robots *rb, const struct json *vectors)
{
    for (size_t n = 0; n < count(vectors); n++) {
        const struct json *e = json_at(vectors, n);
        double p[3];
        vec(field(e, "p"), p, 3);
        unsigned branch = (unsigned)integer(field(e, "branch"));
        int status = status_code(str(field(e, "status")));
        /* The ABI fills the inverse-kinematics Jacobian too: J_theta singular is its failure. */
        if (status == CLAVEL_OK)
            status = status_code(str(field(e, "ik_jacobian_status")));
        double direct[9] = {0}, inverse[3] = {0}, ikj[9] = {0}, measure = 0.0, condition = 0.0;
        if (status == CLAVEL_OK) {
            vec(field(e, "direct"), direct, 9);
            vec(field(e, "inverse"), inverse, 3);
            vec(field(e, "ik_jacobian"), ikj, 9);
            measure = num(field(e, "measure"));
            condition = num(field(e, "condition"));
        }
        clavel_pose_jacobians_f64 j;
        memset(&j, 0xA5, sizeof j);
        clavel_pose_jacobians_f64 untouched = j;
        int s = clavel_jacobians_f64(&rb->r64, p, branch, &j);
        if (check(K_JAC_F64, s == status, "clavel_jacobians_f64(p = (%.17g, %.17g, %.17g), branch %u): %s, expected %s",
                  p[0], p[1], p[2], branch, status_text(s), status_text(status))) {
            if (status == CLAVEL_OK) {
                check(K_JAC_F64, all_close64(&j.direct[0][0], direct, 9), "J_p off by %.3g at (%.17g, %.17g, %.17g)",
                      worst_abs(&j.direct[0][0], direct, 9), p[0], p[1], p[2]);
                check(K_JAC_F64, all_close64(j.inverse, inverse, 3), "J_theta off by %.3g", worst_abs(j.inverse, inverse, 3));
                check(K_JAC_F64, worst_rel(&j.ik_jacobian[0][0], ikj, 9) <= F64_TOL, "d theta1/dp off by %.3g (relative)",
                      worst_rel(&j.ik_jacobian[0][0], ikj, 9));
                check(K_JAC_F64, close64(j.measure, measure), "measure %.17g, expected %.17g", j.measure, measure);
                check(K_JAC_F64, close64(j.condition, condition), "condition %.17g, expected %.17g", j.condition, condition);
            } else {
                check(K_JAC_F64, memcmp(&j, &untouched, sizeof j) == 0, "clavel_jacobians_f64 wrote on %s", status_text(s));
            }
        }
#if CLAVEL_TEST_F32
        if (rb->ok32) {
        float p32[3] = {(float)p[0], (float)p[1], (float)p[2]};
        clavel_pose_jacobians_f32 k;
        memset(&k, 0xA5, sizeof k);
        clavel_pose_jacobians_f32 untouched32 = k;
        s = clavel_jacobians_f32(&rb->r32, p32, branch, &k);
        if (check(K_JAC_F32, f32_status_ok(s, status), "clavel_jacobians_f32(p = (%.9g, %.9g, %.9g), branch %u): %s, expected %s",
                  (double)p32[0], (double)p32[1], (double)p32[2], branch, status_text(s), status_text(status))) {
            if (s == CLAVEL_OK) {
                double d[9], v[3], q[9];
                for (int i = 0; i < 9; i++) {
                    d[i] = (&k.direct[0][0])[i];
                    q[i] = (&k.ik_jacobian[0][0])[i];
                }
                for (int i = 0; i < 3; i++)
                    v[i] = k.inverse[i];
                double legs_a[3];
                for (int i = 0; i < 3; i++)
                    legs_a[i] = rb->r64.legs[i].upper_arm;
                double inv_rel = 0.0;
                for (int i = 0; i < 3; i++)
                    inv_rel = fmax(inv_rel, fabs(v[i] - inverse[i]) / legs_a[i]);
                check(K_JAC_F32, worst_abs(d, direct, 9) <= F32_JAC_ABS, "f32 J_p off by %.3g", worst_abs(d, direct, 9));
                check(K_JAC_F32, inv_rel <= F32_JAC_ABS, "f32 J_theta / a off by %.3g", inv_rel);
                check(K_JAC_F32, worst_rel(q, ikj, 9) <= F32_JAC_REL, "f32 d theta1/dp off by %.3g (relative)",
                      worst_rel(q, ikj, 9));
                check(K_JAC_F32, fabs((double)k.measure - measure) <= F32_JAC_ABS, "f32 measure %.9g, expected %.9g",
                      (double)k.measure, measure);
                check(K_JAC_F32, fabs((double)k.condition - condition) <= F32_JAC_REL * condition,
                      "f32 condition %.9g, expected %.9g", (double)k.condition, condition);
            } else {
                check(K_JAC_F32, memcmp(&k, &untouched32, sizeof k) == 0, "clavel_jacobians_f32 wrote on %s", status_text(s));
            }
        }
        }
#endif
    }
}

#endif

#if CLAVEL_TEST_JACOBIANS
/* -- the largest feed rate along a segment ---------------------------------------------------- */
/* The library samples the move and bounds the rates between samples (clavel.h): its speed is at
 * most the reference's (the suprema over 4001 samples, python/clavel/conformance.py) and at least
 * SEGMENT_SLACK of it. */
#define SEGMENT_SLACK 0.95
static double segment_ratio_min = INFINITY, segment_ratio_max = 0.0;

static void check_segments(const struct robots *rb, const struct json *vectors)
{
    for (size_t n = 0; n < count(vectors); n++) {
        const struct json *e = json_at(vectors, n);
        double p0[3], p1[3], rate[3], accel[3], want = 0.0, got = SENTINEL;
        vec(field(e, "p0"), p0, 3);
        vec(field(e, "p1"), p1, 3);
        vec(field(e, "max_rate"), rate, 3);
        vec(field(e, "max_accel"), accel, 3);
        unsigned branch = (unsigned)integer(field(e, "branch"));
        /* A failing move: the status of any failure along it (the library samples it more
         * coarsely than the reference, so it may meet another first). */
        const struct json *list = field(e, "statuses");
        int status = status_code(str(json_at(list, 0)));
        if (status == CLAVEL_OK)
            want = num(field(e, "speed"));
        int s = clavel_segment_speed_f64(&rb->r64, p0, p1, rate, accel, branch, &got);
        for (size_t k = 1; k < count(list); k++)
            if (s == status_code(str(json_at(list, k))))
                status = s;
        if (check(K_SEG_F64, s == status, "clavel_segment_speed_f64(%.9g, %.9g, %.9g -> %.9g, %.9g, %.9g): %s, expected %s",
                  p0[0], p0[1], p0[2], p1[0], p1[1], p1[2], status_text(s), status_text(status))) {
            if (status == CLAVEL_OK) {
                double ratio = got / want;
                segment_ratio_min = fmin(segment_ratio_min, ratio);
                segment_ratio_max = fmax(segment_ratio_max, ratio);
                check(K_SEG_F64, ratio <= 1.0 + 1e-9 && ratio >= SEGMENT_SLACK,
                      "clavel_segment_speed_f64 = %.12g, the reference %.12g (ratio %.6f)", got, want, ratio);
            } else {
                check(K_SEG_F64, got == SENTINEL, "clavel_segment_speed_f64 wrote on %s", status_text(s));
            }
        }
#if CLAVEL_TEST_F32
        if (rb->ok32) {
        float a32[3], b32[3], r32[3], c32[3], g32 = (float)SENTINEL;
        for (int i = 0; i < 3; i++) {
            a32[i] = (float)p0[i];
            b32[i] = (float)p1[i];
            r32[i] = (float)rate[i];
            c32[i] = (float)accel[i];
        }
        s = clavel_segment_speed_f32(&rb->r32, a32, b32, r32, c32, branch, &g32);
        if (check(K_SEG_F32, f32_status_ok(s, status), "clavel_segment_speed_f32: %s, expected %s", status_text(s),
                  status_text(status)) && s == CLAVEL_OK) {
            double ratio = (double)g32 / want;
            check(K_SEG_F32, ratio <= 1.0 + 1e-4 && ratio >= SEGMENT_SLACK,
                  "clavel_segment_speed_f32 = %.9g, the reference %.12g (ratio %.6f)", (double)g32, want, ratio);
        }
        }
#endif
    }
    /* Refused: a zero-length move, non-finite ends, limits NaN, zero or negative. */
    const double p[3] = {0.0, 0.0, -0.5}, q[3] = {0.01, 0.0, -0.5}, ok[3] = {3.0, 3.0, 3.0};
    const double bad_limits[3][3] = {{NAN, 3.0, 3.0}, {3.0, 0.0, 3.0}, {3.0, 3.0, -1.0}};
    const double far[3] = {0.0, INFINITY, -0.5};
    double v = SENTINEL;
    check(K_SEG_F64, clavel_segment_speed_f64(&rb->r64, p, p, ok, ok, 0, &v) == CLAVEL_BAD_INPUT, "a zero-length move");
    check(K_SEG_F64, clavel_segment_speed_f64(&rb->r64, p, far, ok, ok, 0, &v) == CLAVEL_BAD_INPUT, "an infinite end");
    check(K_SEG_F64, clavel_segment_speed_f64(&rb->r64, p, q, ok, ok, 8, &v) == CLAVEL_BAD_INPUT, "branch 8");
    for (int i = 0; i < 3; i++) {
        check(K_SEG_F64, clavel_segment_speed_f64(&rb->r64, p, q, bad_limits[i], ok, 0, &v) == CLAVEL_BAD_INPUT,
              "rate limit %d accepted", i);
        check(K_SEG_F64, clavel_segment_speed_f64(&rb->r64, p, q, ok, bad_limits[i], 0, &v) == CLAVEL_BAD_INPUT,
              "acceleration limit %d accepted", i);
    }
    check(K_SEG_F64, clavel_segment_speed_f64(&rb->r64, p, q, ok, ok, 0, NULL) == CLAVEL_BAD_INPUT
                         && clavel_segment_speed_f64(&rb->r64, p, q, NULL, ok, 0, &v) == CLAVEL_BAD_INPUT
                         && clavel_segment_speed_f64(NULL, p, q, ok, ok, 0, &v) == CLAVEL_BAD_INPUT && v == SENTINEL,
          "a NULL pointer accepted, or the speed written on a refusal");
}
#endif

#if CLAVEL_TEST_ENVELOPE
/* -- the certified envelope ------------------------------------------------------------------- */
struct table {
    double *rin, *rout;
    float *rin32, *rout32;
    size_t len;
    clavel_envelope_f64 env;
#if CLAVEL_TEST_ENVELOPE_F32
    clavel_envelope_f32 env32;
#endif
};

static int read_table(const struct json *e, struct table *t)
{
    const struct json *rin = field(e, "rin"), *rout = field(e, "rout");
    t->len = count(rin);
    if (t->len == 0 || count(rout) != t->len)
        return 0;
    t->rin = malloc(t->len * sizeof(double));
    t->rout = malloc(t->len * sizeof(double));
    t->rin32 = malloc(t->len * sizeof(float));
    t->rout32 = malloc(t->len * sizeof(float));
    if (!t->rin || !t->rout || !t->rin32 || !t->rout32)
        return 0;
    vec(rin, t->rin, t->len);
    vec(rout, t->rout, t->len);
#if CLAVEL_TEST_ENVELOPE_F32
    /* The f32 table as the Python package writes it (conservative: |rin| rounded up, rout down). */
    const struct json *f32 = field(e, "f32");
    const struct json *rin32 = field(f32, "rin"), *rout32 = field(f32, "rout");
    if (count(rin32) != t->len || count(rout32) != t->len)
        return 0;
    double *tmp = malloc(t->len * sizeof(double));
    if (!tmp)
        return 0;
    vec(rin32, tmp, t->len);
    for (size_t i = 0; i < t->len; i++)
        t->rin32[i] = (float)tmp[i];
    vec(rout32, tmp, t->len);
    for (size_t i = 0; i < t->len; i++)
        t->rout32[i] = (float)tmp[i];
    free(tmp);
#endif
    t->env.z0 = num(field(e, "z0"));
    t->env.dz = num(field(e, "dz"));
    t->env.slabs = (size_t)integer(field(e, "slabs"));
    t->env.sectors = (size_t)integer(field(e, "sectors"));
    t->env.rin = t->rin;
    t->env.rout = t->rout;
    t->env.len = t->len;
#if CLAVEL_TEST_ENVELOPE_F32
    t->env32.z0 = (float)num(field(f32, "z0"));
    t->env32.dz = (float)num(field(f32, "dz"));
    t->env32.slabs = t->env.slabs;
    t->env32.sectors = t->env.sectors;
    t->env32.rin = t->rin32;
    t->env32.rout = t->rout32;
    t->env32.len = t->len;
#endif
    return 1;
}

static void free_table(struct table *t)
{
    free(t->rin);
    free(t->rout);
    free(t->rin32);
    free(t->rout32);
}

/* Whether the f64 envelope gives the same answer in a box of half-width h about p (so that an f32
 * answer there is not decided by rounding). */
static inline int settled(const clavel_envelope_f64 *env, const double *p, double h, int inside)
{
    for (int k = 0; k < 27; k++) {
        double q[3] = {p[0] + h * (k % 3 - 1), p[1] + h * (k / 3 % 3 - 1), p[2] + h * (k / 9 - 1)};
        int in = -1;
        if (clavel_envelope_contains_f64(env, q, &in) != CLAVEL_OK || in != inside)
            return 0;
    }
    return 1;
}

static void check_envelope(const struct json *e)
{
    struct table t;
    memset(&t, 0, sizeof t);
    if (!check(K_ENV_F64, read_table(e, &t), "cannot read the envelope table")) {
        free_table(&t);
        return;
    }
#if CLAVEL_TEST_ENVELOPE_F32
    {
        /* clavel_envelope_to_f32 writes the Python package's f32 table, bit for bit. */
        float *a = malloc(t.len * sizeof(float)), *b = malloc(t.len * sizeof(float));
        clavel_envelope_f32 conv;
        memset(&conv, 0, sizeof conv);
        if (check(K_ENV_F32, a && b && clavel_envelope_to_f32(&t.env, a, b, t.len, &conv) == CLAVEL_OK,
                  "clavel_envelope_to_f32 refused the table")) {
            size_t differ = 0;
            for (size_t i = 0; i < t.len; i++)
                differ += memcmp(&a[i], &t.rin32[i], sizeof(float)) != 0 || memcmp(&b[i], &t.rout32[i], sizeof(float)) != 0;
            check(K_ENV_F32, differ == 0 && conv.z0 == t.env32.z0 && conv.dz == t.env32.dz && conv.slabs == t.env.slabs
                                 && conv.sectors == t.env.sectors && conv.len == t.len && conv.rin == a && conv.rout == b,
                  "clavel_envelope_to_f32 differs from the vectors' f32 table (%zu of %zu pieces)", differ, t.len);
            for (size_t i = 0; i < t.len; i++)
                if (t.rin[i] <= t.rout[i] && t.rout[i] > 0.0 && a[i] <= b[i])
                    check(K_ENV_F32, (double)a[i] >= fabs(t.rin[i]) && (double)b[i] <= t.rout[i],
                          "f32 piece %zu [%.9g, %.9g] not inside [%.17g, %.17g]", i, (double)a[i], (double)b[i], t.rin[i],
                          t.rout[i]);
        }
        float junk[1] = {0.0f};
        clavel_envelope_f32 untouched = conv;
        check(K_ENV_F32, clavel_envelope_to_f32(&t.env, a, b, t.len - 1, &conv) == CLAVEL_BAD_INPUT
                             && clavel_envelope_to_f32(&t.env, NULL, b, t.len, &conv) == CLAVEL_BAD_INPUT
                             && clavel_envelope_to_f32(&t.env, a, b, t.len, NULL) == CLAVEL_BAD_INPUT
                             && clavel_envelope_to_f32(NULL, junk, junk, 1, &conv) == CLAVEL_BAD_INPUT
                             && memcmp(&conv, &untouched, sizeof conv) == 0,
              "clavel_envelope_to_f32 accepted a bad argument, or wrote on a refusal");
        free(a);
        free(b);
    }
#endif
    const struct json *contains = field(e, "contains");
    for (size_t n = 0; n < count(contains); n++) {
        const struct json *c = json_at(contains, n);
        double p[3];
        vec(field(c, "p"), p, 3);
        int status = status_code(str(field(c, "status")));
        int want = json_get(c, "inside") && json_get(c, "inside")->number != 0.0;
        int in = -7;
        int s = clavel_envelope_contains_f64(&t.env, p, &in);
        if (check(K_ENV_F64, s == status, "clavel_envelope_contains_f64(%.17g, %.17g, %.17g): %s, expected %s", p[0], p[1],
                  p[2], status_text(s), status_text(status)))
            check(K_ENV_F64, status == CLAVEL_OK ? in == want : in == -7, "contains(%.17g, %.17g, %.17g) = %d, expected %d",
                  p[0], p[1], p[2], in, want);
#if CLAVEL_TEST_ENVELOPE_F32
        float p32[3] = {(float)p[0], (float)p[1], (float)p[2]};
        int in32 = -7;
        s = clavel_envelope_contains_f32(&t.env32, p32, &in32);
        if (check(K_ENV_F32, s == status, "clavel_envelope_contains_f32: %s, expected %s", status_text(s),
                  status_text(status)) && status == CLAVEL_OK) {
            /* Conservative always: f32 inside => f64 inside (at the float point itself). */
            double w[3] = {p32[0], p32[1], p32[2]};
            int in64 = 0;
            check(K_ENV_F32, !in32 || (clavel_envelope_contains_f64(&t.env, w, &in64) == CLAVEL_OK && in64),
                  "contains_f32(%.9g, %.9g, %.9g) = 1 where contains_f64 = 0", w[0], w[1], w[2]);
            /* And the same answer away from the boundary. */
            if (settled(&t.env, p, 1e-5, want))
                check(K_ENV_F32, in32 == want, "contains_f32(%.9g, %.9g, %.9g) = %d, expected %d", (double)p32[0],
                      (double)p32[1], (double)p32[2], in32, want);
        } else if (status != CLAVEL_OK) {
            check(K_ENV_F32, in32 == -7, "clavel_envelope_contains_f32 wrote on %s", status_text(s));
        }
#endif
    }
    const struct json *clip = field(e, "clip");
    for (size_t n = 0; n < count(clip); n++) {
        const struct json *c = json_at(clip, n);
        double p0[3], p1[3], want[3] = {0, 0, 0}, got[3] = {SENTINEL, SENTINEL, SENTINEL};
        vec(field(c, "p0"), p0, 3);
        vec(field(c, "p1"), p1, 3);
        int status = status_code(str(field(c, "status")));
        if (status == CLAVEL_OK)
            vec(field(c, "p"), want, 3);
        int s = clavel_envelope_clip_f64(&t.env, p0, p1, got);
        if (check(K_ENV_F64, s == status, "clavel_envelope_clip_f64: %s, expected %s", status_text(s), status_text(status))) {
            if (status == CLAVEL_OK) {
                int in = 0;
                check(K_ENV_F64, all_close64(got, want, 3), "clip off by %.3g m", worst_abs(got, want, 3));
                check(K_ENV_F64, clavel_envelope_contains_f64(&t.env, got, &in) == CLAVEL_OK && in,
                      "the clipped point is not inside");
            } else {
                check(K_ENV_F64, got[0] == SENTINEL, "clavel_envelope_clip_f64 wrote on %s", status_text(s));
            }
        }
#if CLAVEL_TEST_ENVELOPE_F32
        float a32[3] = {(float)p0[0], (float)p0[1], (float)p0[2]}, b32[3] = {(float)p1[0], (float)p1[1], (float)p1[2]};
        float g32[3] = {(float)SENTINEL, (float)SENTINEL, (float)SENTINEL};
        s = clavel_envelope_clip_f32(&t.env32, a32, b32, g32);
        if (status == CLAVEL_OK && s == CLAVEL_OK) {
            double g[3] = {g32[0], g32[1], g32[2]};
            int in32 = 0;
            /* The f32 clip is conservative (docs/FFI.md): never more than 2 um beyond the f64 clip's
             * point along the move, and short of it only in the band about a cell boundary where the
             * f32 query refuses (the f64 answer changes within 4 um of the point halfway between). */
            double d[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
            double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            double ahead = 0.0;
            if (len > 0.0)
                for (int i = 0; i < 3; i++)
                    ahead += (g[i] - want[i]) * d[i] / len;
            check(K_ENV_F32, ahead <= 2e-6, "clip_f32 beyond the f64 clip by %.3g m", ahead);
            if (ahead < -1e-5) {
                double mid[3] = {0.5 * (g[0] + want[0]), 0.5 * (g[1] + want[1]), 0.5 * (g[2] + want[2])};
                check(K_ENV_F32, !settled(&t.env, mid, 4e-6, 1), "clip_f32 short of the f64 clip by %.3g m, far from a boundary",
                      -ahead);
            }
            check(K_ENV_F32, clavel_envelope_contains_f32(&t.env32, g32, &in32) == CLAVEL_OK && in32,
                  "the f32 clipped point is not inside the f32 table");
            int in64 = 0;
            check(K_ENV_F32, clavel_envelope_contains_f64(&t.env, g, &in64) == CLAVEL_OK && in64,
                  "the f32 clipped point is not inside the f64 table");
        } else {
            check(K_ENV_F32, s == status || settled(&t.env, p0, 1e-5, status == CLAVEL_OK) == 0,
                  "clavel_envelope_clip_f32: %s, expected %s", status_text(s), status_text(status));
        }
#endif
    }
    /* A table the caller describes wrongly: every query refuses it. */
    clavel_envelope_f64 bad[5];
    for (int i = 0; i < 5; i++)
        bad[i] = t.env;
    bad[0].len = t.len - 1;      /* shorter than slabs x sectors x pieces */
    bad[1].rin = NULL;
    bad[2].slabs = 0;
    bad[3].dz = -t.env.dz;
    bad[4].z0 = NAN;
    const double mid[3] = {0.0, 0.0, t.env.z0 + 0.5 * (double)t.env.slabs * t.env.dz};
    for (int i = 0; i < 5; i++) {
        int in = -7;
        double out[3] = {SENTINEL, SENTINEL, SENTINEL};
        check(K_ENV_F64, clavel_envelope_contains_f64(&bad[i], mid, &in) == CLAVEL_BAD_INPUT && in == -7,
              "contains accepts bad table %d", i);
        check(K_ENV_F64, clavel_envelope_clip_f64(&bad[i], mid, mid, out) == CLAVEL_BAD_INPUT && out[0] == SENTINEL,
              "clip accepts bad table %d", i);
    }
#if CLAVEL_TEST_ENVELOPE_F32
    clavel_envelope_f32 bad32[6];
    for (int i = 0; i < 6; i++)
        bad32[i] = t.env32;
    bad32[0].len = t.len - 1;
    bad32[1].rout = NULL;
    bad32[2].slabs = 0;
    bad32[3].dz = -t.env32.dz;
    bad32[4].z0 = NAN;
    bad32[5].sectors = t.env.sectors + 2; /* not a multiple of 4 */
    const float mid32[3] = {0.0f, 0.0f, (float)mid[2]};
    for (int i = 0; i < 6; i++) {
        int in = -7;
        float out[3] = {(float)SENTINEL, (float)SENTINEL, (float)SENTINEL};
        check(K_ENV_F32, clavel_envelope_contains_f32(&bad32[i], mid32, &in) == CLAVEL_BAD_INPUT && in == -7,
              "contains_f32 accepts bad table %d", i);
        check(K_ENV_F32,
              clavel_envelope_clip_f32(&bad32[i], mid32, mid32, out) == CLAVEL_BAD_INPUT && out[0] == (float)SENTINEL,
              "clip_f32 accepts bad table %d", i);
    }
#endif
    free_table(&t);
}

#endif

/* -- bad input -------------------------------------------------------------------------------- */
static void check_bad_input(const struct robots *rb, const struct json *bad)
{
    const struct json *points = field(bad, "points"), *angles = field(bad, "angles");
    double out[3] = {SENTINEL, SENTINEL, SENTINEL}, one = SENTINEL;
    const double good_p[3] = {0.0, 0.0, -0.5}, good_t[3] = {0.0, 0.0, 0.0};
#if CLAVEL_TEST_F32
    float out32[3] = {(float)SENTINEL, (float)SENTINEL, (float)SENTINEL}, one32 = (float)SENTINEL;
    const float good_p32[3] = {0.0f, 0.0f, -0.5f}, good_t32[3] = {0.0f, 0.0f, 0.0f};
#endif
#define BAD(call) check(K_BAD, (call) == CLAVEL_BAD_INPUT, "%s is not CLAVEL_BAD_INPUT", #call)
    for (size_t i = 0; i < count(points); i++) {
        double p[3];
        vec(json_at(points, i), p, 3);
#if CLAVEL_TEST_F32
        float p32[3] = {(float)p[0], (float)p[1], (float)p[2]};
#endif
        for (unsigned b = 0; b < 8; b++) {
            BAD(clavel_ik_f64(&rb->r64, p, b, out));
#if CLAVEL_TEST_F32
            BAD(clavel_ik_f32(&rb->r32, p32, b, out32));
#endif
        }
        for (int leg = 0; leg < 3; leg++) {
            BAD(clavel_leg_angle_f64(&rb->r64, leg, p[0], p[1], p[2], &one));
#if CLAVEL_TEST_F32
            BAD(clavel_leg_angle_f32(&rb->r32, leg, p32[0], p32[1], p32[2], &one32));
#endif
        }
    }
    for (size_t i = 0; i < count(angles); i++) {
        double t[3];
        vec(json_at(angles, i), t, 3);
#if CLAVEL_TEST_F32
        float t32[3] = {(float)t[0], (float)t[1], (float)t[2]};
#endif
        for (int a = 0; a < 2; a++) {
            BAD(clavel_fk_f64(&rb->r64, t, a, out));
#if CLAVEL_TEST_F32
            BAD(clavel_fk_f32(&rb->r32, t32, a, out32));
#endif
        }
    }
    const struct json *branches = field(bad, "branches");
    for (size_t i = 0; i < count(branches); i++) {
        unsigned b = (unsigned)(unsigned long)integer(json_at(branches, i));
        BAD(clavel_ik_f64(&rb->r64, good_p, b, out));
#if CLAVEL_TEST_F32
        BAD(clavel_ik_f32(&rb->r32, good_p32, b, out32));
#endif
    }
    const struct json *assemblies = field(bad, "assemblies");
    for (size_t i = 0; i < count(assemblies); i++) {
        int a = (int)integer(json_at(assemblies, i));
        BAD(clavel_fk_f64(&rb->r64, good_t, a, out));
#if CLAVEL_TEST_F32
        BAD(clavel_fk_f32(&rb->r32, good_t32, a, out32));
#endif
    }
    const struct json *legs = field(bad, "legs");
    for (size_t i = 0; i < count(legs); i++) {
        int leg = (int)integer(json_at(legs, i));
        BAD(clavel_leg_angle_f64(&rb->r64, leg, 0.0, 0.0, -0.5, &one));
#if CLAVEL_TEST_F32
        BAD(clavel_leg_angle_f32(&rb->r32, leg, 0.0f, 0.0f, -0.5f, &one32));
#endif
    }
    /* Null pointers, everywhere one is taken. */
    BAD(clavel_ik_f64(NULL, good_p, 0, out));
    BAD(clavel_ik_f64(&rb->r64, NULL, 0, out));
    BAD(clavel_ik_f64(&rb->r64, good_p, 0, NULL));
#if CLAVEL_TEST_F32
    BAD(clavel_ik_f32(NULL, good_p32, 0, out32));
#endif
#if CLAVEL_TEST_F32
    BAD(clavel_ik_f32(&rb->r32, NULL, 0, out32));
#endif
#if CLAVEL_TEST_F32
    BAD(clavel_ik_f32(&rb->r32, good_p32, 0, NULL));
#endif
    BAD(clavel_fk_f64(NULL, good_t, 0, out));
    BAD(clavel_fk_f64(&rb->r64, NULL, 0, out));
    BAD(clavel_fk_f64(&rb->r64, good_t, 0, NULL));
#if CLAVEL_TEST_F32
    BAD(clavel_fk_f32(NULL, good_t32, 0, out32));
#endif
#if CLAVEL_TEST_F32
    BAD(clavel_fk_f32(&rb->r32, NULL, 0, out32));
#endif
#if CLAVEL_TEST_F32
    BAD(clavel_fk_f32(&rb->r32, good_t32, 0, NULL));
#endif
    BAD(clavel_leg_angle_f64(NULL, 0, 0.0, 0.0, -0.5, &one));
    BAD(clavel_leg_angle_f64(&rb->r64, 0, 0.0, 0.0, -0.5, NULL));
#if CLAVEL_TEST_F32
    BAD(clavel_leg_angle_f32(NULL, 0, 0.0f, 0.0f, -0.5f, &one32));
#endif
#if CLAVEL_TEST_F32
    BAD(clavel_leg_angle_f32(&rb->r32, 0, 0.0f, 0.0f, -0.5f, NULL));
#endif
    BAD(clavel_paper_robot_f64(0.2, 0.05, 0.3, 0.8, NULL));
#if CLAVEL_TEST_F32
    BAD(clavel_paper_robot_f32(0.2f, 0.05f, 0.3f, 0.8f, NULL));
#endif
    check(K_BAD, out[0] == SENTINEL && one == SENTINEL, "an output was written on CLAVEL_BAD_INPUT");
#if CLAVEL_TEST_F32
    check(K_BAD, out32[0] == (float)SENTINEL && one32 == (float)SENTINEL, "an output was written on CLAVEL_BAD_INPUT");
#endif
    /* The paper's constructor refuses what the Python API refuses, and leaves `out` untouched. */
    const struct json *paper = field(bad, "paper");
    for (size_t i = 0; i < count(paper); i++) {
        const struct json *c = json_at(paper, i);
        double a[4];
        vec(field(c, "args"), a, 4);
        int want = status_code(str(field(c, "status")));
        clavel_robot_f64 r;
        clavel_robot_f32 r32;
        memset(&r, 0xA5, sizeof r);
        memset(&r32, 0xA5, sizeof r32);
        int s = clavel_paper_robot_f64(a[0], a[1], a[2], a[3], &r);
#if CLAVEL_TEST_F32
        int s32 = clavel_paper_robot_f32((float)a[0], (float)a[1], (float)a[2], (float)a[3], &r32);
#endif
        check(K_BAD, s == want, "clavel_paper_robot_f64(%g, %g, %g, %g): %s, expected %s", a[0], a[1], a[2], a[3],
              status_text(s), status_text(want));
#if CLAVEL_TEST_F32
        check(K_BAD, s32 == want, "clavel_paper_robot_f32(%g, %g, %g, %g): %s, expected %s", a[0], a[1], a[2], a[3],
              status_text(s32), status_text(want));
#endif
        if (want != CLAVEL_OK) {
            unsigned char pattern[sizeof r];
            memset(pattern, 0xA5, sizeof pattern);
            check(K_BAD, memcmp(&r, pattern, sizeof r) == 0 && memcmp(&r32, pattern, sizeof r32) == 0,
                  "a refused constructor wrote its output");
        }
    }
#undef BAD
}

/* -- arbitrary bytes -------------------------------------------------------------------------- */
static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static uint64_t next_random(void)
{
    /* xorshift64*: a fixed sequence, so every run checks the same structs. */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 0x2545F4914F6CDD1Du;
}

static int is_status(int s)
{
    return s >= 0 && s < CLAVEL_STATUS_COUNT;
}

/* A valid robot with some of its words overwritten by special values, or all of it random. */
static void scramble(void *robot, size_t size, size_t word, const void *valid)
{
    static const double specials[] = {NAN, INFINITY, -INFINITY, 0.0, -0.0, 1e308, -1e308, 5e-324, 1.0, -1.0, 1e-300};
    unsigned char *b = robot;
    uint64_t mode = next_random() % 4;
    if (mode == 0) {
        for (size_t i = 0; i < size; i++)
            b[i] = (unsigned char)next_random();
        return;
    }
    memcpy(robot, valid, size);
    int edits = 1 + (int)(next_random() % 4);
    for (int k = 0; k < edits; k++) {
        size_t at = (size_t)(next_random() % (size / word)) * word;
        if (word == sizeof(double)) {
            double v = mode == 1 ? specials[next_random() % (sizeof specials / sizeof specials[0])]
                                 : ((double)(int64_t)next_random() / 9.2e18) * 2.0;
            memcpy(b + at, &v, sizeof v);
        } else {
            float v = mode == 1 ? (float)specials[next_random() % (sizeof specials / sizeof specials[0])]
                                : (float)(((double)(int64_t)next_random() / 9.2e18) * 2.0);
            memcpy(b + at, &v, sizeof v);
        }
    }
}

static void check_arbitrary_bytes(const struct robots *rb, long rounds)
{
    for (long n = 0; n < rounds; n++) {
        clavel_robot_f64 r;
        scramble(&r, sizeof r, sizeof(double), &rb->r64);
        double p[3] = {0.05 * (double)(int)(next_random() % 9) - 0.2, 0.05 * (double)(int)(next_random() % 9) - 0.2,
                       -0.1 * (double)(int)(next_random() % 12)};
        double out[3] = {SENTINEL, SENTINEL, SENTINEL}, one = SENTINEL;
        unsigned branch = (unsigned)(next_random() % 8);
        int leg = (int)(next_random() % 3);
        int s = clavel_ik_f64(&r, p, branch, out);
        check(K_BYTES, is_status(s) && (s == CLAVEL_OK ? isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2])
                                                       : out[0] == SENTINEL && out[2] == SENTINEL),
              "clavel_ik_f64 on scrambled robot %ld: status %d", n, s);
        s = clavel_fk_f64(&r, p, (int)(branch & 1), out);
        check(K_BYTES, is_status(s) && (s != CLAVEL_OK || (isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2]))),
              "clavel_fk_f64 on scrambled robot %ld: status %d", n, s);
        s = clavel_leg_angle_f64(&r, leg, p[0], p[1], p[2], &one);
        check(K_BYTES, is_status(s) && (s == CLAVEL_OK ? isfinite(one) : one == SENTINEL),
              "clavel_leg_angle_f64 on scrambled robot %ld: status %d", n, s);
#if CLAVEL_TEST_JACOBIANS
        {
            clavel_pose_jacobians_f64 j;
            s = clavel_jacobians_f64(&r, p, branch, &j);
            check(K_BYTES, is_status(s) && (s != CLAVEL_OK || (isfinite(j.condition) && isfinite(j.measure)
                                                               && isfinite(j.ik_jacobian[2][2]))),
                  "clavel_jacobians_f64 on scrambled robot %ld: status %d", n, s);
            const double q[3] = {p[0] + 0.01, p[1] - 0.02, p[2] + 0.015}, rate[3] = {3.0, 3.0, INFINITY},
                         accel[3] = {40.0, INFINITY, 40.0};
            double v = SENTINEL;
            s = clavel_segment_speed_f64(&r, p, q, rate, accel, branch, &v);
            check(K_BYTES, is_status(s) && (s == CLAVEL_OK ? v > 0.0 && !isnan(v) : v == SENTINEL),
                  "clavel_segment_speed_f64 on scrambled robot %ld: status %d", n, s);
        }
#endif
        /* Re-deriving a scrambled robot: a status. */
        s = clavel_robot_update_f64(&r);
        check(K_BYTES, is_status(s), "clavel_robot_update_f64 on scrambled robot %ld: status %d", n, s);
#if CLAVEL_TEST_F32
        clavel_robot_f32 r32;
        scramble(&r32, sizeof r32, sizeof(float), &rb->r32);
        float p32[3] = {(float)p[0], (float)p[1], (float)p[2]};
        float out32[3] = {(float)SENTINEL, (float)SENTINEL, (float)SENTINEL}, one32 = (float)SENTINEL;
        s = clavel_ik_f32(&r32, p32, branch, out32);
        check(K_BYTES, is_status(s) && (s == CLAVEL_OK ? isfinite(out32[0]) && isfinite(out32[1]) && isfinite(out32[2])
                                                       : out32[0] == (float)SENTINEL),
              "clavel_ik_f32 on scrambled robot %ld: status %d", n, s);
        s = clavel_fk_f32(&r32, p32, (int)(branch & 1), out32);
        check(K_BYTES, is_status(s) && (s != CLAVEL_OK || (isfinite(out32[0]) && isfinite(out32[1]) && isfinite(out32[2]))),
              "clavel_fk_f32 on scrambled robot %ld: status %d", n, s);
        s = clavel_leg_angle_f32(&r32, leg, p32[0], p32[1], p32[2], &one32);
        check(K_BYTES, is_status(s) && (s == CLAVEL_OK ? isfinite(one32) : one32 == (float)SENTINEL),
              "clavel_leg_angle_f32 on scrambled robot %ld: status %d", n, s);
#if CLAVEL_TEST_JACOBIANS
        {
            clavel_pose_jacobians_f32 j;
            s = clavel_jacobians_f32(&r32, p32, branch, &j);
            check(K_BYTES, is_status(s) && (s != CLAVEL_OK || (isfinite(j.condition) && isfinite(j.measure))),
                  "clavel_jacobians_f32 on scrambled robot %ld: status %d", n, s);
        }
#endif
        s = clavel_robot_update_f32(&r32);
        check(K_BYTES, is_status(s), "clavel_robot_update_f32 on scrambled robot %ld: status %d", n, s);
#endif
    }
}

/* -- main ------------------------------------------------------------------------------------- */
static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) != 0) {
        fclose(f);
        return NULL;
    }
    long size = ftell(f);
    rewind(f);
    char *text = size >= 0 ? malloc((size_t)size + 1) : NULL;
    if (!text || fread(text, 1, (size_t)size, f) != (size_t)size) {
        free(text);
        fclose(f);
        return NULL;
    }
    text[size] = '\0';
    fclose(f);
    return text;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: conformance VECTORS.json\n");
        return 2;
    }
    char *text = slurp(argv[1]);
    if (!text) {
        perror(argv[1]);
        return 2;
    }
    char err[200];
    struct json *root = json_parse(text, err, sizeof err);
    free(text);
    if (!root) {
        fprintf(stderr, "%s: %s\n", argv[1], err);
        return 2;
    }
    const struct json *format = json_get(root, "format");
    if (!format || format->kind != JSON_STRING || strcmp(format->string, "clavel-conformance") != 0
        || integer(json_get(root, "version")) != 1) {
        fprintf(stderr, "%s: not clavel-conformance vectors of version 1\n", argv[1]);
        json_free(root);
        return 2;
    }
    check_status_names(root);
    const struct json *robots = field(root, "robots");
    struct robots first;
    int have_first = 0;
    for (size_t i = 0; i < count(robots); i++) {
        const struct json *entry = json_at(robots, i);
        robot_name = str(field(entry, "name"));
        struct robots rb = build(entry);
        if (!rb.ok)
            continue;
#if CLAVEL_TEST_FIRMWARE
        check_firmware(&rb, entry);
#endif
        check_ik(&rb, field(entry, "ik"));
        check_fk(&rb, field(entry, "fk"));
        check_leg_angle(&rb, field(entry, "leg_angle"));
#if CLAVEL_TEST_JACOBIANS
        check_jacobians(&rb, field(entry, "jacobians"));
        check_segments(&rb, field(entry, "segment_speed"));
#endif
#if CLAVEL_TEST_ENVELOPE
        check_envelope(field(entry, "envelope"));
#endif
        check_arbitrary_bytes(&rb, 500);
        if (!have_first) {
            first = rb;
            have_first = 1;
        }
    }
    robot_name = "(every robot)";
    if (have_first)
        check_bad_input(&first, field(root, "bad_input"));
    else
        check(K_CTOR_F64, 0, "no robot could be built");
    json_free(root);
    if (bad_file) {
        fprintf(stderr, "%s: a field is missing or of the wrong type\n", argv[1]);
        return 2;
    }
    long total = 0, failed = 0;
    for (int k = 0; k < K_COUNT; k++) {
        printf("%s: %ld checks, %ld failed\n", kind_name[k], checks[k], failures[k]);
        total += checks[k];
        failed += failures[k];
    }
    printf("f32: largest error %.3g rad, %.3g m over %ld answers; %ld times CLAVEL_NEAR_SINGULAR where f64 answered\n",
           f32_angle_err, f32_length_err, f32_answers, f32_near_singular);
#if CLAVEL_TEST_JACOBIANS
    printf("segment speed: the library's over the reference's from %.6f to %.6f\n", segment_ratio_min, segment_ratio_max);
#endif
    printf("total: %ld checks, %ld failed\n", total, failed);
    return failed ? 1 : 0;
}
