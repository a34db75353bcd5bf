/* The f32 functions against the f64 ones, pose by pose: bench/ffi/f32_accuracy.py writes a robot
 * (its legs and limits, as in the conformance vectors) and poses, this prints one line per pose.
 *
 *   f32_accuracy ROBOT_AND_POSES.json [ungated] > RESULTS.txt
 *
 * With "ungated" the f32 robot's refusal thresholds are disabled (near_singular_measure 0,
 * near_singular_condition and near_singular_angle INFINITY), to measure the errors the refusal
 * guards against.
 * Each pose p is a float (the f32 input) and read as that double by the f64 functions, so both
 * see the same pose; the f32 robot is the f64 one rounded to float, as a firmware would store it.
 * Per pose, the columns:
 *   ik_status64 ik_status32 ik_error  (rad: the largest |theta1_f32 - theta1_f64| of the legs)
 *   fk_status64 fk_status32 fk_error  (m: |p_f32 - p_f64|, largest coordinate; the direct
 *                                      kinematics of theta1 = the f64 answer rounded to float,
 *                                      assembly 0)
 *   leg_status32 leg_error            (rad: the largest error of clavel_leg_angle_f32 over the legs)
 * An error is -1 where either side did not answer. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clavel.h"
#include "json.h"

static double num(const struct json *v)
{
    if (v && v->kind == JSON_NUMBER)
        return v->number;
    if (v && v->kind == JSON_STRING)
        return strcmp(v->string, "inf") == 0 ? INFINITY : strcmp(v->string, "-inf") == 0 ? -INFINITY : NAN;
    return NAN;
}

static void vec(const struct json *v, double *out, size_t n)
{
    for (size_t i = 0; i < n; i++)
        out[i] = num(json_at(v, i));
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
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
    if (argc != 2 && !(argc == 3 && strcmp(argv[2], "ungated") == 0)) {
        fprintf(stderr, "usage: f32_accuracy ROBOT_AND_POSES.json [ungated]\n");
        return 2;
    }
    char *text = slurp(argv[1]);
    char err[200];
    struct json *root = text ? json_parse(text, err, sizeof err) : NULL;
    free(text);
    if (!root) {
        fprintf(stderr, "%s: cannot read (%s)\n", argv[1], text ? err : "no file");
        return 2;
    }
    clavel_leg_f64 legs[3];
    clavel_leg_f32 legs32[3];
    for (size_t i = 0; i < 3; i++) {
        const struct json *leg = json_at(json_get(root, "legs"), i);
        vec(json_get(leg, "shoulder"), legs[i].shoulder, 3);
        vec(json_get(leg, "axis"), legs[i].axis, 3);
        vec(json_get(leg, "zero_direction"), legs[i].zero_direction, 3);
        vec(json_get(leg, "platform_joint"), legs[i].platform_joint, 3);
        legs[i].upper_arm = num(json_get(leg, "upper_arm"));
        legs[i].forearm = num(json_get(leg, "forearm"));
        for (int j = 0; j < 3; j++) {
            legs32[i].shoulder[j] = (float)legs[i].shoulder[j];
            legs32[i].axis[j] = (float)legs[i].axis[j];
            legs32[i].zero_direction[j] = (float)legs[i].zero_direction[j];
            legs32[i].platform_joint[j] = (float)legs[i].platform_joint[j];
        }
        legs32[i].upper_arm = (float)legs[i].upper_arm;
        legs32[i].forearm = (float)legs[i].forearm;
    }
    clavel_limits_f64 lim;
    clavel_limits_f32 lim32;
    const struct json *l = json_get(root, "limits");
    int limited = l && l->kind == JSON_OBJECT;
    if (limited) {
        for (size_t i = 0; i < 3; i++) {
            vec(json_at(json_get(l, "actuator"), i), lim.actuator[i], 2);
            lim.elbow_cone[i] = num(json_at(json_get(l, "elbow_cone"), i));
            lim.platform_cone[i] = num(json_at(json_get(l, "platform_cone"), i));
            vec(json_at(json_get(l, "elbow_axis"), i), lim.elbow_axis[i], 3);
            vec(json_at(json_get(l, "platform_axis"), i), lim.platform_axis[i], 3);
            for (int j = 0; j < 2; j++)
                lim32.actuator[i][j] = (float)lim.actuator[i][j];
            lim32.elbow_cone[i] = (float)lim.elbow_cone[i];
            lim32.platform_cone[i] = (float)lim.platform_cone[i];
            for (int j = 0; j < 3; j++) {
                lim32.elbow_axis[i][j] = (float)lim.elbow_axis[i][j];
                lim32.platform_axis[i][j] = (float)lim.platform_axis[i][j];
            }
        }
    }
    clavel_robot_f64 r64;
    clavel_robot_f32 r32;
    int s64 = clavel_robot_from_legs_f64(legs, limited ? &lim : NULL, &r64);
    int s32 = clavel_robot_from_legs_f32(legs32, limited ? &lim32 : NULL, &r32);
    if (s64 != CLAVEL_OK || s32 != CLAVEL_OK) {
        fprintf(stderr, "%s: the robot is refused (%s, %s)\n", argv[1], clavel_status_name(s64),
                clavel_status_name(s32));
        return 2;
    }
    if (argc == 3) {
        r32.near_singular_measure = 0.0f;
        r32.near_singular_condition = INFINITY;
        r32.near_singular_angle = INFINITY;
    }
    unsigned branch = (unsigned)num(json_get(root, "branch"));
    const struct json *poses = json_get(root, "poses");
    for (size_t n = 0; poses && n < poses->len; n++) {
        double p[3];
        vec(json_at(poses, n), p, 3);
        float p32[3] = {(float)p[0], (float)p[1], (float)p[2]};
        double q[3] = {p32[0], p32[1], p32[2]};
        double t64[3];
        float t32[3];
        int i64 = clavel_ik_f64(&r64, q, branch, t64);
        int i32 = clavel_ik_f32(&r32, p32, branch, t32);
        double ik_err = -1.0;
        if (i64 == CLAVEL_OK && i32 == CLAVEL_OK) {
            ik_err = 0.0;
            for (int j = 0; j < 3; j++)
                ik_err = fmax(ik_err, fabs((double)t32[j] - t64[j]));
        }
        int f64s = -1, f32s = -1;
        double fk_err = -1.0;
        if (i64 == CLAVEL_OK) {
            float a32[3] = {(float)t64[0], (float)t64[1], (float)t64[2]};
            double a64[3] = {a32[0], a32[1], a32[2]}, x64[3];
            float x32[3];
            f64s = clavel_fk_f64(&r64, a64, 0, x64);
            f32s = clavel_fk_f32(&r32, a32, 0, x32);
            if (f64s == CLAVEL_OK && f32s == CLAVEL_OK) {
                fk_err = 0.0;
                for (int j = 0; j < 3; j++)
                    fk_err = fmax(fk_err, fabs((double)x32[j] - x64[j]));
            }
        }
        int leg_status = CLAVEL_OK;
        double leg_err = i64 == CLAVEL_OK ? 0.0 : -1.0;
        for (int j = 0; j < 3; j++) {
            float one;
            int s = clavel_leg_angle_f32(&r32, j, p32[0], p32[1], p32[2], &one);
            if (s != CLAVEL_OK) {
                if (leg_status == CLAVEL_OK)
                    leg_status = s;
                leg_err = -1.0;
            } else if (leg_err >= 0.0 && branch == 0) {
                leg_err = fmax(leg_err, fabs((double)one - t64[j]));
            }
        }
        printf("%d %d %.6e %d %d %.6e %d %.6e\n", i64, i32, ik_err, f64s, f32s, fk_err, leg_status, leg_err);
    }
    json_free(root);
    return 0;
}
