"""Automatic calibration of flat-joint parameters to lab targets (docs/studies.md section 2).

Targets (SI): any of ``young`` (E), ``ucs``, ``tensile`` (sigma_t, direct tension),
``brazilian`` (the splitting strength 2F / (pi D t) of a Brazilian test on a disk, as the
mortar's tensile strength was measured), ``poisson`` (nu), ``friction_angle`` [deg] and
``cohesion`` (the Mohr-Coulomb envelope of the compression test and biaxial tests at several
confinements: rockdem.studies.envelope_target). Parameters adjusted: fj_emod (for E), fj_coh
(for UCS, or for the cohesion: one of them), fj_ten (for sigma_t or the Brazilian strength: one
of them, they move the same parameter), fj_kratio (for nu, only when a nu target is given),
fj_fric (for the friction angle: on a packing it, not fj_fa, sets the envelope's slope; docs/studies.md
section 2 gives the small study that chose it). fj_fa is held (``--set fj_fa=...``): it shifts the ratio of the
Brazilian strength to the UCS and the fj_coh / fj_ten below which the disks crush (docs/studies.md section 2,
"What fj_fa does to a disk"); a calibration whose Brazilian tests crushed says so in its message, with the ratio
the targets ask and the largest its valid splits reached.

Over several packings (``rockdem calibrate --seeds 1,2,3``) every simulation is one test per
packing and the property matched is their mean (rockdem.studies.calibration_run); the result
reports each property's spread over the packings at the final parameters.

Two modes:

- ``sequential``: the thesis's order, automated. fj_kratio for nu, then fj_ten for
  sigma_t (tension tests), fj_emod for E and fj_coh for UCS (compression tests), each a
  one-dimensional root search (a proportional first step, then secant steps), then a
  check of everything together; repeated until all errors are within ``tol`` or the
  budget is spent.
- ``joint``: all parameters at once by a Broyden method in log space: log(property)
  ~ J log(parameter), J starting diagonal (the near-proportional relations E ~ fj_emod,
  UCS ~ fj_coh, sigma_t ~ fj_ten) or taken, with the first guess, from a parametric
  study's response surface (``--prior``, rockdem.studies.prior), and updated from every
  new simulation.

Both go through :class:`Evaluations`, which caches every simulation by (test,
parameters): a compression test yields E, nu and UCS at once and is never run twice
for the same parameters.
"""

import math

import numpy as np

from ..analysis.envelope import implied_ucs

# property -> (test that measures it, parameter that moves it, first-guess exponent)
PROPERTIES = {
    "poisson": ("ucs", "fj_kratio", None),
    "tensile": ("tension", "fj_ten", 1.0),
    "brazilian": ("brazilian", "fj_ten", 1.0),
    "young": ("ucs", "fj_emod", 1.0),
    "ucs": ("ucs", "fj_coh", 1.0),
    "cohesion": ("envelope", "fj_coh", 1.0),  # c = C_0 / (2 sqrt q), C_0 ~ fj_coh as the UCS is
    # phi ~ fj_fric^0.3 on the small study's packing (docs/studies.md section 2): a first step and the joint mode's
    # starting Jacobian, then secant steps in log space, each move at most FRICTION_MAX_FACTOR
    "friction_angle": ("envelope", "fj_fric", 0.3),
}
ORDER = ("poisson", "tensile", "brazilian", "young", "ucs", "cohesion", "friction_angle")
# the simulated property each target is matched with: nu before crack initiation (the ISRM tangent of a
# cracking specimen mixes elasticity with dilation, docs/labtests.md)
RESULT_KEY = {"young": "young_pa", "ucs": "ucs_pa", "tensile": "tensile_pa", "brazilian": "brazilian_pa",
              "poisson": "poisson_elastic", "friction_angle": "friction_angle_deg",
              "cohesion": "cohesion_pa"}  # fmt: skip
MAX_BACKOFFS = 3  # joint mode: halvings of a step that gave an invalid property before the calibration stops
PARAM_BOUNDS = {"fj_emod": (1e6, 1e13), "fj_coh": (1e3, 1e10), "fj_ten": (1e3, 1e10), "fj_kratio": (1.0, 10.0),
                "fj_fric": (0.01, 10.0)}  # fmt: skip
