# A rotary delta's kinematics through clavel's C library (kinematics: clavel_rotary_delta)
#
# Installed into a Klipper checkout by firmware/klipper/install.sh, as
# klippy/kinematics/clavel_rotary_delta.py, beside its compiled helper
# klippy/chelper/clavel/clavel_rotary_delta.so (kin_clavel_rotary_delta.c linked with clavel's
# static library). docs/FIRMWARE.md describes the options.
#
# What it does that the stock rotary_delta does not:
# - each stepper's arm angle is clavel's checked inverse kinematics (clavel_leg_angle_f64): a
#   position the leg cannot reach is reported (the printer shuts down) instead of a NaN angle;
# - calc_position is clavel's direct kinematics (clavel_fk_f64);
# - the geometry may be as built (per-stepper shoulder, axis, zero direction, platform joint);
# - with max_joint_velocity / max_joint_accel, check_move limits each move's speed and
#   acceleration so that every arm's rate and acceleration stay within them along the whole
#   move (the Jacobian d theta / d s along the segment, from the library);
# - with clavel_envelope, a move that leaves the certified envelope (clavel workspace
#   --envelope FILE) is refused.
# With none of these options set it plans every move exactly as the stock rotary_delta does.
import json
import logging
import math
import os
from decimal import Decimal, localcontext

import chelper
import stepper

HELPER = os.path.join(os.path.dirname(os.path.realpath(__file__)), '..', 'chelper', 'clavel',
                      'clavel_rotary_delta.so')

# The helper's functions (kin_clavel_rotary_delta.c); every geometry is 42 doubles: per leg
# shoulder[3], axis[3], zero_direction[3], upper_arm, forearm, platform_joint[3] (clavel's frame),
# its joint limits 30 (or NULL): per leg [lo, hi] of the arm angle, then the elbow and platform
# cones with their axes (none here).
CDEFS = """
    struct stepper_kinematics;
    struct clavel_klipper;
    struct clavel_klipper *clavel_klipper_alloc(const double legs[42], const double *limits,
        double shoulder_height, double mm_per_unit, int *status);
    void clavel_klipper_free(struct clavel_klipper *k);
    int clavel_klipper_set_envelope(struct clavel_klipper *k, double z0, double dz, int slabs,
        int sectors, const double *rin, const double *rout, int len);
    int clavel_klipper_leg_angle(const struct clavel_klipper *k, int leg, double x, double y,
        double z, double *theta1);
    int clavel_klipper_fk(const struct clavel_klipper *k, const double theta1[3], double pos[3]);
    int clavel_klipper_segment_limits(const struct clavel_klipper *k, const double start[3],
        const double end[3], double max_rate, double max_accel, double *speed, double *accel);
    int clavel_klipper_clip(const struct clavel_klipper *k, const double start[3],
        const double end[3], double out[3]);
    const char *clavel_klipper_status_name(int status);
    int clavel_klipper_paper_legs(double base_radius, double platform_radius,
        const double upper[3], const double lower[3], double legs[42]);
    struct stepper_kinematics *clavel_rotary_delta_stepper_alloc(const double legs[42],
        const double *limits, int leg, double shoulder_height, double mm_per_unit);
    int clavel_rotary_delta_stepper_failures(struct stepper_kinematics *sk, int *last_status);
    void free(void *);
"""

# Klipper's frame (bed, mm) is clavel's (shoulders' plane, m) turned by +30 degrees about z and
# raised by shoulder_height: p = Rz(-30 deg) (x, y, z - shoulder_height) / 1000
# (clavel.firmware.klipper.klipper_position_mm_to_p).
MM_PER_UNIT = 1000.
COS30, SIN30 = math.sqrt(3.) / 2., .5
PI60 = Decimal('3.14159265358979323846264338327950288419716939937510582097494')
STEPPERS = 'abc'


class error(Exception):
    pass


def get_helper(path=HELPER):
    """(ffi, lib) of the compiled helper; an error naming the fix when it is not built."""
    import cffi
    if not os.path.exists(path):
        raise error("clavel_rotary_delta: %s is missing: run firmware/klipper/install.sh"
                    " KLIPPER_DIR from the clavel repository" % (os.path.normpath(path),))
    ffi = cffi.FFI()
    ffi.cdef(CDEFS)
    return ffi, ffi.dlopen(path)


