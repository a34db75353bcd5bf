/* Klipper's stepper-kinematics contract (klippy/chelper/itersolve.h), as documented there, for
 * the harness (tests/firmware): the iterative solver calls calc_position_cb(sk, move, t) with a
 * time t in [0, move->move_t] and expects the stepper's position (for a rotary delta, the arm
 * angle in radians) at the toolhead position of the move at t. active_flags names the axes the
 * stepper depends on. Field names and order follow Klipper's struct. */
#ifndef CLAVEL_HARNESS_ITERSOLVE_H
#define CLAVEL_HARNESS_ITERSOLVE_H
enum { AF_X = 1 << 0, AF_Y = 1 << 1, AF_Z = 1 << 2 };
struct stepper_kinematics;
struct move;
typedef double (*sk_calc_callback)(struct stepper_kinematics *sk, struct move *m, double move_time);
typedef void (*sk_post_callback)(struct stepper_kinematics *sk);
struct stepper_kinematics {
    double step_dist, commanded_pos;
    struct stepcompress *sc;
    double last_flush_time, last_move_time;
    struct trapq *tq;
    int active_flags;
    double gen_steps_pre_active, gen_steps_post_active;
    sk_calc_callback calc_position_cb;
    sk_post_callback post_cb;
};
#endif
