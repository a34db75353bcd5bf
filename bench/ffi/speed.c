/* The speed bench of the C library: clavel_ik_f64 and clavel_leg_angle_f64 (and their f32
 * twins) per call, against Klipper's rotary-delta arm angle (klipper_formula.c: double, no
 * checks) on the same poses, best of several interleaved repetitions. bench/ffi/run.py writes the
 * poses and reads the JSON this prints.
 *
 *   speed POSES.bin REPS  (POSES.bin: n, then n clavel positions (m, base frame) and the same n
 *                          positions in Klipper's bed frame (mm), little-endian doubles; the
 *                          robot's Klipper parameters first: shoulder_radius, shoulder_height,
 *                          upper_arm, lower_arm (mm), angles (deg) x 3)
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "clavel.h"
#include "klipper_formula.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static volatile double sink;

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: speed POSES.bin REPS\n");
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    int reps = atoi(argv[2]);
    double head[8];
    double count;
    if (fread(head, sizeof(double), 8, f) != 8 || fread(&count, sizeof(double), 1, f) != 1 || count < 1) {
        fprintf(stderr, "%s: bad header\n", argv[1]);
        return 2;
    }
    size_t n = (size_t)count;
    double *p = malloc(3 * n * sizeof *p), *k = malloc(3 * n * sizeof *k);
    float *p32 = malloc(3 * n * sizeof *p32);
    double *out = malloc(3 * n * sizeof *out);
    float *out32 = malloc(3 * n * sizeof *out32);
    if (!p || !k || !p32 || !out || !out32 || fread(p, sizeof(double), 3 * n, f) != 3 * n
        || fread(k, sizeof(double), 3 * n, f) != 3 * n) {
        fprintf(stderr, "%s: short file\n", argv[1]);
        return 2;
    }
    fclose(f);
    for (size_t i = 0; i < 3 * n; i++)
        p32[i] = (float)p[i];

    /* Klipper's steppers, and clavel's robot of the same printer (clavel_klipper_robot_f64). */
    struct klipper_arm arms[3];
    for (int i = 0; i < 3; i++)
        klipper_arm_init(&arms[i], head[0], head[1], head[5 + i] * (3.14159265358979323846 / 180.0), head[2], head[3]);
    clavel_robot_f64 robot;
    clavel_robot_f32 robot32;
    double r = head[0] / 1000.0; /* Klipper gives R - r only: r = R - r, as clavel.firmware.klipper */
    if (clavel_paper_robot_f64(2.0 * r, r, head[2] / 1000.0, head[3] / 1000.0, &robot) != CLAVEL_OK
        || clavel_paper_robot_f32((float)(2.0 * r), (float)r, (float)(head[2] / 1000.0), (float)(head[3] / 1000.0),
                                  &robot32) != CLAVEL_OK) {
        fprintf(stderr, "cannot build the robot\n");
        return 2;
    }

    /* Agreement first: the same angles, the same branch (knee out). */
    double worst = 0.0;
    size_t failed = 0;
    for (size_t i = 0; i < n; i++) {
        double t[3];
        if (clavel_ik_f64(&robot, &p[3 * i], 0, t) != CLAVEL_OK) {
            failed++;
            continue;
        }
        for (int j = 0; j < 3; j++) {
            double kt = klipper_arm_angle(&arms[j], k[3 * i], k[3 * i + 1], k[3 * i + 2]);
            double e = fabs(kt - t[j]);
            if (!(e <= worst))
                worst = e;
        }
    }

    double best[6] = {INFINITY, INFINITY, INFINITY, INFINITY, INFINITY, INFINITY};
    for (int rep = 0; rep < reps; rep++) {
        double t0 = now(), acc = 0.0;
        for (size_t i = 0; i < n; i++)
            for (int j = 0; j < 3; j++)
                acc += klipper_arm_angle(&arms[j], k[3 * i], k[3 * i + 1], k[3 * i + 2]);
        double t1 = now();
        for (size_t i = 0; i < n; i++)
            for (int j = 0; j < 3; j++)
                acc += (double)clavel_leg_angle_f64(&robot, j, p[3 * i], p[3 * i + 1], p[3 * i + 2], &out[3 * i + j]);
        double t2 = now();
        for (size_t i = 0; i < n; i++)
            acc += (double)clavel_ik_f64(&robot, &p[3 * i], 0, &out[3 * i]);
        double t3 = now();
        for (size_t i = 0; i < n; i++)
            for (int j = 0; j < 3; j++)
                acc += (double)clavel_leg_angle_f32(&robot32, j, p32[3 * i], p32[3 * i + 1], p32[3 * i + 2],
                                                    &out32[3 * i + j]);
        double t4 = now();
        for (size_t i = 0; i < n; i++)
            acc += (double)clavel_ik_f32(&robot32, &p32[3 * i], 0, &out32[3 * i]);
        double t5 = now();
        for (size_t i = 0; i < 3 * n; i++)
            acc += out[i] + (double)out32[i];
        sink = acc;
        double t[6] = {t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, 0.0};
        for (int j = 0; j < 5; j++)
            if (t[j] < best[j])
                best[j] = t[j];
    }
    double calls = 3.0 * (double)n; /* leg angles per run; the IK solves n poses of 3 legs */
    printf("{\"poses\": %zu, \"reps\": %d, \"ik_failed\": %zu, \"max_angle_difference\": %.3e,\n", n, reps, failed,
           worst);
    printf(" \"ns_per_leg\": {\"klipper_formula\": %.3f, \"clavel_leg_angle_f64\": %.3f, \"clavel_ik_f64\": %.3f,"
           " \"clavel_leg_angle_f32\": %.3f, \"clavel_ik_f32\": %.3f}}\n",
           1e9 * best[0] / calls, 1e9 * best[1] / calls, 1e9 * best[2] / calls, 1e9 * best[3] / calls,
           1e9 * best[4] / calls);
    free(p);
    free(k);
    free(p32);
    free(out);
    free(out32);
    return 0;
}