# the friction angle's response to fj_fric curves (phi 44, 56, 73 deg at fj_fric 0.2, 0.5, 1.0 in the small study):
# a move of fj_fric is at most this factor, up or down
FRICTION_MAX_FACTOR = 2.0


def check_budget(tol, max_sims):
    """ValueError for a tolerance outside (0, 0.5) or a simulation budget below 1 (checked before any work)."""
    if not (0 < tol < 0.5):
        raise ValueError(f"--tol: {tol!r} is outside (0, 0.5)")
    if max_sims < 1:
        raise ValueError(f"--max-sims: {max_sims!r} must be >= 1")


def check_targets(targets):
    """ValueError for contradictory targets: two that move one parameter (a direct-tension and a Brazilian
    strength both move fj_ten), a tensile strength at or above the UCS (given, or implied by c and phi), a
    UCS, friction angle and cohesion all three (C_0 = 2 c cos phi / (1 - sin phi)), a cohesion without a
    friction angle, a friction angle outside (0, 90) deg."""
    check_envelope_targets(targets)
    by_param = {}
    for prop in targets:
        if prop in PROPERTIES:
            by_param.setdefault(PROPERTIES[prop][1], []).append(prop)
    for name, props in by_param.items():
        if len(props) > 1:
            raise ValueError(f"the {' and '.join(props)} targets both calibrate {name}: give one of them (their ratio "
                             "is a property of the material, not a second target)")  # fmt: skip
    u = targets.get("ucs")
    if u is None and "cohesion" in targets:
        u = implied_ucs(targets["cohesion"], targets["friction_angle"])
    for key, what in (("tensile", "tensile"), ("brazilian", "Brazilian")):
        t = targets.get(key)
        if u is not None and t is not None and not u > t:
            raise ValueError(f"the UCS target ({u / 1e6:.4g} MPa) must exceed the {what} target ({t / 1e6:.4g} MPa): "
                             "rock is stronger in compression (UCS / sigma_t is about 5-20)")  # fmt: skip


def check_envelope_targets(targets):
    """The friction-angle and cohesion rules of :func:`check_targets`."""
    phi, c, u = targets.get("friction_angle"), targets.get("cohesion"), targets.get("ucs")
    if phi is not None and not (isinstance(phi, (int, float)) and 0.0 < phi < 90.0):
        raise ValueError(f"the friction-angle target {phi!r} deg is outside (0, 90) deg")
    if c is not None and phi is None:
        raise ValueError("a cohesion target needs a friction-angle target (--friction-angle): the cohesion of an "
                         "envelope depends on its slope (give --ucs for the strength alone)")  # fmt: skip
    if c is not None and u is not None:
        raise ValueError(f"the UCS, friction-angle and cohesion targets contradict: the UCS follows from c and phi as "
                         f"2 c cos(phi) / (1 - sin(phi)) = {implied_ucs(c, phi) / 1e6:.4g} MPa; give two of the three")


class BudgetSpent(Exception):
    pass


class InvalidProperty(ValueError):
    """A simulation gave a property that is not valid (the test did not reach the state that defines it)."""


class Evaluations:
    """Runs simulations through ``evaluate(test, params) -> properties`` and caches them.

    ``records`` lists every simulation in order: {"iteration", "test", "params", "properties"}.
    """

    def __init__(self, evaluate, max_sims, base_params):
        self.evaluate = evaluate
        self.max_sims = max_sims
        self.base = dict(base_params)
        self.cache = {}
        self.records = []

    def _key(self, test, params):
        return (test,) + tuple(sorted((k, v if isinstance(v, str) else float(f"{v:.12g}")) for k, v in params.items()))

    def run(self, test, params):
        p = {**self.base, **params}
        key = self._key(test, p)
        if key not in self.cache:
            if len(self.records) >= self.max_sims:
                raise BudgetSpent()
            props = self.evaluate(test, p)
            self.cache[key] = props
            self.records.append({"iteration": len(self.records) + 1, "test": test, "params": p, "properties": props})
        return self.cache[key]

    @property
    def count(self):
        return len(self.records)


