"""Servo-controlled walls: a wall's velocity set every step from its stress (docs/model.md 7.3).

For each active servo s (wall w moving along ``axis``, ``sign`` pointing from the wall
into the specimen), after the wall reactions of the step are known:

- wall stress (compression positive): sigma = -sign F_w[axis] / (L t), F_w the force the
  balls exert on the wall, L the loaded length (the separation of walls ``len_a`` and
  ``len_b`` across ``axis``, or the fixed ``length``), t = 1 m;
- wall-contact stiffness K = sum of k_n over the ball-wall contacts of w that carry a
  force in this step [N/m];
- gain G = alpha L t / (K dt): one step of wall motion v dt changes the wall force by
  K v dt (balls held), i.e. the stress by K v dt / (L t) = alpha (sigma_3 - sigma): at most
  the fraction alpha of the error;
- velocity v = G (sigma - sigma_3) + u outward (toward -sign), capped at |v| <= vmax; a wall
  with no contact (K = 0) moves at vmax toward its target;
- the integral term u (a proportional-integral servo when the integral time T_i > 0 steps):
  u += G (sigma - sigma_3) / T_i each step, kept within |u| <= vmax. A specimen that pushes
  the wall at a steady speed v_w leaves a proportional servo the error v_w / G; u learns
  v_w instead, and the error decays over about T_i steps.
- the interval sums: ``stress_sum`` += sigma and ``stress_steps`` += 1 every step of an active
  servo, so sum / steps is the mean wall stress over the steps since the reader last reset
  them (:meth:`rockdem.engine.System.servo_mean_stress`; the biaxial test's sample-interval
  mean, docs/model.md 7.3). They do not feed back into the velocity.

The velocity is used by the wall motion of the same step (:func:`.integrate.move_walls`).
"""

import math

from .jit import njit


@njit
def servo_walls(walls, wc, sv, dt):
    """Set the velocity of every active servo wall (see the module docstring); stores its stress and gain."""
    for s in range(sv.wall.shape[0]):
        if sv.active[s] == 0:
            continue
        w = sv.wall[s]
        ax = sv.axis[s]
        sign = sv.sign[s]
        la = sv.len_a[s]
        if la >= 0:
            length = abs(walls.p0[sv.len_b[s], 1 - ax] - walls.p0[la, 1 - ax])
        else:
            length = sv.length[s]
        sigma = -sign * walls.force[w, ax] / length
        k = 0.0
        for c in range(wc.ball.shape[0]):
            if wc.wall[c] == w and (wc.out[c, 0] != 0.0 or wc.out[c, 1] != 0.0):
                k += wc.kn[c]
        err = sigma - sv.target[s]
        vmax = sv.vmax[s]
        if k > 0.0:
            g = sv.alpha[s] * length / (k * dt)
            v = g * err
            if sv.isteps[s] > 0.0:
                sv.integ[s] = min(vmax, max(-vmax, sv.integ[s] + v / sv.isteps[s]))
                v += sv.integ[s]
        else:
            g = math.inf
            v = 0.0 if err == 0.0 else (vmax if err > 0.0 else -vmax)
        v = min(vmax, max(-vmax, v))
        walls.vel[w, ax] = -sign * v
        sv.stress[s] = sigma
        sv.gain[s] = g
        sv.stress_sum[s] += sigma
        sv.stress_steps[s] += 1.0
