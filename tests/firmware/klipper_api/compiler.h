/* The two definitions of Klipper's klippy/chelper/compiler.h that a kinematics file uses, for
 * the harness (tests/firmware): an exported symbol and the struct holding a member. */
#ifndef CLAVEL_HARNESS_COMPILER_H
#define CLAVEL_HARNESS_COMPILER_H
#include <stddef.h>
#define __visible __attribute__((externally_visible))
#define container_of(ptr, type, member) ((type *)((char *)(ptr) - offsetof(type, member)))
#endif