def exact_mm_to_m(text):
    """A length's decimal text in mm -> metres, correctly rounded (as clavel reads configs)."""
    with localcontext() as ctx:
        ctx.prec = 60
        return Decimal(text.strip()).scaleb(-3)


def deg_to_rad(degrees):
    """Degrees (a Decimal) -> radians, correctly rounded (clavel.robotfile.deg_to_rad)."""
    with localcontext() as ctx:
        ctx.prec = 60
        return float(degrees * PI60 / 180)


def to_clavel_vector(v):
    """A direction in Klipper's frame -> clavel's frame: Rz(-30 deg) v."""
    return [v[0] * COS30 - v[1] * -SIN30, v[0] * -SIN30 + v[1] * COS30, v[2]]


def to_clavel_point(v, shoulder_height):
    """A point in Klipper's frame (mm) -> clavel's (m)."""
    q = to_clavel_vector([v[0], v[1], v[2] - shoulder_height])
    return [c / MM_PER_UNIT for c in q]


def ideal_leg(base_radius, platform_radius, upper_arm, forearm, phi):
    """The paper's leg at angle phi (clavel.legs.Leg.ideal): 14 numbers, clavel's frame, m."""
    c, s = math.cos(phi), math.sin(phi)
    return ([base_radius * c, base_radius * s, 0.], [s, -c, 0.], [c, s, 0.], upper_arm, forearm,
            [platform_radius * c, platform_radius * s, 0.])


def read_vector(config, option, default):
    """An optional "x, y, z" option (three finite numbers), or ``default``."""
    text = config.get(option, None)
    if text is None:
        return default
    parts = [p.strip() for p in text.split(',')]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise config.error("Option '%s' in section '%s' must be three numbers x, y, z; got %r"
                           % (option, config.get_name(), text))
    return values


def read_geometry(config, stepper_configs, helper=None):
    """The stock options (and the optional as-built ones) -> (legs: 42 numbers in clavel's
    frame, m; shoulder_radius, shoulder_height, mm; per-stepper upper and lower arms, mm, and
    angles, degrees).

    As clavel.firmware.klipper.from_klipper reads them: r = shoulder_radius / 1000 (m), R = r +
    shoulder_radius / 1000 in decimal, leg angle = stepper angle - 30 degrees, each stepper's
    arms (stepper_a's by default), the lengths converted exactly from their decimals. With the
    default stepper angles the ideal legs are the library's (``helper``: (ffi, lib)), so that
    the robot is clavel's bit for bit; other angles use Python's sine and cosine (an ulp away).
    Each stepper may override, in Klipper's frame (mm, the bed's axes): ``shoulder`` (the
    shoulder joint), ``axis`` (the arm's rotation axis, the angle positive by the right-hand
    rule), ``zero_direction`` (the upper arm's direction at angle 0) and ``platform_joint`` (the
    forearm's joint on the effector, from the effector's centre)."""
    shoulder_radius = config.getfloat('shoulder_radius', above=0.)
    shoulder_height = config.getfloat('shoulder_height', above=0.)
    difference = exact_mm_to_m(config.get('shoulder_radius'))
    r = float(difference)
    with localcontext() as ctx:
        ctx.prec = 60
        R = float(Decimal(repr(r)) + difference)
    a_upper = stepper_configs[0].getfloat('upper_arm_length', above=0.)
    a_lower = stepper_configs[0].getfloat('lower_arm_length', above=0.)
    uppers, lowers, angles, phis, lengths = [], [], [], [], []
    for sconfig, angle in zip(stepper_configs, [30., 150., 270.]):
        uppers.append(sconfig.getfloat('upper_arm_length', a_upper, above=0.))
        lowers.append(sconfig.getfloat('lower_arm_length', a_lower, above=0.))
        angles.append(sconfig.getfloat('angle', angle))
        text = sconfig.get('angle', None)
        phis.append(deg_to_rad(Decimal(text.strip() if text is not None else repr(angle)) - 30))
        # The lengths' decimal texts as written (stepper_a's by default), converted exactly
        upper_text = sconfig.get('upper_arm_length', None) or stepper_configs[0].get(
            'upper_arm_length')
        lower_text = sconfig.get('lower_arm_length', None) or stepper_configs[0].get(
            'lower_arm_length')
        lengths.append((float(exact_mm_to_m(upper_text)), float(exact_mm_to_m(lower_text))))
    # The ideal legs: per leg shoulder, axis, zero direction, a, b, platform joint
    legs = [list(ideal_leg(R, r, a, b, phi)) for (a, b), phi in zip(lengths, phis)]
    if helper is not None and angles == [30., 150., 270.]:
        ffi, lib = helper
        paper = ffi.new('double[42]')
        if lib.clavel_klipper_paper_legs(
                R, r, ffi.new('double[3]', [a for a, b in lengths]),
                ffi.new('double[3]', [b for a, b in lengths]), paper) == 0:
            v = list(paper)
            legs = [[v[14 * i:14 * i + 3], v[14 * i + 3:14 * i + 6], v[14 * i + 6:14 * i + 9],
                     v[14 * i + 9], v[14 * i + 10], v[14 * i + 11:14 * i + 14]]
                    for i in range(3)]
    # The as-built overrides
    for leg, sconfig in zip(legs, stepper_configs):
        own = read_vector(sconfig, 'shoulder', None)
        if own is not None:
            leg[0] = to_clavel_point(own, shoulder_height)
        own = read_vector(sconfig, 'axis', None)
        if own is not None:
            leg[1] = to_clavel_vector(own)
        own = read_vector(sconfig, 'zero_direction', None)
        if own is not None:
            leg[2] = to_clavel_vector(own)
        own = read_vector(sconfig, 'platform_joint', None)
        if own is not None:
            leg[5] = [c / MM_PER_UNIT for c in to_clavel_vector(own)]
    flat = []
    for shoulder, axis, zero, a, b, joint in legs:
        flat += list(shoulder) + list(axis) + list(zero) + [a, b] + list(joint)
    return flat, shoulder_radius, shoulder_height, uppers, lowers, angles


