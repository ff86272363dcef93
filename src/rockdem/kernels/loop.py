"""The step loop, compiled as a whole so Python is entered only between chunks.

Order of operations in one step (positions at t, velocities at t - dt/2):

1. contact forces, one parallel region: flat joints (element breakage, joint
   deletion; the intact ones marked in a run's first step and their shear spread into the elements in its
   last), linear ball-ball pairs (without a flat-joint or smooth-joint slot),
   smooth joints (breakage), ball-wall pairs;
2. the wall reaction forces (serial: fixed order), then the servo-controlled walls' velocities
   from their stresses (:mod:`.servo`; nothing without servos);
3. crack records for the elements and smooth joints that broke in 1 (only in a step with breaks);
4. gather per ball, damping, centred-difference update of v, x, omega, theta (the
   second parallel region);
5. walls move by their prescribed velocity; time and step advance;
6. blow-up check; time step recomputed if joints were deleted (the balls of the deleted joints only, once the
   per-ball steps are made: the same value as a full pass);
7. return to Python for a neighbour rebuild if anything moved more than skin/2.
"""

import numpy as np

from ..state import (
    SIM_ALPHA,
    SIM_DT,
    SIM_GX,
    SIM_GY,
    SIM_SAFETY,
    SIM_SKIN,
    SIM_STRAIN,
    SIM_STRESS,
    SIM_TIME,
    SIM_WALLDISP,
)
from .cracks import collect_cracks, grow_crack_buffers
from .forces import contact_forces
from .integrate import gather_and_integrate, move_walls, wall_reactions
from .jit import njit
from .servo import servo_walls
from .timestep import ball_critical_steps, smallest_step, update_critical_steps

DONE, REBUILD, BLOWUP = 0, 1, 2


@njit
def run_steps(nsteps, balls, walls, fj, lin, sj, wc, sv, sim, istate, ci, cf, ball_dt, active_seen, auto_dt, blow_frac,
              has_ext, nthreads, mark_first, spread_last, slow):
    """Advance up to ``nsteps`` steps. The parallel regions flush subnormal numbers to zero on every thread's
    share (:mod:`.fpmode`); the caller sets the same mode on its own thread around the call (System._run).

    ``sv``: the servo-controlled walls (rockdem.state.Servos; may be empty); ``sim``: float
    parameters/state (see rockdem.state.SIM_*); ``istate``:
    [step, crack count]; ``has_ext``: any external force, moment or gravity; ``nthreads``: the Numba
    threads in use (kernels.jit.get_threads: each takes a share of every contact family); ``ci``, ``cf``:
    the crack-record buffers (grown here when full). ``ball_dt``, ``active_seen``: each ball's critical step and
    the joints' active flags they were made from, or both empty: made by a full pass at the first joint deletion,
    then updated at each deletion for the balls of the joints deleted since (timestep.update_critical_steps: the
    values of a full pass, at a fraction of its cost). They hold while the contacts, stiffnesses and masses do:
    the caller keeps them from one call to the next and empties them at each neighbour rebuild (System.rebuild).
    ``mark_first``: the first step marks the intact flat joints (System.run's first call); ``spread_last``: the
    step ``nsteps``, if reached, writes the intact joints' shear into their elements (System.run's last call;
    kernels.forces: what ``mark_intact`` and ``spread_intact`` do, inside the force region; a no-op where no joint
    is marked intact). ``slow``: the force loop's scratch, at least one uint32 per flat joint
    (kernels.forces.contact_forces writes it before it reads it, every step, so the caller keeps one array from
    call to call instead of one made a call: System.run). Returns (steps done, status, bad ball or -1, ci, cf,
    ball_dt, active_seen), status DONE, REBUILD (neighbour lists are stale) or BLOWUP.
    """
    if slow.shape[0] < fj.a.shape[0]:  # the kernels do not check their bounds
        raise ValueError("run_steps: the scratch `slow` needs one entry per flat joint")
    dt = sim[SIM_DT]
    half_skin = 0.5 * sim[SIM_SKIN]
    for s in range(nsteps):
        nbreak, ndel = contact_forces(balls, walls, fj, lin, sj, wc, dt, nthreads, slow, mark_first and s == 0,
                                      spread_last and s == nsteps - 1)
        wall_reactions(walls, wc)
        if sv.wall.shape[0] > 0:
            servo_walls(walls, wc, sv, dt)
        if nbreak > 0:
            if istate[1] + nbreak > ci.shape[0]:
                ci, cf = grow_crack_buffers(ci, cf, istate[1] + nbreak)
            istate[1] = collect_cracks(
                balls, fj, sj, istate[0], sim[SIM_TIME], sim[SIM_STRESS], sim[SIM_STRAIN], ci, cf, istate[1]
            )
        nmoved, bad = gather_and_integrate(
            balls, fj, lin, sj, wc, dt, sim[SIM_ALPHA], sim[SIM_GX], sim[SIM_GY], has_ext, half_skin, blow_frac,
            nthreads,
        )
        sim[SIM_WALLDISP] += move_walls(walls, dt)
        sim[SIM_TIME] += dt
        istate[0] += 1
        if bad >= 0:
            return s + 1, BLOWUP, bad, ci, cf, ball_dt, active_seen
        if ndel > 0 and auto_dt:
            if ball_dt.shape[0] == 0:
                ball_dt = np.empty(balls.pos.shape[0])
                ball_critical_steps(balls, fj, lin, sj, wc, ball_dt)
                active_seen = fj.active.copy()
            else:
                update_critical_steps(balls, fj, lin, sj, wc, ball_dt, active_seen)
            new_dt = smallest_step(ball_dt, sim[SIM_SAFETY])
            if new_dt < np.inf:
                dt = new_dt
                sim[SIM_DT] = dt
        if nmoved > 0 or sim[SIM_WALLDISP] > half_skin:
            return s + 1, REBUILD, -1, ci, cf, ball_dt, active_seen
    return nsteps, DONE, -1, ci, cf, ball_dt, active_seen