def _value(props, prop):
    """The simulated value of target ``prop``; InvalidProperty if it is missing or not valid."""
    key = RESULT_KEY[prop]
    v = props.get(key)
    if v is None or not math.isfinite(v):
        raise InvalidProperty(f"the simulation gave no {prop} ({key} = {v})")
    if props.get("valid", {}).get(key) is False:
        why = props.get("not_valid_because", {}).get(key, "")
        raise InvalidProperty(f"the simulation's {key} is not valid: {why}")
    return float(v)


def _merged(a, b):
    """Properties of two tests of one parameter set (their validity dicts merged, not replaced)."""
    out = {**a, **b}
    for k in ("valid", "not_valid_because"):
        out[k] = {**a.get(k, {}), **b.get(k, {})}
    return out


class Calibration:
    """Calibrate ``params`` (fj_* in SI) so the simulated properties meet ``targets`` within ``tol``.

    ``evaluate(test, params) -> dict`` runs one simulation ("ucs" gives ucs_pa,
    young_pa, poisson; "tension" gives tensile_pa).
    """

    def __init__(self, evaluate, targets, params, tol=0.01, max_sims=30, progress=None):
        if not targets:
            raise ValueError("calibration: give at least one target (--ucs, --young, --tensile, --brazilian, "
                             "--poisson, --friction-angle)")  # fmt: skip
        for k, v in targets.items():
            if k not in PROPERTIES:
                raise ValueError(f"calibration: unknown target {k!r}; known: {sorted(PROPERTIES)}")
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"calibration: target {k} = {v!r} must be a positive number")
        check_targets(targets)
        check_budget(tol, max_sims)
        self.targets = dict(targets)
        self.tol = tol
        self.params = dict(params)
        for prop in self.targets:
            name = PROPERTIES[prop][1]
            if name not in self.params:
                raise ValueError(f"calibration: no starting value for {name}")
        self.ev = Evaluations(evaluate, max_sims, self.params)
        self.progress = progress
        self.stop_message = ""  # why the search stopped early (an invalid simulated property)

    # ----------------------------------------------------------- helpers
    def starting_values(self):
        """The thesis's start: fj_emod = E, fj_ten = sigma_t (or the Brazilian strength), fj_coh = UCS / 2.5
        (with a cohesion target: the UCS of the target envelope, 2 c cos phi / (1 - sin phi)); fj_kratio and
        fj_fric as given (neither has a proportional guess)."""
        t = self.targets
        if "young" in t:
            self.params["fj_emod"] = t["young"]
        for key in ("tensile", "brazilian"):
            if key in t:
                self.params["fj_ten"] = t[key]
        if "ucs" in t:
            self.params["fj_coh"] = t["ucs"] / 2.5
        if "cohesion" in t:
            self.params["fj_coh"] = implied_ucs(t["cohesion"], t["friction_angle"]) / 2.5
        return dict(self.params)

    def _props_at(self, params):
        """Every targeted property at ``params`` (runs the tests needed)."""
        out = {}
        for test in sorted({PROPERTIES[p][0] for p in self.targets}):
            props = self.ev.run(test, params)
            for prop in self.targets:
                if PROPERTIES[prop][0] == test:
                    out[prop] = _value(props, prop)
        return out

    def errors(self, values):
        return {k: (values[k] - self.targets[k]) / self.targets[k] for k in self.targets}

    def _ok(self, values):
        return all(abs(e) <= self.tol for e in self.errors(values).values())

    def _report(self, mode, values):
        if self.progress:
            self.progress(mode, self.ev.count, dict(self.params), values, self.errors(values))

    # ------------------------------------------------------- sequential
    def _search(self, prop, max_iter=8):
        """1-D root search of PROPERTIES[prop][1] so that prop hits its target (others fixed)."""
        test, name, expo = PROPERTIES[prop]
        lo, hi = PARAM_BOUNDS[name]
        target = self.targets[prop]
        xs, ys = [], []
        x = self.params[name]
        for _ in range(max_iter):
            y = _value(self.ev.run(test, {**self.params, name: x}), prop)
            xs.append(x)
            ys.append(y)
            self.params[name] = x
            if abs(y - target) <= self.tol * target:
                return True
            if len(xs) >= 2 and ys[-1] != ys[-2]:
                # secant on (parameter, property); in log space for the proportional ones
                f = np.log if expo else (lambda v: v)
                finv = np.exp if expo else (lambda v: v)
                x0, x1 = f(xs[-2]), f(xs[-1])
                y0, y1 = f(ys[-2]), f(ys[-1])
                slope = (y1 - y0) / (x1 - x0) if x1 != x0 else 0.0
                x = finv(x1 + (f(target) - y1) / slope) if slope != 0 else xs[-1] * 1.1
            elif expo:
                x = x * (target / y) ** (1.0 / expo)  # near-proportional first guess
            else:
                # nu falls as kratio falls (nu ~ (1 - 1/k) / (3 + 1/k) for a lattice): local slope guess
                x = x * (1.0 + 2.0 * (target - y) / max(y, 1e-3))
            if prop == "friction_angle":
                x = min(max(x, xs[-1] / FRICTION_MAX_FACTOR), xs[-1] * FRICTION_MAX_FACTOR)
            if not (lo <= x <= hi):
                x = min(max(x, lo), hi)
                if x == xs[-1]:
                    return False  # stuck on a bound: target out of reach
        return False

    def run_sequential(self):
        """The thesis's procedure; returns the result dict (see :meth:`result`)."""
        self.starting_values()
        values = None
        try:
            while True:
                before = self.ev.count
                for prop in ORDER:
                    if prop in self.targets:
                        self._search(prop)
                values = self._props_at(self.params)
                self._report("sequential", values)
                if self._ok(values) or self.ev.count == before:
                    break  # converged, or a round without a new simulation: stuck (e.g. on a bound)
        except BudgetSpent:
            pass
        except InvalidProperty as exc:
            self.stop_message = str(exc)
        return self.result("sequential")

    # ------------------------------------------------------------ joint
    def run_joint(self, jacobian=None, start=None):
        """Broyden iterations in log space; ``jacobian``: optional {(prop, param): d log prop / d log param};
        ``start``: optional {param: value} to begin from (a study's first guess, rockdem.studies.prior) instead of
        the thesis's start."""
        if start:
            self.params.update(start)
        else:
            self.starting_values()
        props = [p for p in ORDER if p in self.targets]
        names = [PROPERTIES[p][1] for p in props]
        J = np.eye(len(props))
        for i, p in enumerate(props):
            for j, n in enumerate(names):
                if jacobian and (p, n) in jacobian:
                    J[i, j] = jacobian[(p, n)]
            if p == "poisson" and not (jacobian and (p, names[i]) in jacobian):
                J[i, i] = 0.5  # nu grows slower than kratio
            if p == "friction_angle" and not (jacobian and (p, names[i]) in jacobian):
                J[i, i] = PROPERTIES[p][2]  # phi ~ fj_fric^0.3
        logt = np.log([self.targets[p] for p in props])
        x = np.log([self.params[n] for n in names])
        prev = None
        backoffs = 0
        try:
            for _ in range(50):
                before = self.ev.count
                self.params.update({n: float(np.exp(v)) for n, v in zip(names, x)})
                try:
                    values = self._props_at(self.params)
                except InvalidProperty:
                    if prev is None or backoffs >= MAX_BACKOFFS:
                        raise
                    # the step led where a test does not reach its defining state (e.g. a disk that crushes):
                    # half of it, in log space, from the last valid parameters
                    backoffs += 1
                    x = prev[0] + 0.5 * (x - prev[0])
                    continue
                backoffs = 0
                self._report("joint", values)
                if self._ok(values) or (prev is not None and self.ev.count == before):
                    break  # converged, or the step led back to evaluated parameters: stuck
                y = np.log([values[p] for p in props])
                if prev is not None:
                    dx, dy = x - prev[0], y - prev[1]
                    if dx @ dx > 0:
                        J += np.outer(dy - J @ dx, dx) / (dx @ dx)  # Broyden's good update
                prev = (x.copy(), y.copy())
                step = np.linalg.lstsq(J, logt - y, rcond=None)[0]
                x = x + np.clip(step, -1.0, 1.0)
                lo = np.log([PARAM_BOUNDS[n][0] for n in names])
                hi = np.log([PARAM_BOUNDS[n][1] for n in names])
                x = np.clip(x, lo, hi)
        except BudgetSpent:
            pass
        except InvalidProperty as exc:
            self.stop_message = str(exc)
        return self.result("joint")

    # ----------------------------------------------------------- result
    def _valid_sets(self):
        """(params, values) of every evaluated parameter set whose targeted properties are all valid."""
        by_params = {}
        for r in self.ev.records:
            key = tuple(sorted(r["params"].items()))
            by_params[key] = _merged(by_params.get(key, {}), r["properties"])
        for key, props in by_params.items():
            try:
                yield dict(key), {p: _value(props, p) for p in self.targets}
            except (InvalidProperty, TypeError):
                continue

    def best(self):
        """(params, values) of the evaluated parameter set with the smallest max |error|."""
        best, best_err = None, math.inf
        for params, values in self._valid_sets():
            err = max(abs(e) for e in self.errors(values).values())
            if err < best_err:
                best, best_err = (params, values), err
        return best

    def _crush_hint(self):
        """'' or, when Brazilian tests crushed (did not split from the centre) in a calibration with UCS and
        Brazilian targets, what the targets' sigma_B / UCS asks, what the valid splits reached and what moves it."""
        if not {"brazilian", "ucs"} <= set(self.targets):
            return ""
        crushed = sum(r["test"] == "brazilian" and r["properties"].get("valid", {}).get("split_from_centre") is False
                      for r in self.ev.records)  # fmt: skip
        if not crushed:
            return ""
        want = self.targets["brazilian"] / self.targets["ucs"]
        reached = [v["brazilian"] / v["ucs"] for _, v in self._valid_sets()]
        got = f"the valid splits reached at most {max(reached):.3f}" if reached else "no valid split"
        fa = self.ev.base.get("fj_fa")
        at = f" at fj_fa {fa:g} deg" if isinstance(fa, (int, float)) else ""
        return (f"; {crushed} Brazilian test(s) crushed (did not split from the centre): the targets ask sigma_B / UCS "
                f"{want:.3f}, {got}{at}; a lower fj_fa (--set fj_fa=...) raises the ratio a splitting disk reaches "
                "(docs/studies.md section 2, 'What fj_fa does to a disk')")  # fmt: skip

    def result(self, mode):
        best = self.best()
        if best is None:
            return {"converged": False, "mode": mode, "simulations": self.ev.count, "parameters": self.params,
                    "properties": {}, "errors": {},
                    "message": (self.stop_message or "no simulation gave all targeted properties")
                    + self._crush_hint()}  # fmt: skip
        params, values = best
        errs = self.errors(values)
        ok = all(abs(e) <= self.tol for e in errs.values())
        msg = "converged" if ok else (self.stop_message + "; best result so far reported" if self.stop_message else
            f"not converged within {self.ev.max_sims} simulations (or a target is out of reach within the "
            f"parameter bounds); best result so far reported"
        )  # fmt: skip
        if not ok:
            msg += self._crush_hint()
        return {"converged": ok, "mode": mode, "simulations": self.ev.count, "parameters": params,
                "properties": values, "errors": errs, "message": msg, "spread": self.spread(params)}  # fmt: skip

    def spread(self, params):
        """{target: {"values": per packing, "mean", "std" (n - 1), "relative_std"}} at ``params``, from the
        simulations' ``per_seed`` properties (a calibration over several packings); {} otherwise."""
        out = {}
        for r in self.ev.records:
            if r["params"] != params or "per_seed" not in r["properties"]:
                continue
            for prop in self.targets:
                if PROPERTIES[prop][0] != r["test"]:
                    continue
                key = RESULT_KEY[prop]
                vals = {seed: p.get(key) for seed, p in r["properties"]["per_seed"].items()}
                arr = np.array([v for v in vals.values() if v is not None and math.isfinite(v)], float)
                std = float(np.std(arr, ddof=1)) if arr.size > 1 else math.nan
                mean = float(arr.mean()) if arr.size else math.nan
                out[prop] = {"values": vals, "mean": mean, "std": std,
                             "relative_std": std / mean if arr.size > 1 and mean else math.nan}  # fmt: skip
        return out
