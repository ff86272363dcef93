"""The simulation state: structure of arrays, grouped in named tuples.

Kernels take these tuples directly (Numba treats them as tuples of arrays).
Shapes: N balls, W walls, F flat joints (with up to R elements each), S smooth joints,
C linear ball-ball candidate pairs, K ball-wall candidate pairs. SI units, unit
thickness t = 1 m (a disk's "volume" is its area times 1 m).
"""

from collections import namedtuple

import numpy as np

Balls = namedtuple(
    "Balls",
    [
        "pos",  # (N, 2) centre [m]
        "vel",  # (N, 2) velocity at t - dt/2 [m/s]; prescribed where fixed
        "theta",  # (N,) rotation, counter-clockwise [rad]
        "omega",  # (N,) angular velocity [rad/s]
        "radius",  # (N,) [m]
        "mass",  # (N,) rho * pi R^2 * t [kg]
        "inertia",  # (N,) m R^2 / 2 [kg m^2]
        "fix",  # (N,) uint8: bit 0 velocity prescribed, bit 1 rotation prescribed
        "ext_force",  # (N, 2) applied force [N]
        "ext_moment",  # (N,) applied moment [N m]
        "force",  # (N, 2) sum of contact forces of the last step [N]
        "moment",  # (N,) sum of contact moments of the last step [N m]
        "pos_build",  # (N, 2) centre at the last neighbour build [m]
        "lin_emod",  # (N,) effective modulus of linear contacts [Pa]
        "lin_kratio",  # (N,) normal/shear stiffness ratio of linear contacts [-]
        "lin_fric",  # (N,) friction coefficient of linear contacts [-]
    ],
)

Walls = namedtuple(
    "Walls",
    [
        "p0",  # (W, 2) first end [m]
        "p1",  # (W, 2) second end [m]
        "vel",  # (W, 2) prescribed velocity [m/s]
        "force",  # (W, 2) force the balls exert on the wall, last step [N]
        "emod",  # (W,) effective modulus E*_wall [Pa]
        "kratio",  # (W,) stiffness ratio [-]
        "fric",  # (W,) friction coefficient [-]
    ],
)

FlatJoints = namedtuple(
    "FlatJoints",
    [
        "a",  # (F,) int64 first ball (a < b)
        "b",  # (F,) int64 second ball
        "kn",  # (F,) normal stiffness E*/L [Pa/m]
        "ks",  # (F,) shear stiffness kn/kappa* [Pa/m]
        "ten",  # (F,) tensile strength sigma_c [Pa]
        "coh",  # (F,) cohesion c [Pa]
        "tanfa",  # (F,) tan(phi_b) [-]
        "fric",  # (F,) friction after breakage [-]
        "rbar",  # (F,) half-length of the interface [m]
        "le",  # (F,) element length 2 Rbar / N_r [m]
        "nr",  # (F,) int64 elements
        "gc0",  # (F,) surface gap at installation [m]
        "dth0",  # (F,) theta_b - theta_a at installation [rad]
        "active",  # (F,) uint8, 0 once deleted (all elements broken and open): the slot is then linear
        "intact",  # (F,) uint8, 1 while every element is bonded with one shear force fs1 (the fast law)
        "lkn",  # (F,) normal stiffness of the pair's linear contact after deletion [N/m]
        "lks",  # (F,) its shear stiffness [N/m]
        "lmu",  # (F,) its friction coefficient [-]
        "bonded",  # (F, R) uint8 per element
        "fse",  # (F, R) element shear force (on b, along t) [N]; after deletion [:, 0] is the linear one
        "fs1",  # (F,) the element shear force of an intact joint [N] (fse holds it too between runs)
        "event",  # (F, R) int8 break this step: 1 tension, 2 shear (cleared when recorded)
        "flag",  # (F,) uint8 any event this step
        "out",  # (F, 4) force on b (x, y) [N], moment on a, on b [N m]
        "row_start",  # (N+1,) joints with a == i are row_start[i]:row_start[i+1]
        "trans_start",  # (N+1,) joints with b == i are trans_idx[trans_start[i]:...]
        "trans_idx",  # (F,) int64
    ],
)

SmoothJoints = namedtuple(
    "SmoothJoints",
    [
        "a",  # (S,) int64 first ball (a < b), sorted by (a, b); never a pair with a flat-joint or linear slot
        "b",  # (S,) int64 second ball
        "normal",  # (S, 2) unit joint normal n_j, fixed in space, oriented from a's side to b's side [-]
        "kn",  # (S,) normal stiffness sj_kn [Pa/m]
        "ks",  # (S,) shear stiffness sj_ks [Pa/m]
        "area",  # (S,) cross-section A = 2 Rbar t, Rbar = sj_rmul min(R_a, R_b) [m^2]
        "ten",  # (S,) tensile strength sj_ten [Pa] (bonded)
        "coh",  # (S,) cohesion sj_coh [Pa] (bonded)
        "tanfa",  # (S,) tan(sj_fa) [-] (bonded)
        "fric",  # (S,) friction coefficient sj_fric [-] (unbonded)
        "tanda",  # (S,) tan(sj_da), dilation per unit slip [-] (unbonded)
        "un",  # (S,) normal opening along n_j since installation [m] (contact-point motion of b against a)
        "ud",  # (S,) dilation: opening at which the unbonded joint is stress-free [m]
        "fs",  # (S,) shear force on b along t_j = (-n_jy, n_jx) [N]
        "bonded",  # (S,) uint8, 1 while bonded
        "event",  # (S,) int8 break this step: 1 tension, 2 shear (cleared when recorded)
        "out",  # (S, 4) force on b (x, y) [N], moment on a, on b [N m]
        "row_start",  # (N+1,) smooth joints with a == i are row_start[i]:row_start[i+1]
        "trans_start",  # (N+1,) smooth joints with b == i are trans_idx[trans_start[i]:...]
        "trans_idx",  # (S,) int64
        "end_start",  # (N+1,) ball i's ends are end_slot[end_start[i]:end_start[i+1]] (derived; not saved)
        "end_slot",  # (2S,) int64 2 c + 0 for joint c's end a, 2 c + 1 for its end b: a's ends, then b's
    ],
)

