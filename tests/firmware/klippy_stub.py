"""The parts of Klipper's host (klippy) that firmware/klipper/clavel_rotary_delta.py uses, for the
harness: config sections, the ``stepper`` module's rails and steppers, ``chelper.get_ffi``, the
toolhead's ``Move``, the printer and its reactor. Each reproduces Klipper's documented behaviour
for what the module calls, nothing more; the stepper kinematics run through the compiled
helper with the harness's own Klipper headers (tests/firmware/klipper_api).
"""

from __future__ import annotations

import math
import types
from typing import Any, Callable

import cffi

# The harness's view of Klipper's structs (tests/firmware/klipper_api/*.h), for cffi.
HARNESS_CDEFS = """
    struct stepper_kinematics;
    struct move;
    typedef double (*sk_calc_callback)(struct stepper_kinematics *sk, struct move *m, double move_time);
    typedef void (*sk_post_callback)(struct stepper_kinematics *sk);
    struct stepper_kinematics {
        double step_dist, commanded_pos;
        void *sc;
        double last_flush_time, last_move_time;
        void *tq;
        int active_flags;
        double gen_steps_pre_active, gen_steps_post_active;
        sk_calc_callback calc_position_cb;
        sk_post_callback post_cb;
    };
    struct list_node { struct list_node *next, *prev; };
    struct coord { double x, y, z; };
    struct move {
        double print_time, move_t;
        double start_v, half_accel;
        struct coord start_pos, axes_r;
        struct list_node node;
    };
    struct stepper_kinematics *clavel_rotary_delta_stepper_alloc(const double legs[42],
        const double *limits, int leg, double shoulder_height, double mm_per_unit);
    int clavel_rotary_delta_stepper_failures(struct stepper_kinematics *sk, int *last_status);
    void free(void *);
"""


def harness(path: str) -> tuple[Any, Any]:
    """(ffi, lib) of the compiled helper with the harness's struct definitions."""
    ffi = cffi.FFI()
    ffi.cdef(HARNESS_CDEFS)
    return ffi, ffi.dlopen(path)


def calc_position(ffi: Any, sk: Any, start: Any, axes_r: Any, start_v: float, half_accel: float,
                  t: float, move_t: float = 1.0) -> float:
    """What Klipper's iterative solver asks a stepper: its position at time t of a move."""
    m = ffi.new("struct move *")
    m.move_t, m.start_v, m.half_accel = move_t, start_v, half_accel
    m.start_pos.x, m.start_pos.y, m.start_pos.z = (float(v) for v in start)
    m.axes_r.x, m.axes_r.y, m.axes_r.z = (float(v) for v in axes_r)
    return float(sk.calc_position_cb(sk, m, t))


class ConfigError(Exception):
    pass


class CommandError(Exception):
    pass


_SENTINEL = object()


class Section:
    """A config section: options as text, Klipper's get/getfloat with defaults and bounds."""

    error = ConfigError

    def __init__(self, config: "Config", name: str, options: dict[str, str]):
        self.config, self.name, self.options = config, name, options

    def get_name(self) -> str:
        return self.name

    def get_printer(self) -> "Printer":
        return self.config.printer

    def getsection(self, name: str) -> "Section":
        return self.config.section(name)

    def get(self, option: str, default: Any = _SENTINEL) -> Any:
        if option in self.options:
            return self.options[option]
        if default is _SENTINEL:
            raise ConfigError(f"Option '{option}' in section '{self.name}' must be specified")
        return default

    def getfloat(self, option: str, default: Any = _SENTINEL, minval: float | None = None,
                 maxval: float | None = None, above: float | None = None, below: float | None = None) -> Any:
        if option not in self.options:
            if default is _SENTINEL:
                raise ConfigError(f"Option '{option}' in section '{self.name}' must be specified")
            return default
        v = float(self.options[option])
        if (minval is not None and v < minval) or (maxval is not None and v > maxval) or \
                (above is not None and v <= above) or (below is not None and v >= below):
            raise ConfigError(f"Option '{option}' in section '{self.name}' is out of range")
        return v


class Config(Section):
    def __init__(self, sections: dict[str, dict[str, str]], printer: "Printer"):
        self.sections, self.printer = sections, printer
        super().__init__(self, "printer", sections["printer"])

    def section(self, name: str) -> Section:
        return Section(self, name, self.sections.get(name, {}))