def read_limits(stepper_configs):
    """The arms' optional ranges (``min_angle``, ``max_angle`` per stepper, degrees) as the 30
    numbers of joint limits, or None when no stepper has one."""
    inf = float('inf')
    ranges = []
    for sconfig in stepper_configs:
        lo = sconfig.getfloat('min_angle', None)
        hi = sconfig.getfloat('max_angle', None)
        lo = -inf if lo is None else math.radians(lo)
        hi = inf if hi is None else math.radians(hi)
        if not lo < hi:
            raise sconfig.error("min_angle must be below max_angle in section '%s'"
                                % (sconfig.get_name(),))
        ranges += [lo, hi]
    if all(math.isinf(v) for v in ranges):
        return None
    return (ranges + [math.pi] * 3 + [0., 0., -1.] * 3 + [math.pi] * 3 + [0., 0., 1.] * 3)


class Envelope:
    """The certified envelope of clavel workspace --envelope FILE (.json): the table, m."""
    def __init__(self, path):
        with open(path) as f:
            data = json.load(f)
        if data.get('format') != 'clavel-envelope' or data.get('units') != 'm':
            raise error("%s is not a clavel envelope (clavel workspace --envelope FILE.json)"
                        % (path,))
        self.z0, self.dz = float(data['z0']), float(data['dz'])
        self.slabs, self.sectors = int(data['slabs']), int(data['sectors'])
        inf = float('inf')
        self.rin = [inf if v is None else float(v)
                    for slab in data['rin'] for cell in slab for v in cell]
        self.rout = [-inf if v is None else float(v)
                     for slab in data['rout'] for cell in slab for v in cell]


