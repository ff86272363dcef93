"""A finished parametric study as a response surface for calibration (docs/studies.md section 2, "From a study").

``rockdem calibrate --prior STUDY_DIR``. The study's ``summary.csv`` (one row per material: the mean over its
packing seeds of every valid property, rockdem.studies.table) gives, at every grid point, the dimensionless
ratios (Pa / Pa)::

    r_young     = E / fj_emod          E: the tangent Young's modulus of the compression test
    r_ucs       = UCS / fj_coh
    r_tensile   = sigma_t / fj_ten     direct tension
    r_brazilian = sigma_B / fj_ten     the Brazilian splitting strength 2 F / (pi D t)
    nu                                 Poisson's ratio before the first crack (not a ratio; it moves with fj_kratio)

Coordinates: x_j = ln p_j for every flat-joint parameter p_j the study varied (a linear coordinate for an axis
with a value <= 0). The surface interpolates ln r (and nu itself) **multilinearly** between the grid nodes, and
**clamps** each coordinate to the grid's range outside it: the ratio keeps its edge value, so outside the grid a
property is extrapolated proportionally to its own parameter (E = r_young fj_emod; the ratio barely depends on
fj_emod, so its edge value is the natural guess), nu keeps its edge value. A grid node whose value is missing
(a failed or not valid test on every seed) takes the value of the nearest node that has one (in index steps,
the first in grid order on a tie); the record counts them.

Prediction at parameters p (SI): P(p) = r(x) * p_scale (scale = fj_emod, fj_coh, fj_ten), nu(p) = nu(x).

Jacobian: J[P, p_j] = d ln P / d ln p_j = [p_j is P's scale] + d ln r / d x_j, and d ln nu / d ln p_j =
(d nu / d x_j) / nu, the derivatives by central differences of the interpolant (step 1e-4 in x: the slope of
the piecewise multilinear surface, the mean of both sides on a node; zero along a clamped coordinate).

First guess: Newton's method in log space on ln P(p) = ln target for the calibrated parameters (the others held
at the calibration's values, ``--set`` ones included, even where the study varied them), from the thesis's
start, steps limited to a factor e and to the calibration's parameter bounds; it stops when every predicted
property is within 1e-9 of its target (relative), or after 100 steps (a target the surface cannot reach: the
record gives the predicted values and their errors).
"""

import csv
import json
import math
from pathlib import Path

import numpy as np

from .calibrate import PARAM_BOUNDS, PROPERTIES, RESULT_KEY

# target -> (the study table's column of the property, mean over seeds; the parameter it is divided by)
SCALE = {"young": "fj_emod", "ucs": "fj_coh", "tensile": "fj_ten", "brazilian": "fj_ten", "poisson": None}
# the study test that measures each target, and how a study gets it
STUDY_TEST = {"young": "ucs", "ucs": "ucs", "poisson": "ucs", "tensile": "tension", "brazilian": "brazilian"}
STEP = 1e-4  # central-difference step in x = ln p


