"""The simulation: a :class:`System` of bonded disks, walls and contacts.

Build one from arrays, install flat joints, run steps, read the state::

    sim = System(pos, radius, density=2400.0, lin_emod=20e9, lin_kratio=2.0, lin_fric=0.5)
    sim.add_wall((0, 0), (0.05, 0), velocity=(0, 0.005))
    sim.add_flat_joints(pairs, fj_emod=20e9, fj_kratio=2.0, fj_ten=4e6, fj_coh=10e6)
    sim.add_smooth_joints(crossing_pairs, dip=30.0, sj_kn=3e13, sj_ks=1.5e13, sj_fric=0.6)
    sim.run(1000)

One step, in order (see :mod:`rockdem.kernels.loop`): flat-joint forces and
breakage -> linear forces -> smooth-joint forces and breakage -> wall forces
and reactions -> crack records ->
gather, damping, centred-difference integration -> walls move -> blow-up
check -> neighbour rebuild when anything moved more than half the skin.
"""

import math
import time

import numpy as np

from . import heap, threadcap
from . import state as S
from .kernels import loop
from .kernels.jit import get_threads, set_threads
from .kernels.laws import fj_geometry, fj_stiffness, linear_pair_stiffness, sj_area, wall_normal_stiffness
from .kernels.forces import spread_intact
from .kernels.fpmode import flush_subnormals, restore_mode, start_threads
from .kernels.neighbors import find_in_rows, unjointed_pairs, wall_candidates
from .kernels.timestep import critical_step
from .model.params import compact, flat_joint_arrays, positive_array, smooth_joint_arrays
from .model.units import parse_quantity


def _compiled():
    """The step loop's compiled versions so far (0 without the JIT): a call that adds one loaded or compiled it."""
    return len(getattr(loop.run_steps, "overloads", ()))


class SimulationBlowup(RuntimeError):
    """The integration became unstable (NaN, or a ball moving too far in one step)."""