class Reactor:
    NOW, NEVER = 0.0, 9999999999999999.9

    def __init__(self) -> None:
        self.timers: list[Callable[[float], float]] = []

    def register_timer(self, callback: Callable[[float], float], waketime: float) -> None:
        self.timers.append(callback)


class Printer:
    command_error = CommandError

    def __init__(self) -> None:
        self.reactor = Reactor()
        self.shutdown: list[str] = []

    def get_reactor(self) -> Reactor:
        return self.reactor

    def invoke_shutdown(self, msg: str) -> None:
        self.shutdown.append(msg)


class Stepper:
    """A stepper: holds its kinematics; set_position as itersolve_set_position does (the
    kinematics' position at the coordinate, at rest)."""

    def __init__(self, name: str, ffi: Any):
        self.name, self.ffi, self.sk = name, ffi, None

    def get_name(self) -> str:
        return self.name

    def set_stepper_kinematics(self, sk: Any) -> None:
        self.sk = sk

    def set_trapq(self, tq: Any) -> None:
        pass

    def set_position(self, coord: Any) -> None:
        self.sk.commanded_pos = calc_position(self.ffi, self.sk, coord[:3], (0, 0, 0), 0.0, 0.0, 500.0, 1000.0)

    def get_commanded_position(self) -> float:
        return float(self.sk.commanded_pos)


class Rail:
    def __init__(self, config: Section, ffi: Any, default_position_endstop: float | None = None):
        self.name = config.get_name()
        self.position_endstop = config.getfloat("position_endstop", default_position_endstop)
        self.steppers = [Stepper(self.name, ffi)]

    def get_name(self) -> str:
        return self.name

    def get_homing_info(self) -> Any:
        return types.SimpleNamespace(position_endstop=self.position_endstop)

    def get_steppers(self) -> list[Stepper]:
        return self.steppers

    def set_position(self, coord: Any) -> None:
        for s in self.steppers:
            s.set_position(coord)


class Coord(tuple):  # type: ignore[type-arg]
    """Klipper's gcode.Coord: a tuple (x, y, z, e), padded with zeros."""

    def __new__(cls, t: Any) -> "Coord":
        t = tuple(t)
        return tuple.__new__(cls, t + (0,) * (4 - len(t)))


class Toolhead:
    Coord = Coord

    def __init__(self, max_velocity: float = 300.0, max_accel: float = 3000.0):
        self.max_velocity, self.max_accel = max_velocity, max_accel

    def get_max_velocity(self) -> tuple[float, float]:
        return self.max_velocity, self.max_accel

    def get_trapq(self) -> None:
        return None


class Move:
    """The toolhead's move as check_move sees it: start and end (x, y, z, e), axes_d, the cruise
    speed squared and the acceleration, limit_speed and move_error as in Klipper."""

    def __init__(self, start: Any, end: Any, speed: float, toolhead: Toolhead, printer: Printer):
        self.printer = printer
        self.start_pos = tuple(float(v) for v in start) + (0.0,)
        self.end_pos = tuple(float(v) for v in end) + (0.0,)
        self.axes_d = [e - s for s, e in zip(self.start_pos, self.end_pos)]
        self.move_d = math.sqrt(sum(d * d for d in self.axes_d[:3]))
        self.accel = toolhead.max_accel
        self.max_cruise_v2 = min(speed, toolhead.max_velocity) ** 2

    def limit_speed(self, speed: float, accel: float) -> None:
        self.max_cruise_v2 = min(self.max_cruise_v2, speed * speed)
        self.accel = min(self.accel, accel)

    def move_error(self, msg: str = "Move out of range") -> CommandError:
        return CommandError(f"{msg}: {self.end_pos[0]:.3f} {self.end_pos[1]:.3f} {self.end_pos[2]:.3f}")


def install_modules(ffi: Any) -> None:
    """Puts the stub ``stepper`` and ``chelper`` modules in sys.modules for the module's import."""
    import sys

    st = types.ModuleType("stepper")

    def lookup_rail(config: Section, need_position_minmax: bool = True, default_position_endstop: Any = None,
                    units_in_radians: bool = False) -> Rail:
        assert units_in_radians and not need_position_minmax
        return Rail(config, ffi, default_position_endstop)

    st.LookupRail = lookup_rail  # type: ignore[attr-defined]
    ch = types.ModuleType("chelper")
    ch.get_ffi = lambda: (ffi, None)  # type: ignore[attr-defined]
    sys.modules["stepper"], sys.modules["chelper"] = st, ch
