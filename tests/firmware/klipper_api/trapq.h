/* Klipper's move (klippy/chelper/trapq.h) as the kinematics see it, for the harness
 * (tests/firmware): a straight move from start_pos along the unit vector axes_r, the distance
 * travelled at time t being (start_v + half_accel t) t. */
#ifndef CLAVEL_HARNESS_TRAPQ_H
#define CLAVEL_HARNESS_TRAPQ_H
struct list_node { struct list_node *next, *prev; };
struct coord { double x, y, z; };
struct move {
    double print_time, move_t;
    double start_v, half_accel;
    struct coord start_pos, axes_r;
    struct list_node node;
};
#endif