def _check_points(name, value, n=None):
    arr = np.ascontiguousarray(value, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 2 or (n is not None and arr.shape[0] != n):
        want = f"({n}, 2)" if n is not None else "(N, 2)"
        raise ValueError(f"{name}: expected shape {want}, got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.argwhere(bad)[0, 0])
        raise ValueError(f"{name}: row {i} is not finite: {arr[i].tolist()}")
    return arr


def _empty_servos():
    i, f = lambda: np.zeros(0, np.int64), lambda: np.zeros(0)  # noqa: E731
    return S.Servos(i(), i(), f(), f(), f(), i(), i(), f(), f(), np.zeros(0, np.uint8), f(), f(), f(), f(), f(), f())


def _empty_fj(n):
    return _make_fj(np.zeros(0, np.int64), np.zeros(0, np.int64), n, 1)


def _ones(shape, dtype):
    out = heap.zeros(shape, dtype)
    out.fill(1)
    return out


def _make_fj(a, b, n, nrmax, given=None):
    """Flat-joint arrays for sorted pairs (a, b), parameters zero, all elements unbonded.

    ``given``: {name: array} used as those fields instead of new zeros (gc0, dth0, bonded, fse).
    """
    f = a.size
    given = given or {}
    z = lambda: heap.zeros(f)  # noqa: E731  (staggered: the joint loop reads 25 arrays at j, rockdem.heap)
    row, tstart, tidx = S.csr_transpose(a, b, n)
    return S.FlatJoints(
        a=a,
        b=b,
        kn=z(),
        ks=z(),
        ten=z(),
        coh=z(),
        tanfa=z(),
        fric=z(),
        rbar=z(),
        le=z(),
        nr=heap.zeros(f, np.int64),
        gc0=given["gc0"] if "gc0" in given else z(),
        dth0=given["dth0"] if "dth0" in given else z(),
        active=_ones(f, np.uint8),
        intact=heap.zeros(f, np.uint8),
        lkn=z(),
        lks=z(),
        lmu=z(),
        bonded=given["bonded"] if "bonded" in given else heap.zeros((f, nrmax), np.uint8),
        fse=given["fse"] if "fse" in given else heap.zeros((f, nrmax)),
        fs1=z(),
        event=heap.zeros((f, nrmax), np.int8),
        flag=heap.zeros(f, np.uint8),
        out=heap.zeros((f, 4)),
        row_start=row,
        trans_start=tstart,
        trans_idx=tidx,
    )


def _empty_sj(n):
    return _make_sj(np.zeros(0, np.int64), np.zeros(0, np.int64), n)


def _make_sj(a, b, n):
    """Smooth-joint arrays for sorted pairs (a, b): parameters and state zero, unbonded."""
    s = a.size
    z = lambda: heap.zeros(s)  # noqa: E731  (staggered: rockdem.heap)
    row, tstart, tidx = S.csr_transpose(a, b, n)
    return S.SmoothJoints(
        a=a, b=b, normal=heap.zeros((s, 2)), kn=z(), ks=z(), area=z(), ten=z(), coh=z(), tanfa=z(), fric=z(),
        tanda=z(), un=z(), ud=z(), fs=z(), bonded=heap.zeros(s, np.uint8), event=heap.zeros(s, np.int8),
        out=heap.zeros((s, 4)), row_start=row, trans_start=tstart, trans_idx=tidx, **_sj_derived(row, tstart, tidx),
    )  # fmt: skip


def _sj_derived(row_start, trans_start, trans_idx):
    """The SmoothJoints fields S.SJ_DERIVED from the rows: each ball's joint ends in the gather's order.

    Ball i's ends are its joints as a (row order: slots row_start[i]..), then as b (trans_idx order),
    coded 2 c + 0 and 2 c + 1: one loop per ball instead of two.
    """
    n = row_start.size - 1
    na, nb = np.diff(row_start), np.diff(trans_start)
    end_start = np.zeros(n + 1, np.int64)
    np.cumsum(na + nb, out=end_start[1:])
    end_slot = np.empty(end_start[-1], np.int64)
    ball_a = np.repeat(np.arange(n), na)
    ball_b = np.repeat(np.arange(n), nb)
    # the k-th end of ball i as a sits at end_start[i] + k; as b at end_start[i] + na[i] + k
    end_slot[end_start[ball_a] + np.arange(ball_a.size) - row_start[ball_a]] = 2 * np.arange(ball_a.size)
    end_slot[end_start[ball_b] + na[ball_b] + np.arange(ball_b.size) - trans_start[ball_b]] = 2 * trans_idx + 1
    return {"end_start": end_start, "end_slot": end_slot}


def _pairs(name, pairs, n):
    """(a, b) of a (k, 2) pair list with a < b; ValueError for ids outside [0, n) or a ball paired with itself."""
    pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
    bad = (pairs.min(axis=1) < 0) | (pairs.max(axis=1) >= n) | (pairs[:, 0] == pairs[:, 1]) if pairs.size else []
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ValueError(f"{name}: row {i} {pairs[i].tolist()} has a ball id outside [0, {n}) or pairs a ball "
                         f"with itself")  # fmt: skip
    return pairs.min(axis=1), pairs.max(axis=1)


def _merged_pairs(old_a, old_b, a, b, n, kind):
    """(all_a, all_b, order): a family's pairs with the new ones appended and the order sorting them by (a, b)
    (None when they are sorted already: no permutation, no copies); ValueError naming the first pair given
    twice or already holding a ``kind`` joint."""
    all_a = np.concatenate([old_a, a]) if old_a.size else a
    all_b = np.concatenate([old_b, b]) if old_a.size else b
    da, db = all_a[1:], all_b[1:]
    if bool(np.all((da > all_a[:-1]) | ((da == all_a[:-1]) & (db > all_b[:-1])))):
        return all_a, all_b, None  # strictly increasing: sorted, and no pair twice
    order = np.lexsort((all_b, all_a))
    sa, sb = all_a[order], all_b[order]
    same = (sa[1:] == sa[:-1]) & (sb[1:] == sb[:-1])
    if same.any():
        i = int(np.argmax(same))
        raise ValueError(f"pairs: {[int(sa[i]), int(sb[i])]} is given twice or already has a {kind} joint")
    return all_a, all_b, order


def _state_taken(state, order, f, nrmax, take):
    """The ``state`` arrays that can be the System's own as they are (only with ``take`` and the pairs in order)."""
    if not take or order is not None:
        return {}
    want = {"gc0": ((f,), np.float64), "dth0": ((f,), np.float64), "bonded": ((f, nrmax), np.uint8),
            "fse": ((f, nrmax), np.float64)}  # fmt: skip
    out = {}
    for name, (shape, dtype) in want.items():
        a = state[name]
        if (isinstance(a, np.ndarray) and a.shape == shape and a.dtype == dtype and a.flags.c_contiguous
                and a.flags.writeable and a.flags.owndata):  # fmt: skip
            out[name] = a
    return out


def _take(arr, order):
    """``arr[order]`` (``arr`` itself when ``order`` is None)."""
    return arr if order is None else arr[order]


def _gaps(pos, radius, a, b):
    """Surface gaps |x_b - x_a| - R_a - R_b [m] of the pairs (a, b), column by column (no (k, 2) temporaries;
    the same values as ``np.linalg.norm(pos[b] - pos[a], axis=1) - radius[a] - radius[b]``)."""
    g = pos[b, 0] - pos[a, 0]
    dy = pos[b, 1] - pos[a, 1]
    g *= g
    dy *= dy
    g += dy
    np.sqrt(g, out=g)
    g -= radius[a]
    g -= radius[b]
    return g


def _blocks(n):
    """Slices of at most BLOCK items covering range(n): elementwise work in blocks bounds its temporaries."""
    return (slice(lo, min(lo + BLOCK, n)) for lo in range(0, n, BLOCK))


BLOCK = 1 << 12  # items per block of _blocks (4,096: temporaries of about 0.4 MB whatever the specimen)


def _joint_normals(normal, dip, k):
    """(k, 2) unit normals from ``normal`` ((2,) or (k, 2)) or ``dip`` [deg] (scalar or (k,)): exactly one given.

    A joint plane at dip delta (its trace's angle from the x axis, counter-clockwise) has the
    normal (-sin delta, cos delta).
    """
    if (normal is None) == (dip is None):
        raise ValueError("smooth joints: give the joint orientation as normal=... or dip=... (one of them)")
    if dip is not None:
        d = np.radians(np.broadcast_to(np.asarray(dip, np.float64), (k,)))
        nv = np.column_stack([-np.sin(d), np.cos(d)])
    else:
        nv = np.broadcast_to(np.asarray(normal, np.float64), (k, 2)).copy()
    length = np.hypot(nv[:, 0], nv[:, 1])
    bad = ~np.isfinite(length) | (length == 0)
    if np.any(bad):
        raise ValueError(f"smooth joints: joint {int(np.argmax(bad))} has no direction (normal {nv[np.argmax(bad)]})")
    return nv / length[:, None]


def linear_pair_law(balls, a, b):
    """(k_n [N/m], k_s [N/m], mu) of linear contacts between balls a and b (index arrays).

    :func:`rockdem.kernels.laws.linear_pair_stiffness` of the two balls' parameters.
    """
    r, e, k, f = balls.radius, balls.lin_emod, balls.lin_kratio, balls.lin_fric
    return linear_pair_stiffness(e[a], e[b], k[a], k[b], f[a], f[b], r[a], r[b])


class System:
    """Disks of unit thickness with linear and flat-joint contacts and wall segments.

    Parameters (SI units):
        positions: (N, 2) ball centres [m].
        radius: (N,) or scalar radii [m], > 0.
        density: (N,) or scalar ball density rho [kg/m^3], > 0; m = rho pi R^2 t, t = 1 m.
        lin_emod, lin_kratio, lin_fric: per-ball (or scalar) linear-model E* [Pa],
            kappa* [-] and friction [-]; a ball pair uses the mean E* and kappa*
            and the smaller friction (*decision*).
        damping: local damping coefficient alpha [-] (default 0.7).
        gravity: (g_x, g_y) [m/s^2], default off.
        skin: neighbour-list skin [m] (default 0.25 * smallest radius).
        timestep: "auto" (safety * critical step, recomputed when contacts change)
            or a fixed dt [s].
        safety: factor on the critical step (default 0.8).
    """

    def __init__(
        self,
        positions,
        radius,
        density,
        *,
        lin_emod=1e9,
        lin_kratio=1.0,
        lin_fric=0.5,
        damping=0.7,
        gravity=(0.0, 0.0),
        skin=None,
        timestep="auto",
        safety=0.8,
        blow_frac=0.25,
    ):
        pos = _check_points("positions", positions)
        n = pos.shape[0]
        if n == 0:
            raise ValueError("positions: a system needs at least one ball")
        heap.for_balls(n)  # large specimens: freed temporaries leave the process (rockdem.heap)
        radius = positive_array("radius", radius, n, "length")
        density = positive_array("density", density, n, "density")
        mass = density * np.pi * radius**2
        self.density = density
        if not (0.0 <= float(damping) < 1.0):
            raise ValueError(f"damping: {damping!r} is outside [0, 1)")
        if not (0.0 < float(safety) <= 1.0):
            raise ValueError(f"safety: {safety!r} is outside (0, 1]")
        skin = 0.25 * float(radius.min()) if skin is None else parse_quantity(skin, "length", "skin")
        if not (skin > 0 and math.isfinite(skin)):
            raise ValueError(f"skin: {skin!r} must be > 0")
        z = heap.zeros  # staggered within a page (the gather reads them all at i, rockdem.heap)
        self.balls = S.Balls(
            pos=heap.copy(pos),
            vel=z((n, 2)),
            theta=z(n),
            omega=z(n),
            radius=heap.copy(radius),
            mass=heap.copy(mass),
            inertia=heap.copy(0.5 * mass * radius**2),
            fix=z(n, np.uint8),
            ext_force=z((n, 2)),
            ext_moment=z(n),
            force=z((n, 2)),
            moment=z(n),
            pos_build=heap.copy(pos),
            lin_emod=positive_array("lin_emod", lin_emod, n, "pressure"),
            lin_kratio=positive_array("lin_kratio", lin_kratio, n),
            lin_fric=positive_array("lin_fric", lin_fric, n, allow_zero=True),
        )
        self.walls = S.Walls(
            np.zeros((0, 2)),
            np.zeros((0, 2)),
            np.zeros((0, 2)),
            np.zeros((0, 2)),
            np.zeros(0),
            np.zeros(0),
            np.zeros(0),
        )
        self.servos = _empty_servos()
        self.fj = _empty_fj(n)
        self.fj_params = {}
        self.sj = _empty_sj(n)
        self.sj_params = {}
        self.sj_tag = np.zeros(0, np.int64)
        self.sim = np.zeros(S.SIM_SIZE)
        self.sim[S.SIM_ALPHA] = damping
        self.sim[S.SIM_SKIN] = skin
        self.sim[S.SIM_GX], self.sim[S.SIM_GY] = gravity
        self.sim[S.SIM_SAFETY] = safety
        self.istate = np.zeros(2, np.int64)  # step, crack count
        if timestep == "auto":
            self.auto_dt = True
        else:
            dt = parse_quantity(timestep, "time", "timestep")
            if not (dt > 0 and math.isfinite(dt)):
                raise ValueError(f"timestep: {timestep!r} must be 'auto' or a time > 0")
            self.auto_dt = False
            self.sim[S.SIM_DT] = dt
        self.blow_frac = float(blow_frac)
        self._crack_int = np.zeros((0, len(S.CRACK_INT_FIELDS)), np.int64)
        self._crack_float = np.zeros((0, len(S.CRACK_FLOAT_FIELDS)))
        self.lin = None
        self.wc = None
        self._stale = True
        self._forget_critical_steps()

    # ------------------------------------------------------------------ setup
    @property
    def n(self):
        """Number of balls."""
        return self.balls.pos.shape[0]

    def add_wall(self, p0, p1, *, velocity=(0.0, 0.0), emod=None, kratio=1.0, fric=0.0):
        """Add a wall segment p0-p1 [m]; returns its index.

        emod: E*_wall [Pa] (default: the mean ball lin_emod); ball-wall k_n = E* 2R t / R
        = 2 E* t. kratio [-], fric [-] (default 0: frictionless platens).
        """
        pts = _check_points("wall ends", [p0, p1])
        vel = _check_points("wall velocity", [velocity])[0]
        emod = float(np.mean(self.balls.lin_emod)) if emod is None else parse_quantity(emod, "pressure", "emod")
        emod = positive_array("wall emod", emod, 1, "pressure")[0]
        kratio = positive_array("wall kratio", kratio, 1)[0]
        fric = positive_array("wall fric", fric, 1, allow_zero=True)[0]
        w = self.walls
        self.walls = S.Walls(
            np.vstack([w.p0, pts[:1]]),
            np.vstack([w.p1, pts[1:]]),
            np.vstack([w.vel, [vel]]),
            np.vstack([w.force, [[0.0, 0.0]]]),
            np.append(w.emod, emod),
            np.append(w.kratio, kratio),
            np.append(w.fric, fric),
        )
        self._stale = True
        return self.walls.p0.shape[0] - 1

    def remove_walls(self, indices=None):
        """Remove the given walls (default: all) and their servos; the other walls are renumbered in order."""
        keep = np.ones(self.walls.p0.shape[0], bool)
        keep[slice(None) if indices is None else list(indices)] = False
        self.walls = S.Walls(*(np.ascontiguousarray(a[keep]) for a in self.walls))
        new = np.cumsum(keep) - 1
        sv = self.servos
        ref = lambda i: np.where(i >= 0, new[np.maximum(i, 0)], -1)  # noqa: E731
        ok = keep[sv.wall] & ((sv.len_a < 0) | (keep[np.maximum(sv.len_a, 0)] & keep[np.maximum(sv.len_b, 0)]))
        sv = S.Servos(*(np.ascontiguousarray(a[ok]) for a in sv))
        self.servos = sv._replace(wall=new[sv.wall].astype(np.int64), len_a=ref(sv.len_a).astype(np.int64),
                                  len_b=ref(sv.len_b).astype(np.int64))  # fmt: skip
        self.wc = None
        self._stale = True

    def set_wall_velocity(self, index, velocity):
        """Prescribed wall velocity [m/s]."""
        self.walls.vel[index] = _check_points("wall velocity", [velocity])[0]

    def set_servo(self, wall, axis, target, *, between=None, length=None, alpha=0.5, max_speed, integral_steps=0.0):
        """Let the wall's velocity along ``axis`` (0: x, 1: y) follow a target stress, every step (docs/model.md 7.3).

        target: wall stress sigma_3 [Pa] (compression positive, >= 0); the stress is the wall
        force over L t, L the loaded length: the separation across ``axis`` of the two walls
        ``between`` = (i, j) (e.g. the platens of a biaxial test, so L follows their motion),
        or a fixed ``length`` [m]. alpha: the fraction of the stress error one step may correct,
        in (0, 1]; the gain G = alpha L t / (K dt) follows the wall's contact stiffness K each
        step (:mod:`rockdem.kernels.servo`). max_speed: the largest wall speed [m/s] (> 0).
        integral_steps: the integral time T_i in steps (>= 1), or 0 for a proportional servo: the
        integral term learns the velocity a moving specimen needs, so a constant wall velocity is
        followed without the proportional lag v / G.
        The wall moves toward the balls' centroid when its stress is below the target.
        Replaces an earlier servo of the same wall. Returns the servo's index.
        """
        nw = self.walls.p0.shape[0]
        wall = int(wall)
        if not 0 <= wall < nw:
            raise ValueError(f"wall: {wall} is not a wall index (0..{nw - 1})")
        if axis not in (0, 1):
            raise ValueError(f"axis: {axis!r} must be 0 (x) or 1 (y)")
        target = parse_quantity(target, "pressure", "target")
        if not (target >= 0 and math.isfinite(target)):
            raise ValueError(f"target: {target!r} must be a stress >= 0 (compression positive)")
        if not (0 < float(alpha) <= 1):
            raise ValueError(f"alpha: {alpha!r} is outside (0, 1]")
        if not (integral_steps == 0 or 1 <= float(integral_steps) < math.inf):
            raise ValueError(f"integral_steps: {integral_steps!r} must be 0 (proportional) or >= 1 steps")
        vmax = parse_quantity(max_speed, "speed", "max_speed")
        if not (vmax > 0 and math.isfinite(vmax)):
            raise ValueError(f"max_speed: {max_speed!r} must be > 0")
        if (between is None) == (length is None):
            raise ValueError("give the loaded length either as between=(wall_i, wall_j) or as length=<metres>")
        la = lb = -1
        fixed = 0.0
        if between is not None:
            la, lb = (int(i) for i in between)
            if not (0 <= la < nw and 0 <= lb < nw) or la == lb:
                raise ValueError(f"between: {between!r} must be two different wall indices (0..{nw - 1})")
        else:
            fixed = parse_quantity(length, "length", "length")
            if not (fixed > 0 and math.isfinite(fixed)):
                raise ValueError(f"length: {length!r} must be > 0")
        wall_at = 0.5 * (self.walls.p0[wall, axis] + self.walls.p1[wall, axis])
        sign = 1.0 if float(self.balls.pos[:, axis].mean()) >= wall_at else -1.0
        row = (wall, axis, sign, target, float(alpha), la, lb, fixed, vmax, 1, 0.0, 0.0, float(integral_steps), 0.0,
               0.0, 0.0)
        sv = self.servos
        keep = sv.wall != wall
        self.servos = S.Servos(*(np.ascontiguousarray(np.append(a[keep], np.asarray([v], a.dtype)))
                                 for a, v in zip(sv, row, strict=True)))  # fmt: skip
        return self.servos.wall.size - 1

    def servo_off(self, wall, velocity=(0.0, 0.0)):
        """Stop the servo of ``wall`` (kept, inactive); the wall then moves at ``velocity`` [m/s]."""
        self.servos.active[self.servos.wall == int(wall)] = 0
        self.set_wall_velocity(wall, velocity)

    @property
    def servo_stress(self):
        """{wall: stress [Pa] measured by its servo in the last step} (compression positive)."""
        sv = self.servos
        return {int(w): float(v) for w, v in zip(sv.wall, sv.stress, strict=True)}

    def servo_mean_stress(self, reset=True):
        """{wall: its servo's mean stress [Pa] over the steps since the last reset} (compression positive).

        The mean of the per-step stress sigma of :attr:`servo_stress` over those steps (the sums
        of :mod:`rockdem.kernels.servo`); a servo that has not stepped since (or is inactive)
        gives its last stress. ``reset``: start the next interval here.
        """
        sv = self.servos
        out = {}
        for w, last, total, n in zip(sv.wall, sv.stress, sv.stress_sum, sv.stress_steps, strict=True):
            out[int(w)] = float(total / n) if n > 0 else float(last)
        if reset:
            self.reset_servo_means()
        return out

    def reset_servo_means(self):
        """Start a new averaging interval for every servo (:meth:`servo_mean_stress`)."""
        self.servos.stress_sum[:] = 0.0
        self.servos.stress_steps[:] = 0.0

    def fix_balls(self, ids, velocity=None, omega=0.0, fix_rotation=True):
        """Prescribe the velocity [m/s] (and rotation rate [rad/s]) of balls ``ids``."""
        ids = np.asarray(ids, np.int64)
        if velocity is not None:
            self.balls.vel[ids] = velocity
        self.balls.fix[ids] |= 1
        if fix_rotation:
            self.balls.fix[ids] |= 2
            self.balls.omega[ids] = omega

    def free_balls(self, ids=None):
        """Release prescribed velocities (default: all balls)."""
        self.balls.fix[slice(None) if ids is None else np.asarray(ids, np.int64)] = 0

    def set_radii(self, radius):
        """Set every ball's radius [m] (scalar or (N,)), keeping positions and velocities.

        Mass rho pi R^2 t and inertia m R^2 / 2 follow (with the ball densities
        ``self.density``); the stiffnesses of installed flat joints and, at the
        next rebuild, of linear contacts follow too. The neighbour lists are
        marked stale (rebuilt, with a new time step, before the next step).
        Used by grain scaling in :mod:`rockdem.genesis`.
        """
        radius = positive_array("radius", radius, self.n, "length")
        b = self.balls
        b.radius[:] = radius
        b.mass[:] = self.density * np.pi * radius**2
        b.inertia[:] = 0.5 * b.mass * radius**2
        if self.fj.a.size:
            self._apply_fj_params()
        if self.sj.a.size:
            self._apply_sj_params()
        self._stale = True

    def add_flat_joints(self, pairs, state=None, take_state=False, **params):
        """Install flat joints between ball pairs (k, 2), all elements bonded.

        ``params``: the fj_* parameters (scalars, unit strings or one value per
        pair; see rockdem.model.params.FLAT_JOINT). Installation records
        the current gap g_c0 and relative rotation, so a new joint carries no force.
        A pair that already has a joint (flat or smooth) raises ValueError.

        ``state`` (a saved specimen's joints, for the first joints of a System only): {"gc0": (k,),
        "dth0": (k,), "bonded": (k, r), "fse": (k, r)} in the order of ``pairs``, installed instead of
        the gaps and rotations now and all elements bonded (elements beyond min(r, fj_nr max) unbonded,
        zero shear). With ``take_state`` an array already in the System's layout (same shape and dtype,
        C-contiguous, writable, owning its data) becomes the System's own, not a copy: the caller gives
        it up (Specimen.into_system: no full-size temporaries, docs/performance.md "Memory").
        """
        pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
        k = pairs.shape[0]
        a = np.minimum(pairs[:, 0], pairs[:, 1], out=heap.zeros(k, np.int64))  # (staggered: rockdem.heap)
        b = np.maximum(pairs[:, 0], pairs[:, 1], out=heap.zeros(k, np.int64))
        bad = (a < 0) | (b >= self.n) | (a == b)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(
                f"pairs: row {i} {pairs[i].tolist()} has a ball id outside [0, {self.n}) or pairs a ball with itself"
            )
        del bad
        p = flat_joint_arrays(params, k)
        if self.sj.a.size and k:
            hit = find_in_rows(self.sj.row_start, self.sj.b, a, b) >= 0
            if hit.any():
                i = int(np.argmax(hit))
                raise ValueError(f"pairs: {[int(a[i]), int(b[i])]} already has a smooth joint")
        old = self.fj
        nold = old.a.size
        if state is not None and nold:
            raise ValueError("state: only for the first flat joints of a System")
        all_a, all_b, order = _merged_pairs(old.a, old.b, a, b, self.n, "flat")
        nrmax = int(max(old.bonded.shape[1], p["fj_nr"].max() if k else 1))
        taken = _state_taken(state, order, k, nrmax, take_state) if state is not None else {}
        fj = _make_fj(_take(all_a, order), _take(all_b, order), self.n, nrmax, taken)
        del all_a, all_b
        pos, rad, th = self.balls.pos, self.balls.radius, self.balls.theta
        if state is not None:  # (nold == 0) the saved state, taken over or copied (permuted when out of order)
            for name in ("gc0", "dth0"):
                if name not in taken:
                    getattr(fj, name)[:] = _take(np.asarray(state[name], np.float64).reshape(k), order)
            for name in ("bonded", "fse"):
                if name not in taken:
                    arr = np.asarray(state[name]).reshape(k, -1)
                    r = min(nrmax, arr.shape[1])
                    getattr(fj, name)[:, :r] = _take(arr[:, :r], order)
        else:  # the old joints, then the new ones (all elements bonded, no shear, their gaps and rotations now)
            def fill(bonded, fse, gc0, dth0, active):
                bonded[:nold, : old.bonded.shape[1]] = old.bonded
                bonded[nold:] = np.arange(nrmax)[None, :] < p["fj_nr"][:, None]
                fse[:nold, : old.fse.shape[1]] = old.fse
                gc0[:nold] = old.gc0
                gc0[nold:] = _gaps(pos, rad, a, b)
                dth0[:nold] = old.dth0
                np.subtract(th[b], th[a], out=dth0[nold:])
                active[:nold] = old.active
                active[nold:] = 1

            dest = (fj.bonded, fj.fse, fj.gc0, fj.dth0, fj.active)
            if order is None:  # the pairs keep their order: in place, without temporaries
                fill(*dest)
            else:  # in the given order, then sorted
                given = [np.zeros_like(d) for d in dest]
                fill(*given)
                for d, g in zip(dest, given, strict=True):
                    d[:] = g[order]
                del given
        del a, b, pairs
        self.fj_params = {
            name: compact(_take(np.concatenate([self.fj_params.get(name, np.zeros(0, arr.dtype)), arr])
                                if nold else arr, order))
            for name, arr in p.items()
        }  # fmt: skip
        self.fj = fj
        del old, p
        self._apply_fj_params()
        self._stale = True

    def set_flat_joint_params(self, **params):
        """Change the parameters of the installed joints (scalars or one value per joint).

        Geometry (fj_nr, fj_rmul) may change only while every element is bonded.
        """
        f = self.fj.a.size
        p = flat_joint_arrays(params, f, require_all=False)
        if ("fj_nr" in p or "fj_rmul" in p) and (self.fj.bonded.sum() != self.fj_params["fj_nr"].sum()):
            raise ValueError("fj_nr and fj_rmul can change only on an undamaged specimen")
        if "fj_nr" in p and f:
            nrmax = int(p["fj_nr"].max())
            bonded = heap.zeros((f, nrmax), np.uint8)
            for j in range(f):
                bonded[j, : p["fj_nr"][j]] = 1
            self.fj = self.fj._replace(bonded=bonded, fse=heap.zeros((f, nrmax)), event=heap.zeros((f, nrmax), np.int8))
            self.fj.flag[:] = 0
        self.fj_params.update(p)
        self._apply_fj_params()
        self._stale = True

    def _apply_fj_params(self):
        """The joints' stiffnesses, strengths and geometry from ``fj_params`` and the radii (in blocks of joints)."""
        fj, p, balls = self.fj, self.fj_params, self.balls
        for s in _blocks(fj.a.size):
            a, b = fj.a[s], fj.b[s]
            ra, rb = balls.radius[a], balls.radius[b]
            fj.kn[s], fj.ks[s] = fj_stiffness(p["fj_emod"][s], p["fj_kratio"][s], ra, rb)
            fj.ten[s] = p["fj_ten"][s]
            fj.coh[s] = p["fj_coh"][s]
            fj.tanfa[s] = np.tan(np.radians(p["fj_fa"][s]))
            fj.fric[s] = p["fj_fric"][s]
            fj.nr[s] = p["fj_nr"][s]
            fj.rbar[s], fj.le[s] = fj_geometry(p["fj_rmul"][s], fj.nr[s], ra, rb)
            fj.lkn[s], fj.lks[s], fj.lmu[s] = linear_pair_law(balls, a, b)

    def _keep_flat_joints(self, keep):
        """Drop the flat joints where ``keep`` (F,) is False (their state and parameters go with them)."""
        old = self.fj
        idx = np.flatnonzero(keep)
        kept = lambda x: np.take(x, idx, out=heap.zeros(idx.size, x.dtype))  # noqa: E731  (staggered, one copy)
        fj = _make_fj(kept(old.a), kept(old.b), self.n, old.bonded.shape[1])
        for name in ("gc0", "dth0", "active", "bonded", "fse", "fs1", "intact", "event", "flag", "out"):
            getattr(fj, name)[:] = getattr(old, name)[idx]
        self.fj_params = {k: compact(np.ascontiguousarray(v[idx])) for k, v in self.fj_params.items()}
        self.fj = fj
        self._apply_fj_params()

    def add_smooth_joints(self, pairs, normal=None, dip=None, tag=None, **params):
        """Install smooth joints (docs/model.md 2.3) between ball pairs (k, 2).

        The joint plane is given by its unit ``normal`` ((2,) or (k, 2)) or its ``dip`` [deg]
        (the trace's angle from the x axis, counter-clockwise; scalar or (k,)); each normal is
        oriented from a's side to b's side (n_j . (x_b - x_a) > 0). ``params``: the sj_*
        parameters (rockdem.model.params.SMOOTH_JOINT; scalars, unit strings or one value per
        pair); sj_bonded says whether a joint starts bonded. ``tag``: an integer per pair kept
        with the joint (``sj_tag``: genesis stores the fracture index; default -1).
        A new joint carries no force (u_n = u_d = F_s = 0). *Decision* (as PFC replaces the
        contact model): a pair's flat joint, if it has one, is removed; a smooth-joint pair is
        never a linear candidate. A pair that already has a smooth joint raises ValueError.
        """
        a, b = _pairs("pairs", pairs, self.n)
        k = a.size
        p = smooth_joint_arrays(params, k)
        nv = _joint_normals(normal, dip, k)
        tag = np.full(k, -1, np.int64) if tag is None else np.broadcast_to(np.asarray(tag, np.int64), (k,)).copy()
        old = self.sj
        all_a, all_b, order = _merged_pairs(old.a, old.b, a, b, self.n, "smooth")
        if self.fj.a.size and k:
            self._keep_flat_joints(~np.isin(self.fj.a * self.n + self.fj.b, a * self.n + b))
        branch = self.balls.pos[b] - self.balls.pos[a]
        flip = np.sum(nv * branch, axis=1) < 0
        nv[flip] *= -1.0
        sj = _make_sj(_take(all_a, order), _take(all_b, order), self.n)
        sj.normal[:] = _take(np.concatenate([old.normal, nv]), order)
        for name in ("un", "ud", "fs", "out"):
            getattr(sj, name)[:] = _take(np.concatenate([getattr(old, name),
                                                         np.zeros((k,) + getattr(old, name).shape[1:])]), order)
        sj.bonded[:] = _take(np.concatenate([old.bonded, p["sj_bonded"].astype(np.uint8)]), order)
        self.sj_params = {
            name: compact(_take(np.concatenate([self.sj_params.get(name, np.zeros(0, arr.dtype)), arr]), order))
            for name, arr in p.items()
        }
        self.sj_tag = _take(np.concatenate([self.sj_tag, tag]), order)
        self.sj = sj
        self._apply_sj_params()
        self._stale = True

    def set_smooth_joint_params(self, **params):
        """Change the parameters of the installed smooth joints (scalars or one value per joint).

        sj_bonded, if given, sets the bond state too (1 bonds a joint again, 0 unbonds it).
        """
        p = smooth_joint_arrays(params, self.sj.a.size, require_all=False)
        self.sj_params.update(p)
        if "sj_bonded" in p:
            self.sj.bonded[:] = p["sj_bonded"]
        self._apply_sj_params()
        self._stale = True

    def _apply_sj_params(self):
        sj, p = self.sj, self.sj_params
        if sj.a.size == 0:
            return
        sj.kn[:] = p["sj_kn"]
        sj.ks[:] = p["sj_ks"]
        sj.area[:] = sj_area(p["sj_rmul"], self.balls.radius[sj.a], self.balls.radius[sj.b])
        sj.ten[:] = p["sj_ten"]
        sj.coh[:] = p["sj_coh"]
        sj.tanfa[:] = np.tan(np.radians(p["sj_fa"]))
        sj.fric[:] = p["sj_fric"]
        sj.tanda[:] = np.tan(np.radians(p["sj_da"]))


    # ------------------------------------------------------------ neighbours
    def rebuild(self):
        """Rebuild the neighbour lists, carry shear forces over, recompute dt."""
        b = self.balls
        skin = self.sim[S.SIM_SKIN]
        # pairs with a flat-joint or smooth-joint slot are handled there
        a_, b_, _ = unjointed_pairs(b.pos, b.radius, skin, self.fj.row_start, self.fj.b, self.sj.row_start,
                                    self.sj.b)  # fmt: skip
        row, tstart, tidx = S.csr_transpose(a_, b_, self.n)
        old = self.lin
        fs = np.zeros(a_.size)
        if old is not None and old.a.size and a_.size:
            idx = find_in_rows(old.row_start, old.b, a_, b_)
            hit = idx >= 0
            fs[hit] = old.fs[idx[hit]]
        kn, ks, mu = linear_pair_law(b, a_, b_)
        self.lin = S.Linear(a_, b_, kn, ks, mu, fs, np.zeros((a_.size, 4)), row, tstart, tidx)
        self._rebuild_walls(skin)
        b.pos_build[:] = b.pos
        self.sim[S.SIM_WALLDISP] = 0.0
        self._forget_critical_steps()
        if self.auto_dt:
            dt = critical_step(b, self.fj, self.lin, self.sj, self.wc, self.sim[S.SIM_SAFETY])
            if not math.isfinite(dt):
                if self.sim[S.SIM_DT] > 0:
                    dt = self.sim[S.SIM_DT]  # nothing touches now: keep the last step
                else:
                    raise ValueError(
                        "timestep: cannot be computed (no ball has a contact); "
                        "give timestep=<seconds> or bring balls into contact"
                    )
            self.sim[S.SIM_DT] = dt
        self._stale = False

    def _forget_critical_steps(self):
        """Drop the per-ball critical steps the step loop keeps between calls (kernels.loop.run_steps).

        They are made at the first joint deletion and updated for the balls of each deleted joint; they hold
        while the contacts, stiffnesses and masses do, so they go at every neighbour rebuild, which every change
        of those through the System's methods brings before the next step (every method that replaces the
        joint arrays marks the lists stale; from_state_dict drops them itself).
        """
        self._ball_dt = np.empty(0)
        self._active_seen = np.empty(0, np.uint8)

    def _rebuild_walls(self, skin):
        b, w = self.balls, self.walls
        ball, wall, start = wall_candidates(b.pos, b.radius, w.p0, w.p1, skin)
        fs = np.zeros(ball.size)
        old = self.wc
        if old is not None and old.ball.size and ball.size:
            idx = find_in_rows(old.start, old.wall, ball, wall)
            hit = idx >= 0
            fs[hit] = old.fs[idx[hit]]
        kn = wall_normal_stiffness(w.emod[wall])
        mu = w.fric[wall]
        ks = np.where(mu > 0, kn / w.kratio[wall], 0.0)
        self.wc = S.WallContacts(ball, wall, kn, ks, mu, fs, np.zeros((ball.size, 3)), start)

    # ------------------------------------------------------------------- run
    # Wall seconds spent in run() so far (steps and neighbour rebuilds): a lab test's wall time less
    # this is its own overhead (measurements, snapshots, files), which the benchmarks report.
    run_seconds = 0.0
    _slow = None  # the force loop's scratch (_slow_scratch)
    # The threads of each stretch of the step loop, fewer while the cores are shared (rockdem.threadcap): one for
    # the process, as its runs share its cores.
    thread_cap = threadcap.shared

    def run(self, nsteps):
        """Advance ``nsteps`` steps; raises SimulationBlowup on instability."""
        nsteps = int(nsteps)
        if nsteps < 0:
            raise ValueError(f"nsteps: {nsteps} must be >= 0")
        t0 = time.perf_counter()
        try:
            self._run(nsteps)
        finally:
            self.run_seconds += time.perf_counter() - t0

    def _run(self, nsteps):
        b = self.balls
        has_ext = bool(self.sim[S.SIM_GX] or self.sim[S.SIM_GY] or np.any(b.ext_force) or np.any(b.ext_moment))
        done = 0
        # intact joints step on one shear value (kernels.forces): marked in the run's first step and spread into
        # their elements in its last, or here if the run stops before it (fse is whole between runs)
        marked = False
        asked = get_threads()
        cap = self.thread_cap
        chunk = cap.chunk(asked, self.n)  # a long run in stretches, each read by the cap (rockdem.threadcap)
        start_threads(asked)  # workers made in the caller's mode, not the flushed one (kernels.fpmode)
        try:
            while done < nsteps:
                if self._stale:
                    self.rebuild()
                nthreads = cap.threads(asked)
                todo = nsteps - done if chunk is None else min(nsteps - done, chunk)
                mode = flush_subnormals()  # this thread's part of the step loop's arithmetic
                try:
                    if nthreads != asked:
                        set_threads(nthreads)  # the parallel regions' own count, not only their shares
                    first, marked = not marked, True
                    w0, c0, made = time.perf_counter(), time.process_time(), _compiled()
                    k, status, bad, self._crack_int, self._crack_float, self._ball_dt, self._active_seen = (
                        loop.run_steps(todo, self.balls, self.walls, self.fj, self.lin, self.sj, self.wc,
                                       self.servos, self.sim, self.istate, self._crack_int, self._crack_float,
                                       self._ball_dt, self._active_seen, self.auto_dt, self.blow_frac, has_ext,
                                       nthreads, first, done + todo == nsteps, self._slow_scratch())
                    )  # fmt: skip
                    if _compiled() == made:  # not a stretch that loaded or compiled the loop (serial, seconds)
                        cap.observe(nthreads, asked, time.perf_counter() - w0, time.process_time() - c0, self.n * k)
                finally:
                    try:
                        restore_mode(mode)
                    finally:
                        if nthreads != asked:
                            set_threads(asked)
                done += k
                if status == loop.BLOWUP:
                    b = self.balls
                    raise SimulationBlowup(
                        f"simulation blew up at step {self.step}: ball {bad} at {b.pos[bad].tolist()} has velocity "
                        f"{b.vel[bad].tolist()} m/s (moves more than {self.blow_frac} of its radius per step, or "
                        f"is not finite); reduce the time step (safety) or the loading speed"
                    )
                if status == loop.REBUILD:
                    self._stale = True
        except BaseException:
            if marked:
                spread_intact(self.fj)
            raise

    def _slow_scratch(self):
        """The force loop's scratch (kernels.loop.run_steps ``slow``), one uint32 per flat joint, kept from run to
        run: made once a run it cost a fresh mapping and its page faults at every lab-test sample of a large
        specimen (rockdem.heap maps large arrays)."""
        f = self.fj.a.shape[0]
        if self._slow is None or self._slow.shape[0] != f:
            self._slow = heap.zeros(f, np.uint32)
        return self._slow

    def set_context(self, stress, strain):
        """Axial stress [Pa] and strain [-] of the test, stored with the next crack records."""
        self.sim[S.SIM_STRESS] = stress
        self.sim[S.SIM_STRAIN] = strain

    # ------------------------------------------------------------- reading
    @property
    def dt(self):
        """Current time step [s] (computes it if needed)."""
        if self._stale:
            self.rebuild()
        return float(self.sim[S.SIM_DT])

    @property
    def time(self):
        """Simulated time [s]."""
        return float(self.sim[S.SIM_TIME])

    @property
    def step(self):
        """Steps done."""
        return int(self.istate[0])

    @property
    def wall_forces(self):
        """(W, 2) force the balls exert on each wall in the last step [N]."""
        return self.walls.force.copy()

    @property
    def n_cracks(self):
        return int(self.istate[1])

    @property
    def cracks(self):
        """Crack records as a dict of arrays (docs/model.md 5); mode 1 tension, 2 shear (flat-joint elements),
        3 tension, 4 shear (smooth joints)."""
        return self.cracks_since(0)

    def cracks_since(self, start):
        """The crack records from number ``start`` on (dict of arrays, as :attr:`cracks`)."""
        n = self.n_cracks
        out = {k: self._crack_int[start:n, j].copy() for j, k in enumerate(S.CRACK_INT_FIELDS)}
        out.update({k: self._crack_float[start:n, j].copy() for j, k in enumerate(S.CRACK_FLOAT_FIELDS)})
        return out

    def kinetic_energy(self):
        """Translational plus rotational kinetic energy [J] (velocities at t - dt/2)."""
        b = self.balls
        vx, vy, w = b.vel[:, 0], b.vel[:, 1], b.omega  # the same sums as sum(vel**2, axis=1), bit for bit, 4x faster
        return float(0.5 * np.sum(b.mass * (vx * vx + vy * vy)) + 0.5 * np.sum(b.inertia * (w * w)))

    def contacts(self):
        """Contacts that carry load or a bond now, as a dict of arrays.

        kind 0 flat joint, 1 linear ball-ball (or a deleted flat joint's slot), 2 smooth joint;
        index: slot in fj, lin or sj; a, b ball ids; fx, fy force on b [N] (last step);
        branch vector from a to b [m]; bonded: number of bonded elements (0 for linear
        contacts; 1 for a bonded smooth joint). Smooth joints are listed when bonded or loaded.
        Reads the slots of the last step as they are (a stale neighbour list still
        holds the last step's contacts; rebuilding here would zero their forces).
        """
        if self.lin is None:
            self.rebuild()
        fj, lin, pos = self.fj, self.lin, self.balls.pos
        live_fj = (fj.active != 0) | np.any(fj.out[:, :2] != 0, axis=1)
        af = np.flatnonzero(live_fj)
        al = np.flatnonzero(np.any(lin.out[:, :2] != 0, axis=1))
        sj = self.sj
        asj = np.flatnonzero((sj.bonded != 0) | np.any(sj.out[:, :2] != 0, axis=1))
        a = np.concatenate([fj.a[af], lin.a[al], sj.a[asj]])
        b = np.concatenate([fj.b[af], lin.b[al], sj.b[asj]])
        return {
            "kind": np.concatenate([1 - fj.active[af].astype(np.int8), np.ones(al.size, np.int8),
                                    np.full(asj.size, 2, np.int8)]),  # fmt: skip
            "a": a,
            "b": b,
            "index": np.concatenate([af, al, asj]),
            "fx": np.concatenate([fj.out[af, 0], lin.out[al, 0], sj.out[asj, 0]]),
            "fy": np.concatenate([fj.out[af, 1], lin.out[al, 1], sj.out[asj, 1]]),
            "branch": pos[b] - pos[a],
            "bonded": np.concatenate([fj.bonded[af].sum(axis=1), np.zeros(al.size, np.int64),
                                      sj.bonded[asj]]).astype(np.int64),  # fmt: skip
        }

    # ------------------------------------------------------------ checkpoint
    def state_dict(self):
        """Everything needed to continue bit-identically, as {name: numpy array}.

        Keys are "balls/pos", "fj/fse", ..., "sim", "istate", "cracks/int",
        "cracks/float", "fj_params/<name>" and "flags" (auto_dt, stale, blow_frac); with smooth
        joints also "sj/<field>", "sj_params/<name>" and "sj_tag" (none without them, so a
        checkpoint of a system without smooth joints is what it was before they existed).
        """
        if self.lin is None:
            self.rebuild()
        out = {}
        groups = [("balls", self.balls), ("walls", self.walls), ("fj", self.fj), ("lin", self.lin), ("wc", self.wc),
                  ("servo", self.servos)]
        if self.sj.a.size:
            groups.append(("sj", self.sj))
        for group, tup in groups:
            for name, arr in tup._asdict().items():
                if not (group == "sj" and name in S.SJ_DERIVED):
                    out[f"{group}/{name}"] = arr.copy()
        for name, arr in self.fj_params.items():
            out[f"fj_params/{name}"] = arr.copy()
        if self.sj.a.size:
            for name, arr in self.sj_params.items():
                out[f"sj_params/{name}"] = arr.copy()
            out["sj_tag"] = self.sj_tag.copy()
        n = self.n_cracks
        out["cracks/int"] = self._crack_int[:n].copy()
        out["cracks/float"] = self._crack_float[:n].copy()
        out["sim"] = self.sim.copy()
        out["istate"] = self.istate.copy()
        out["density"] = self.density.copy()
        out["flags"] = np.array([float(self.auto_dt), float(self._stale), self.blow_frac])
        return out

    @classmethod
    def from_state_dict(cls, state):
        """Rebuild a System saved by :meth:`state_dict` (continues bit-identically)."""
        self = cls.__new__(cls)
        get = lambda group, typ: typ(**{f: heap.copy(state[f"{group}/{f}"]) for f in typ._fields})  # noqa: E731
        self.balls = get("balls", S.Balls)
        self.walls = get("walls", S.Walls)
        fields = {f: heap.copy(state[f"fj/{f}"]) for f in S.FlatJoints._fields if f"fj/{f}" in state}  # (staggered)
        nf = fields["a"].size
        for name, dtype in (("intact", np.uint8), ("fs1", np.float64)):  # derived at each run: older checkpoints
            if name not in fields:  # lack them (made only then)
                fields[name] = heap.zeros(nf, dtype)
        self.fj = S.FlatJoints(**fields)
        self.lin = get("lin", S.Linear)
        self.wc = get("wc", S.WallContacts)
        if "servo/wall" in state:
            sv = {f: np.array(state[f"servo/{f}"]) for f in S.Servos._fields if f"servo/{f}" in state}
            for f in ("isteps", "integ", "stress_sum", "stress_steps"):  # older checkpoints: proportional, no sums
                sv.setdefault(f, np.zeros(sv["wall"].size))
            self.servos = S.Servos(**sv)
        else:
            self.servos = _empty_servos()
        self.fj_params = {k.split("/", 1)[1]: compact(np.array(v)) for k, v in state.items()
                          if k.startswith("fj_params/")}  # fmt: skip
        n = self.balls.pos.shape[0]
        if "sj/a" in state:
            sj = {f: np.array(state[f"sj/{f}"]) for f in S.SmoothJoints._fields if f not in S.SJ_DERIVED}
            self.sj = S.SmoothJoints(**sj, **_sj_derived(sj["row_start"], sj["trans_start"], sj["trans_idx"]))
        else:
            self.sj = _empty_sj(n)
        self.sj_params = {k.split("/", 1)[1]: compact(np.array(v)) for k, v in state.items()
                          if k.startswith("sj_params/")}  # fmt: skip
        self.sj_tag = np.array(state["sj_tag"], np.int64) if "sj_tag" in state else np.full(self.sj.a.size, -1)
        self.sim = np.array(state["sim"], np.float64)
        self.istate = np.array(state["istate"], np.int64)
        self.density = np.array(state["density"])
        flags = np.asarray(state["flags"])
        self.auto_dt, self._stale, self.blow_frac = bool(flags[0]), bool(flags[1]), float(flags[2])
        self._crack_int = np.array(state["cracks/int"], np.int64).reshape(-1, len(S.CRACK_INT_FIELDS))
        self._crack_float = np.array(state["cracks/float"], np.float64).reshape(-1, len(S.CRACK_FLOAT_FIELDS))
        self._forget_critical_steps()  # made again at the next deletion: the same values (kernels.loop.run_steps)
        return self