class ClavelRotaryDeltaKinematics:
    def __init__(self, toolhead, config, helper=None):
        # Setup tower rails, as the stock rotary_delta
        stepper_configs = [config.getsection('stepper_' + a) for a in STEPPERS]
        rail_a = stepper.LookupRail(
            stepper_configs[0], need_position_minmax=False, units_in_radians=True)
        a_endstop = rail_a.get_homing_info().position_endstop
        rail_b = stepper.LookupRail(
            stepper_configs[1], need_position_minmax=False,
            default_position_endstop=a_endstop, units_in_radians=True)
        rail_c = stepper.LookupRail(
            stepper_configs[2], need_position_minmax=False,
            default_position_endstop=a_endstop, units_in_radians=True)
        self.rails = [rail_a, rail_b, rail_c]
        self.printer = config.get_printer()
        max_velocity, max_accel = toolhead.get_max_velocity()
        self.max_z_velocity = config.getfloat('max_z_velocity', max_velocity,
                                              above=0., maxval=max_velocity)
        self.ffi, self.lib = helper if helper is not None else get_helper()
        ffi, lib = self.ffi, self.lib
        (self.legs, shoulder_radius, self.shoulder_height, upper_arms, lower_arms,
         angles) = read_geometry(config, stepper_configs, (ffi, lib))
        self.limits = read_limits(stepper_configs)
        # The module's own options
        self.max_joint_velocity = config.getfloat('max_joint_velocity', None, above=0.)
        self.max_joint_accel = config.getfloat('max_joint_accel', None, above=0.)
        envelope_path = config.get('clavel_envelope', None)
        status = ffi.new('int *')
        legs = ffi.new('double[42]', self.legs)
        limits = ffi.NULL if self.limits is None else ffi.new('double[30]', self.limits)
        self.ctx = ffi.gc(lib.clavel_klipper_alloc(legs, limits, self.shoulder_height,
                                                   MM_PER_UNIT, status), lib.clavel_klipper_free)
        if self.ctx == ffi.NULL:
            raise config.error("clavel_rotary_delta: the geometry is not a robot clavel can"
                               " build (%s)" % (self.status_name(status[0]),))
        self.envelope = None
        if envelope_path is not None:
            try:
                env = Envelope(os.path.expanduser(envelope_path))
            except (OSError, ValueError, KeyError, TypeError, error) as e:
                raise config.error("clavel_envelope: %s" % (e,))
            res = lib.clavel_klipper_set_envelope(
                self.ctx, env.z0, env.dz, env.slabs, env.sectors,
                ffi.new('double[]', env.rin), ffi.new('double[]', env.rout), len(env.rin))
            if res:
                raise config.error("clavel_envelope: %s: the table does not fit its layout (%s)"
                                   % (envelope_path, self.status_name(res)))
            self.envelope = env
        # Each stepper's kinematics: clavel's inverse kinematics of its leg
        self.sks = []
        chelper_ffi, _ = chelper.get_ffi()
        for i, rail in enumerate(self.rails):
            for s in rail.get_steppers():
                sk = ffi.gc(lib.clavel_rotary_delta_stepper_alloc(
                    legs, limits, i, self.shoulder_height, MM_PER_UNIT), lib.free)
                if sk == ffi.NULL:
                    raise config.error("clavel_rotary_delta: no stepper kinematics for"
                                       " stepper_%s" % (STEPPERS[i],))
                self.sks.append((STEPPERS[i], sk))
                s.set_stepper_kinematics(chelper_ffi.cast(
                    'struct stepper_kinematics *', int(ffi.cast('uintptr_t', sk))))
        for s in self.get_steppers():
            s.set_trapq(toolhead.get_trapq())
        self.reported = 0
        reactor = self.printer.get_reactor()
        reactor.register_timer(self._check_failures, reactor.NOW)
        # Setup boundary checks, as the stock rotary_delta
        self.need_home = True
        self.fast_radius2 = -1.
        endstops = [rail.get_homing_info().position_endstop for rail in self.rails]
        try:
            eangles = [self.leg_angle(i, [0., 0., ep]) for i, ep in enumerate(endstops)]
            self.home_position = tuple(self.fk(eangles))
        except error as e:
            raise config.error("%s: check position_endstop and the geometry" % (e,))
        self.max_z = min(endstops)
        self.min_z = config.getfloat('minimum_z_position', 0, maxval=self.max_z)
        min_ua = min([shoulder_radius + ua for ua in upper_arms])
        min_la = min([la - shoulder_radius for la in lower_arms])
        self.max_xy2 = min(min_ua, min_la)**2
        arm_z = [self.elbow_z(i, ea) for i, ea in enumerate(eangles)]
        self.limit_z = min([az - la for az, la in zip(arm_z, lower_arms)])
        logging.info(
            "Delta max build height %.2fmm (radius tapered above %.2fmm)"
            % (self.max_z, self.limit_z))
        max_xy = math.sqrt(self.max_xy2)
        self.axes_min = toolhead.Coord((-max_xy, -max_xy, self.min_z))
        self.axes_max = toolhead.Coord((max_xy, max_xy, self.max_z))
        logging.info(
            "clavel_rotary_delta: clavel's kinematics (envelope %s, max_joint_velocity %s,"
            " max_joint_accel %s, joint limits %s)"
            % (envelope_path, self.max_joint_velocity, self.max_joint_accel,
               'set' if self.limits is not None else 'none'))
        self.checks_every_move = (self.envelope is not None
                                  or self.max_joint_velocity is not None
                                  or self.max_joint_accel is not None)
        self.set_position([0., 0., 0.], "")
    # The library's answers
    def status_name(self, status):
        return self.ffi.string(self.lib.clavel_klipper_status_name(status)).decode()
    def leg_angle(self, leg, pos):
        theta = self.ffi.new('double *')
        res = self.lib.clavel_klipper_leg_angle(self.ctx, leg, pos[0], pos[1], pos[2], theta)
        if res:
            raise error("clavel_rotary_delta: stepper_%s cannot reach %.3f %.3f %.3f (%s)"
                        % (STEPPERS[leg], pos[0], pos[1], pos[2], self.status_name(res)))
        return theta[0]
    def fk(self, angles):
        pos = self.ffi.new('double[3]')
        res = self.lib.clavel_klipper_fk(self.ctx, self.ffi.new('double[3]', list(angles)), pos)
        if res:
            raise error("clavel_rotary_delta: no position for the arm angles %s (%s)"
                        % (list(angles), self.status_name(res)))
        return [pos[0], pos[1], pos[2]]
    def elbow_z(self, leg, angle):
        """The height of leg's elbow (Klipper's frame, mm) at arm angle ``angle``."""
        shoulder, axis, zero = (self.legs[14 * leg:14 * leg + 3],
                                self.legs[14 * leg + 3:14 * leg + 6],
                                self.legs[14 * leg + 6:14 * leg + 9])
        nk = math.sqrt(sum(c * c for c in axis))
        k = [c / nk for c in axis]
        d = sum(a * b for a, b in zip(zero, k))
        u = [a - d * b for a, b in zip(zero, k)]
        nu = math.sqrt(sum(c * c for c in u))
        u = [c / nu for c in u]
        w_z = k[0] * u[1] - k[1] * u[0]
        z = shoulder[2] + self.legs[14 * leg + 9] * (u[2] * math.cos(angle) + w_z * math.sin(angle))
        return MM_PER_UNIT * z + self.shoulder_height
    def _check_failures(self, eventtime):
        for name, sk in self.sks:
            last = self.ffi.new('int *')
            count = self.lib.clavel_rotary_delta_stepper_failures(sk, last)
            if count:
                self.printer.invoke_shutdown(
                    "clavel_rotary_delta: stepper_%s was asked for %d position(s) its leg cannot"
                    " reach (%s); the stepper held its angle" % (name, count,
                                                                 self.status_name(last[0])))
                return self.printer.get_reactor().NEVER
        return eventtime + 1.
    # Klipper's kinematics interface
    def get_steppers(self):
        return [s for rail in self.rails for s in rail.get_steppers()]
    def calc_position(self, stepper_positions):
        return self.fk([stepper_positions[rail.get_name()] for rail in self.rails])
    def set_position(self, newpos, homing_axes):
        for rail in self.rails:
            rail.set_position(newpos)
        self.fast_radius2 = -1.
        if homing_axes == "xyz":
            self.need_home = False
    def clear_homing_state(self, clear_axes):
        # The three arms home together: clearing any axis clears all.
        if clear_axes:
            self.fast_radius2 = -1.
            self.need_home = True
    def home(self, homing_state):
        # The three arms home together, toward their endstops above the bed.
        homing_state.set_axes([0, 1, 2])
        start = [self.home_position[0], self.home_position[1], -1.]
        homing_state.home_rails(self.rails, start, self.home_position)
    # Boundary checks
    def stock_radius2(self, z):
        """The stock rotary_delta's squared radius limit at height z (mm^2): the arms' reach,
        narrowed above limit_z to a cone toward max_z."""
        if z > self.limit_z:
            return min(self.max_xy2, (self.max_z - z)**2)
        return self.max_xy2
    def below_home(self, pos):
        """Whether ``pos`` is on the vertical line of the home position, between min_z and it
        (where a return toward home is allowed past the other limits)."""
        return (tuple(pos[:2]) == tuple(self.home_position[:2])
                and self.min_z <= pos[2] <= self.home_position[2])
    def on_home_line(self, move):
        """Whether the move runs up or down the vertical line below the home position: the
        homing's own move, and the way back down from home, which a certified envelope need
        not hold (the arms are at their endstops at home)."""
        sp = move.start_pos
        return (tuple(sp[:2]) == tuple(self.home_position[:2])
                and sp[2] <= self.home_position[2] and self.below_home(move.end_pos))
    def check_envelope(self, move):
        """Refuses a move leaving the certified envelope (except one up or down the vertical
        line of the home position, which homing has just travelled)."""
        if self.on_home_line(move):
            return
        out = self.ffi.new('double[3]')
        res = self.lib.clavel_klipper_clip(
            self.ctx, self.ffi.new('double[3]', list(move.start_pos[:3])),
            self.ffi.new('double[3]', list(move.end_pos[:3])), out)
        if res == 0:
            return
        if math.isnan(out[0]):
            raise move.move_error("Move starts outside clavel's certified envelope")
        raise move.move_error("Move leaves clavel's certified envelope at %.3f %.3f %.3f"
                              % (out[0], out[1], out[2]))
    def check_joint_limits(self, move):
        """Limits the move's speed and acceleration so that every arm's rate stays within
        max_joint_velocity and its acceleration within max_joint_accel along the whole move."""
        if tuple(move.end_pos[:3]) == tuple(self.home_position[:3]):
            # The homing move (from a position Klipper forces, not the arms' own) or a return
            # to home: homing_speed and max_z_velocity govern it, as in the stock module.
            return
        inf = float('inf')
        speed, accel = self.ffi.new('double *'), self.ffi.new('double *')
        rate = inf if self.max_joint_velocity is None else self.max_joint_velocity
        alpha = inf if self.max_joint_accel is None else self.max_joint_accel
        res = self.lib.clavel_klipper_segment_limits(
            self.ctx, self.ffi.new('double[3]', list(move.start_pos[:3])),
            self.ffi.new('double[3]', list(move.end_pos[:3])), rate, alpha, speed, accel)
        if res:
            raise move.move_error("Move has no safe speed (%s)" % (self.status_name(res),))
        move.limit_speed(min(speed[0], math.sqrt(move.max_cruise_v2)), min(accel[0], move.accel))
    def check_move(self, move):
        x, y, z = move.end_pos[:3]
        radius2 = x * x + y * y
        moves_z = bool(move.axes_d[2])
        if radius2 <= self.fast_radius2 and not moves_z and not self.checks_every_move:
            return  # a horizontal move within the last limit found: nothing to check
        if self.need_home:
            raise move.move_error("Must home first")
        limit2 = self.stock_radius2(z)
        if radius2 > limit2 or not self.min_z <= z <= self.max_z:
            if not self.below_home(move.end_pos):
                raise move.move_error()
            limit2 = -1.
        if self.envelope is not None:
            self.check_envelope(move)
        if self.max_joint_velocity is not None or self.max_joint_accel is not None:
            self.check_joint_limits(move)
        if moves_z:
            move.limit_speed(self.max_z_velocity, move.accel)
            limit2 = -1.
        self.fast_radius2 = limit2
    def get_status(self, eventtime):
        return {
            'homed_axes': '' if self.need_home else 'xyz',
            'axis_minimum': self.axes_min,
            'axis_maximum': self.axes_max,
        }


def load_kinematics(toolhead, config):
    return ClavelRotaryDeltaKinematics(toolhead, config)