def _cell(text):
    """A CSV cell: None (empty), bool, float or the text."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return float(text)
    except ValueError:
        return text


def _read(path):
    with open(path, newline="") as f:
        return [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(f)]


def _study_rows(study):
    """The per-material rows: summary.csv, or summary rows built from results.csv."""
    from .table import grid_column, summary_rows

    d = study.dir
    if (d / "summary.csv").is_file():
        return _read(d / "summary.csv")
    if (d / "results.csv").is_file():
        g = study.design.grid
        return summary_rows(_read(d / "results.csv"), [grid_column(g, k) for k in (*g.axes, *g.fixed)])
    raise ValueError(f"--prior: {str(d)!r} has no summary.csv or results.csv: the study has not finished (run its "
                     "command again with the same -o to finish it)")  # fmt: skip


def _held_values(study):
    """{fj name: value} the study held fixed: its grid's [fixed], else its specimen's material."""
    from ..io.specimen_file import load_specimen
    from .grid import kind_of

    out = {}
    files = [study.dir / "specimen.h5", *sorted((study.dir / "specimens").glob("*.h5"))]
    spec = next((f for f in files if f.is_file()), None)
    if spec is not None:
        out.update({k: float(v.mean()) for k, v in load_specimen(spec).fj_params.items()})
    out.update({k: float(v) for k, v in study.design.grid.fixed.items() if kind_of(k) == "material"})
    return out


class ResponseSurface:
    """The response surface of one study (module docstring).

    Attributes: ``study`` (path), ``axes`` {fj name: grid values, SI}, ``held`` {fj name: value the study held},
    ``values`` {target: array over the grid, ln r (nu for poisson)}, ``filled`` {target: nodes filled}.
    """

    def __init__(self, study_dir, targets):
        from .grid import kind_of
        from .study import load_study

        d = Path(study_dir)
        if not d.is_dir():
            raise ValueError(f"--prior: {str(study_dir)!r} does not exist or is not a directory")
        try:
            study = load_study(d)
        except (ValueError, KeyError, TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"--prior: {str(study_dir)!r} is not a readable study directory ({exc})") from None
        self.study = str(d.resolve())
        grid = study.design.grid
        other = [k for k, v in grid.axes.items() if kind_of(k) != "material" and len(v) > 1]
        if other:
            raise ValueError(f"--prior: the study varies {', '.join(other)} (not flat-joint parameters), which the "
                             "calibration holds fixed: use a study that varies fj_* only")  # fmt: skip
        self.axes = {k: [float(x) for x in v] for k, v in grid.axes.items() if kind_of(k) == "material"}
        if not self.axes:
            raise ValueError(f"--prior: the study in {str(study_dir)!r} varies no flat-joint parameter")
        self.log = {k: all(x > 0 for x in v) for k, v in self.axes.items()}
        self.held = {k: v for k, v in _held_values(study).items() if k not in self.axes}
        rows = _study_rows(study)
        shape = tuple(len(v) for v in grid.axes.values())
        names = list(grid.axes)
        points = grid.points()
        index = {f"m{i:03d}": i for i in range(len(points))}
        self.values, self.filled = {}, {}
        for prop in targets:
            test = STUDY_TEST[prop]
            col = f"{RESULT_KEY[prop]}_mean"
            if test not in study.design.tests:
                how = {"brazilian": "rockdem study parametric --preset P --tests ucs,brazilian (the study makes the "
                                    "disks)", "tension": "rockdem study parametric --tests ucs,tension",
                       "ucs": "rockdem study parametric --tests ucs,..."}[test]  # fmt: skip
                raise ValueError(f"--prior: the study ran no {test} tests (its tests: {', '.join(study.design.tests)}), "
                                 f"so it gives no {prop} for the --{prop} target; make one with `{how}`")  # fmt: skip
            scale = SCALE[prop]
            if scale is not None and scale not in self.axes and scale not in self.held:
                raise ValueError(f"--prior: the study's {scale} is unknown (not in its grid or its specimen)")
            flat = np.full(len(points), np.nan)
            for row in rows:
                i, v = index.get(row.get("material")), row.get(col)
                if i is None or not isinstance(v, float) or not math.isfinite(v):
                    continue
                if scale is None:
                    flat[i] = v
                elif v > 0:
                    s = points[i][scale] if scale in self.axes else self.held[scale]
                    flat[i] = math.log(v / s)
            if not np.isfinite(flat).any():
                raise ValueError(f"--prior: the study's table has no usable {RESULT_KEY[prop]} (no valid {test} test "
                                 f"at any grid point) for the --{prop} target")  # fmt: skip
            arr, self.filled[prop] = _fill(flat.reshape(shape))
            # keep only the flat-joint axes (the others have one value)
            keep = tuple(slice(None) if n in self.axes else 0 for n in names)
            self.values[prop] = arr[keep]

    # ------------------------------------------------------------ surface
    def _coords(self, params):
        """x per axis, clamped to the grid: (x, clamped flags)."""
        xs, clamped = [], []
        for k, grid in self.axes.items():
            v = float(params[k])
            x = math.log(v) if self.log[k] else v
            g = [math.log(a) if self.log[k] else a for a in grid]
            xs.append(x)
            clamped.append(not (min(g) <= x <= max(g)))
        return xs, clamped

    def _interp(self, prop, xs):
        """Multilinear interpolation of ``values[prop]`` at coordinates ``xs`` (clamped to the grid)."""
        weights = []
        for (k, grid), x in zip(self.axes.items(), xs):
            g = np.array([math.log(a) if self.log[k] else a for a in grid])
            order = np.argsort(g)
            gs = g[order]
            if len(gs) == 1 or x <= gs[0]:
                weights.append([(order[0], 1.0)])
            elif x >= gs[-1]:
                weights.append([(order[-1], 1.0)])
            else:
                i = int(np.searchsorted(gs, x)) - 1
                t = (x - gs[i]) / (gs[i + 1] - gs[i])
                weights.append([(order[i], 1.0 - t), (order[i + 1], t)])
        arr = self.values[prop]
        total = 0.0
        for combo in np.ndindex(*[len(w) for w in weights]):
            w, idx = 1.0, []
            for axis, c in enumerate(combo):
                j, wj = weights[axis][c]
                w *= wj
                idx.append(j)
            total += w * arr[tuple(idx)]
        return float(total)

    def predict(self, params):
        """{target: predicted property (SI; nu dimensionless)} at ``params`` {fj name: SI value}."""
        xs, _ = self._coords(params)
        out = {}
        for prop in self.values:
            v = self._interp(prop, xs)
            scale = SCALE[prop]
            out[prop] = v if scale is None else math.exp(v) * float(params[scale])
        return out

    def jacobian(self, params, names):
        """{(target, name): d ln P / d ln p_name} at ``params`` for the calibrated ``names`` (module docstring)."""
        xs, _ = self._coords(params)
        axes = list(self.axes)
        out = {}
        for prop in self.values:
            base = self._interp(prop, xs)
            for n in names:
                d = 0.0
                if n in self.axes:
                    j = axes.index(n)
                    up, dn = list(xs), list(xs)
                    up[j] += STEP
                    dn[j] -= STEP
                    d = (self._interp(prop, up) - self._interp(prop, dn)) / (2 * STEP)
                    if not self.log[n]:
                        d *= float(params[n])  # d/d ln p = p d/dp
                if SCALE[prop] is None:
                    d = d / base if base > 0 else 0.0
                elif SCALE[prop] == n:
                    d += 1.0
                out[(prop, n)] = d
        return out

    def first_guess(self, targets, params, max_iter=100):
        """(parameters, predicted properties): Newton in log space (module docstring) from ``params``."""
        props = [p for p in targets if p in self.values]
        names = [PROPERTIES[p][1] for p in props]
        p = dict(params)
        logt = np.log([targets[q] for q in props])
        lo = np.log([PARAM_BOUNDS[n][0] for n in names])
        hi = np.log([PARAM_BOUNDS[n][1] for n in names])
        x = np.log([p[n] for n in names])
        for _ in range(max_iter):
            p.update({n: float(math.exp(v)) for n, v in zip(names, x)})
            pred = self.predict(p)
            y = np.log([max(pred[q], 1e-300) for q in props])
            if np.max(np.abs(y - logt)) < 1e-9:
                break
            jac = self.jacobian(p, names)
            J = np.array([[jac[(q, n)] for n in names] for q in props])
            step = np.linalg.lstsq(J, logt - y, rcond=None)[0]
            x_new = np.clip(x + np.clip(step, -1.0, 1.0), lo, hi)
            if np.allclose(x_new, x, rtol=0, atol=1e-14):
                break  # no step left: a target out of the surface's reach
            x = x_new
        return {n: p[n] for n in names}, self.predict(p)

    def record(self, targets, params, guess, predicted, jacobian):
        """What calibration.json keeps of the prior."""
        xs, clamped = self._coords({**params, **guess})
        return {"study": self.study, "axes": self.axes, "study_held": self.held,
                "first_guess": guess, "predicted": predicted,
                "predicted_errors": {k: (predicted[k] - targets[k]) / targets[k] for k in predicted},
                "jacobian": {p: {n: v for (q, n), v in jacobian.items() if q == p} for p in predicted},
                "outside_grid": [k for k, c in zip(self.axes, clamped) if c],
                "filled_nodes": self.filled}  # fmt: skip


def _fill(arr):
    """``arr`` with every NaN node replaced by the nearest finite node (index distance, first in C order on a tie);
    (array, count filled)."""
    out = arr.copy()
    bad = np.argwhere(~np.isfinite(arr))
    good = np.argwhere(np.isfinite(arr))
    for b in bad:
        j = int(np.argmin(np.abs(good - b).sum(axis=1)))
        out[tuple(b)] = arr[tuple(good[j])]
    return out, int(len(bad))