SJ_DERIVED = ("end_start", "end_slot")  # SmoothJoints fields rebuilt from the others (not in a state dict)

Linear = namedtuple(
    "Linear",
    [
        "a",  # (C,) int64 (a < b), sorted by (a, b); never a pair that has a flat-joint or smooth-joint slot
        "b",  # (C,) int64
        "kn",  # (C,) normal stiffness [N/m]
        "ks",  # (C,) shear stiffness [N/m]
        "mu",  # (C,) friction coefficient [-]
        "fs",  # (C,) shear force on b along t [N]
        "out",  # (C, 4) like FlatJoints.out
        "row_start",  # (N+1,)
        "trans_start",  # (N+1,)
        "trans_idx",  # (C,)
    ],
)

WallContacts = namedtuple(
    "WallContacts",
    [
        "ball",  # (K,) int64, sorted by (ball, wall)
        "wall",  # (K,) int64
        "kn",  # (K,) [N/m]
        "ks",  # (K,) [N/m]
        "mu",  # (K,) [-]
        "fs",  # (K,) shear force on the wall along t [N]
        "out",  # (K, 3) force on the ball (x, y) [N], moment on the ball [N m]
        "start",  # (N+1,) candidates of ball i: start[i]:start[i+1]
    ],
)

Servos = namedtuple(
    "Servos",
    [
        "wall",  # (S,) int64 the servo-controlled wall
        "axis",  # (S,) int64 0: the wall moves along x, 1: along y
        "sign",  # (S,) +1 or -1: the direction along ``axis`` from the wall into the specimen
        "target",  # (S,) target wall stress [Pa], compression positive
        "alpha",  # (S,) fraction of the stress error one step may correct [-] (docs/model.md 7.3)
        "len_a",  # (S,) int64 walls whose separation across ``axis`` is the loaded length ...
        "len_b",  # (S,) int64 ... (-1: the fixed ``length``)
        "length",  # (S,) fixed loaded length [m] (used when len_a < 0)
        "vmax",  # (S,) largest wall speed [m/s]
        "active",  # (S,) uint8, 1 while the servo sets the wall's velocity
        "stress",  # (S,) the wall stress measured in the last step [Pa], compression positive
        "gain",  # (S,) the gain G used in the last step [m/s/Pa] (inf: no contact on the wall)
        "isteps",  # (S,) integral time T_i in steps (0: proportional only; docs/model.md 7.3)
        "integ",  # (S,) the integral term u: the wall velocity the servo has learnt the specimen needs [m/s]
        "stress_sum",  # (S,) sum of the wall stress over the steps since the last reset [Pa] (interval means)
        "stress_steps",  # (S,) the steps in ``stress_sum`` (float)
    ],
)

# Indices into the float array ``sim`` shared by the step loop.
SIM_DT, SIM_TIME, SIM_ALPHA, SIM_SKIN, SIM_GX, SIM_GY, SIM_STRESS, SIM_STRAIN, SIM_WALLDISP, SIM_SAFETY = range(10)
SIM_SIZE = 10

# Crack record columns (docs/model.md 5): integer and float parts.
CRACK_INT_FIELDS = ("step", "mode", "ball_a", "ball_b", "contact", "element")
CRACK_FLOAT_FIELDS = ("time", "x", "y", "angle_deg", "length", "stress", "strain")
# Crack modes: flat-joint element breaks 1, 2; bonded smooth-joint breaks 3, 4 (their ``contact``
# is the smooth-joint index, ``element`` 0).
MODE_TENSION, MODE_SHEAR = 1, 2
MODE_SJ_TENSION, MODE_SJ_SHEAR = 3, 4
SJ_MODE_OFFSET = 2  # smooth-joint crack mode = break kind (1 tension, 2 shear) + SJ_MODE_OFFSET


def csr_transpose(first, second, n):
    """Row starts of ``first`` (sorted) and a transposed index by ``second``.

    Returns (row_start (n+1,), trans_start (n+1,), trans_idx): the pairs with
    second == i are trans_idx[trans_start[i]:trans_start[i+1]], in increasing
    pair order (stable sort), so the gather order is fixed.
    """
    row_start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(first, minlength=n), out=row_start[1:])
    trans_start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(second, minlength=n), out=trans_start[1:])
    trans_idx = np.argsort(second, kind="stable").astype(np.int64, copy=False)  # (intp: no copy on 64 bits)
    return row_start, trans_start, trans_idx
