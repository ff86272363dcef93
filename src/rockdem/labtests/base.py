"""The lab-test driver shared by compression and tension.

A test drives a :class:`~rockdem.engine.System` in chunks of ``sample_every``
steps. After each chunk, in this order:

1. sample: every series value (stresses, strains, cracks, energies, rates);
2. a new peak of the test's stress keeps a snapshot of that state;
3. an extra snapshot every ``snapshot_every`` steps (if asked);
4. the stop rules: post-peak fall to ``stop_fraction`` x peak (only once the
   specimen has cracked: an intact bonded specimen cannot soften), the
   maximum strain, the maximum steps;
5. a checkpoint every ``checkpoint_every`` steps (through the ``checkpoint``
   callback: the job writes the run file);
6. progress report.

Before each chunk the last sample's stress and strain go to
:meth:`System.set_context`, so crack records carry the test's state (at most
one chunk old). Everything the driver keeps is in :meth:`checkpoint_state`, so
a test restored from it continues bit-identically.
"""

import math
import time

import numpy as np

from ..analysis.damage import crack_counts, crack_stages, rosette
from ..analysis.fragments import bonded_balls, fragments
from ..analysis.macro import macro_properties
from ..engine import SimulationBlowup, System
from ..kernels.measure import ball_stress_sums
from ..measure.energy import strain_energy
from ..measure.strain import CircleStrain, SideStrain, side_balls
from ..measure.stress import circle_stress_slots, principal_stresses
from ..state import SIM_DT

# columns that hold integers
INT_COLUMNS = ("step", "cracks_tension", "cracks_shear", "cracks_total", "fragments", "bonds_intact")


def _snapshot_raw(sim, label, sample):
    b, fj, lin, wc, w = sim.balls, sim.fj, sim.lin, sim.wc, sim.walls
    return {
        "label": label,
        "step": int(sim.step),
        "time": float(sim.time),
        "sample": int(sample),
        "positions": b.pos.copy(),
        "velocity": b.vel.copy(),
        "theta": b.theta.copy(),
        "omega": b.omega.copy(),
        "bonded": fj.bonded.copy(),
        "active": fj.active.copy(),
        "fj_out": fj.out.copy(),
        "lin_a": lin.a.copy() if lin is not None else np.zeros(0, np.int64),
        "lin_b": lin.b.copy() if lin is not None else np.zeros(0, np.int64),
        "lin_out": lin.out.copy() if lin is not None else np.zeros((0, 4)),
        "wc_ball": wc.ball.copy() if wc is not None else np.zeros(0, np.int64),
        "wc_out": wc.out.copy() if wc is not None else np.zeros((0, 3)),
        "walls_p0": w.p0.copy(),
        "walls_p1": w.p1.copy(),
    }


class LabTest:
    """Base class; subclasses set ``test`` and implement ``_setup`` and ``_measure``.

    Args:
        specimen: a :class:`~rockdem.specimen.Specimen` (left unchanged).
        params: full test parameters (rockdem.labtests.params.full_test_params).
        material: flat-joint overrides {fj_*: SI value} for this run.
        specimen_info: provenance stored with the run (path, hash, seed, ...).
    """

    test = None
    columns = ()

    def __init__(self, specimen, params, material=None, specimen_info=None):
        self.params = dict(params)
        self.material = dict(material or {})
        self.specimen_info = dict(specimen_info or {})
        spec = specimen.with_params(**self.material) if self.material else specimen
        self.sim = spec.to_system()
        self.radius = self.sim.balls.radius.copy()
        pos = self.sim.balls.pos
        r = self.sim.balls.radius
        xmin, ymin = float((pos[:, 0] - r).min()), float((pos[:, 1] - r).min())
        xmax, ymax = float((pos[:, 0] + r).max()), float((pos[:, 1] + r).max())
        width = float(specimen.width) if specimen.width and specimen.width > 0 else xmax - xmin
        g = {
            "bounds": np.array([xmin, ymin, xmax, ymax]),
            "width": width,
            "height": ymax - ymin,
            "center": np.array([0.5 * (xmin + xmax), 0.5 * (ymin + ymax)]),
            "pos0": pos.copy(),
        }
        g["circle_radius"] = 0.5 * self.params["circle_fraction"] * width
        self.geom = g
        self._setup()
        a, b, nb = self.sim.fj.a, self.sim.fj.b, self.sim.fj.bonded.sum(axis=1)
        g["eligible"] = bonded_balls(self.sim.n, a, b, nb)
        circle = CircleStrain(g["pos0"], g["center"], g["circle_radius"])
        g["circle_ids"] = circle.ids
        left, right = side_balls(g["pos0"], r, exclude=g.get("fixed_ids"))
        g["left_ids"], g["right_ids"] = left, right
        self._init_measures()
        self.series = {k: [] for k in self.columns}
        self.state = {
            "peak": -math.inf,
            "peak_sample": -1,
            "n_samples": 0,
            "stopped": False,
            "stop_reason": "",
            "seconds": 0.0,
            "next_checkpoint": self.params["checkpoint_every"] or 0,
            "next_snapshot": self.params["snapshot_every"] or 0,
            "crack_seen": 0,
            "cracks_by_mode": [0, 0],
            "fragments": 1,
            "fragments_at_cracks": -1,
            "warnings": [],
            "started": False,
        }
        self.snapshots = {}
        self.result = None

    # ------------------------------------------------------------ subclass hooks
    def _setup(self):
        raise NotImplementedError

    def _measure(self, row):
        raise NotImplementedError

    def _summary(self):
        raise NotImplementedError

    # ------------------------------------------------------------ measurement
    def _init_measures(self):
        g = self.geom
        self._circle = CircleStrain(g["pos0"], g["center"], g["circle_radius"], ids=g["circle_ids"])
        self._side = SideStrain(g["pos0"], g["left_ids"], g["right_ids"])

    def _common(self, row):
        sim = self.sim
        b = sim.balls
        g = self.geom
        cs = circle_stress_slots(sim, g["center"], g["circle_radius"])
        ce = self._circle.strain(b.pos)
        cr = self._circle.rate(b.pos, b.vel)
        row["step"] = sim.step
        row["time"] = sim.time
        row["dt"] = float(sim.sim[SIM_DT])
        row["circle_stress"] = cs
        row["circle_strain"] = ce
        row["circle_strain_rate"] = cr
        row["side_strain_xx"] = self._side.strain(b.pos)
        # crack counts: only the records added since the last sample are read
        n = sim.n_cracks
        seen = self.state["crack_seen"]
        if n > seen:
            modes = sim.cracks_since(seen)["mode"]
            self.state["cracks_by_mode"][0] += int(np.count_nonzero(modes == 1))
            self.state["cracks_by_mode"][1] += int(np.count_nonzero(modes == 2))
            self.state["crack_seen"] = n
        row["cracks_tension"], row["cracks_shear"] = self.state["cracks_by_mode"]
        row["cracks_total"] = n
        if n != self.state["fragments_at_cracks"]:
            fr = fragments(sim.n, sim.fj.a, sim.fj.b, sim.fj.bonded.sum(axis=1), g["eligible"])
            self.state["fragments"] = fr.count
            self.state["fragments_at_cracks"] = n
        row["fragments"] = self.state["fragments"]
        row["bonds_intact"] = int(sim.fj.bonded.sum())
        ke = sim.kinetic_energy()
        se = strain_energy(sim)
        row["kinetic_energy"] = ke
        row["strain_energy"] = se
        row["energy_ratio"] = ke / se if se > 0 else math.nan

    def sample(self):
        row = {}
        self._common(row)
        self._measure(row)
        return row

    def _append(self, row):
        for k in self.columns:
            v = row[k]
            self.series[k].append(v if isinstance(v, np.ndarray) else (int(v) if k in INT_COLUMNS else float(v)))
        self.state["n_samples"] += 1

    def last(self, name):
        return self.series[name][-1]

    def series_arrays(self):
        """{name: numpy array} of the samples so far (2x2 tensors as (n, 2, 2))."""
        out = {}
        for k, v in self.series.items():
            if k in INT_COLUMNS:
                out[k] = np.asarray(v, np.int64)
            elif v and isinstance(v[0], np.ndarray):
                out[k] = np.stack(v)
            else:
                out[k] = np.asarray(v, np.float64).reshape((-1,) + ((2, 2) if k in ("circle_stress", "circle_strain",
                                                                                  "circle_strain_rate") else ()))  # fmt: skip
        return out

    # ------------------------------------------------------------ the loop
    def begin(self):
        if self.state["started"]:
            return
        _ = self.sim.dt  # build the neighbour lists and the time step now (the first run would do the same)
        self.snapshots["start"] = _snapshot_raw(self.sim, "start", 0)
        self._append(self.sample())
        self.state["started"] = True
        rate = self.last("step_strain_rate")
        lim = self.params["quasi_static_limit"]
        if rate > lim:
            self._warn(f"step strain rate {rate:.3g} is above the quasi-static limit {lim:.3g} "
                       f"(lower the speed below {self.params['speed'] * lim / rate:.3g} m/s)")  # fmt: skip

    def _warn(self, message):
        if message.startswith("step strain rate"):
            self.state["rate_warned"] = True  # once per test
        if message not in self.state["warnings"]:
            self.state["warnings"].append(message)
            if self.on_warning is not None:
                self.on_warning(message)

    on_warning = None

    def run(self, checkpoint=None, progress=None):
        """Run until a stop rule fires; ``checkpoint()`` is called at each checkpoint."""
        p, st, sim = self.params, self.state, self.sim
        self.begin()
        t_session = time.perf_counter()
        seconds0 = st["seconds"]
        every = p["sample_every"]
        lim = p["quasi_static_limit"]
        while not st["stopped"]:
            n = every
            if p["max_steps"]:
                n = min(n, p["max_steps"] - sim.step)
            sim.set_context(self.last("stress_axial"), self.last("strain_axial"))
            sim.run(n)
            row = self.sample()
            self._append(row)
            i = st["n_samples"] - 1
            s = row["stress_axial"]
            if not math.isfinite(s):
                raise SimulationBlowup(f"{self.test}: the measured stress is not finite at step {sim.step}")
            if s > st["peak"]:
                st["peak"], st["peak_sample"] = float(s), i
                st["peak_seconds"] = seconds0 + (time.perf_counter() - t_session)
                self.snapshots["peak"] = _snapshot_raw(sim, "peak", i)
            if p["snapshot_every"] and sim.step >= st["next_snapshot"]:
                self.snapshots[f"step_{sim.step:09d}"] = _snapshot_raw(sim, f"step_{sim.step:09d}", i)
                st["next_snapshot"] = sim.step + p["snapshot_every"]
            if row["step_strain_rate"] > lim and not st.get("rate_warned"):
                self._warn(f"step strain rate {row['step_strain_rate']:.3g} is above the quasi-static limit "
                           f"{lim:.3g}")  # fmt: skip
            if row["cracks_total"] > 0 and st["peak"] > 0 and i > st["peak_sample"] \
                    and s <= p["stop_fraction"] * st["peak"]:  # fmt: skip
                st["stopped"], st["stop_reason"] = True, "post-peak"
            elif row["strain_axial"] >= p["max_strain"]:
                st["stopped"], st["stop_reason"] = True, "max-strain"
            elif p["max_steps"] and sim.step >= p["max_steps"]:
                st["stopped"], st["stop_reason"] = True, "max-steps"
            st["seconds"] = seconds0 + (time.perf_counter() - t_session)
            if st["stopped"]:
                self.snapshots["end"] = _snapshot_raw(sim, "end", i)
                self.finish()
            if checkpoint is not None and p["checkpoint_every"] and sim.step >= st["next_checkpoint"] \
                    and not st["stopped"]:  # fmt: skip
                st["next_checkpoint"] = sim.step + p["checkpoint_every"]
                checkpoint()
            if progress is not None:
                progress(self.progress_info())
        if self.result is None:
            self.finish()
        return self.result

    def progress_info(self):
        st = self.state
        return {
            "test": self.test,
            "step": self.sim.step,
            "strain": self.last("strain_axial"),
            "stress": self.last("stress_axial"),
            "peak": st["peak"],
            "peak_seconds": st.get("peak_seconds", 0.0),
            "cracks": self.last("cracks_total"),
            "seconds": st["seconds"],
            "max_strain": self.params["max_strain"],
            "stop_fraction": self.params["stop_fraction"],
            "post_peak": st["peak_sample"] >= 0
            and st["n_samples"] - 1 > st["peak_sample"]
            and self.last("cracks_total") > 0,
            "stopped": st["stopped"],
        }

    # ------------------------------------------------------------ results
    def crack_strain(self, times, strain):
        """Strain of the test at each crack record's time (interpolated on the series)."""
        t = np.asarray(self.series["time"])
        return np.interp(np.asarray(times, float), t, np.asarray(strain, float))

    def finish(self):
        """Compute the analysis (macro properties, stages, fragments, rosettes, checks)."""
        s = self.series_arrays()
        cracks = self.sim.cracks
        first_t = cracks["time"][:1]
        props = macro_properties(s["strain_axial"], s["stress_axial"], s.get("strain_lateral"),
                                 crack_strain=self.crack_strain(first_t, s["strain_axial"]))  # fmt: skip
        circle = macro_properties(s["strain_circle_axial"], s["stress_circle_axial"], s["strain_circle_lateral"],
                                  crack_strain=self.crack_strain(first_t, s["strain_circle_axial"]),
                                  window_index=props.window_indices)  # fmt: skip
        stages = crack_stages(s["strain_axial"], s["stress_axial"], s["cracks_total"], props)
        fj = self.sim.fj
        frag = fragments(self.sim.n, fj.a, fj.b, fj.bonded.sum(axis=1), self.geom["eligible"])
        ros = {}
        for name, sel in (("all", slice(None)), ("tension", cracks["mode"] == 1), ("shear", cracks["mode"] == 2)):
            edges, counts = rosette(cracks["angle_deg"][sel])
            ros[name] = counts
        ros["edges_deg"] = edges
        ip = props.peak_index
        pre = np.arange(ip + 1)
        loaded = pre[s["stress_axial"][pre] >= 0.1 * props.peak] if props.peak > 0 else pre
        checks = {
            "max_step_strain_rate": float(np.max(s["step_strain_rate"])),
            "quasi_static_limit": self.params["quasi_static_limit"],
            "max_energy_ratio_pre_peak": _nanmax(s["energy_ratio"][loaded]),
            "max_force_mismatch_pre_peak": _nanmax(s["force_mismatch"][loaded]),
            "stop_reason": self.state["stop_reason"],
        }
        counts = crack_counts(cracks["step"], cracks["mode"], s["step"])
        self.result = {
            "macro": props,
            "macro_circle": circle,
            "stages": stages,
            "fragments": frag,
            "rosette": ros,
            "checks": checks,
            "crack_counts_check": bool(np.array_equal(counts[1] + counts[2], s["cracks_total"])),
        }
        self.result["summary"] = self._summary()
        return self.result

    # ------------------------------------------------------------ checkpoints
    def checkpoint_state(self):
        """(system state, driver arrays, driver scalars): everything to continue bit-identically."""
        arrays = {f"geom/{k}": np.asarray(v) for k, v in self.geom.items() if isinstance(v, np.ndarray)}
        arrays.update({f"series/{k}": v for k, v in self.series_arrays().items()})
        for label, snap in self.snapshots.items():
            for k, v in snap.items():
                if isinstance(v, np.ndarray):
                    arrays[f"snapraw/{label}/{k}"] = v
        scalars = {
            "test": self.test,
            "params": self.params,
            "material": self.material,
            "specimen_info": self.specimen_info,
            "state": self.state,
            "geom": {k: v for k, v in self.geom.items() if not isinstance(v, np.ndarray)},
            "snapshots": {
                label: {k: v for k, v in snap.items() if not isinstance(v, np.ndarray)}
                for label, snap in self.snapshots.items()
            },
        }
        return self.sim.state_dict(), arrays, scalars

    @classmethod
    def restore(cls, sim_state, arrays, scalars):
        """A test rebuilt from :meth:`checkpoint_state` (subclass chosen by the caller)."""
        self = cls.__new__(cls)
        self.sim = System.from_state_dict(sim_state)
        self.radius = self.sim.balls.radius.copy()
        self.params = dict(scalars["params"])
        self.material = dict(scalars["material"])
        self.specimen_info = dict(scalars["specimen_info"])
        self.state = dict(scalars["state"])
        self.geom = dict(scalars["geom"])
        for k, v in arrays.items():
            if k.startswith("geom/"):
                self.geom[k[5:]] = np.array(v)
        self.series = {k: [] for k in self.columns}
        for k in self.columns:
            v = np.array(arrays[f"series/{k}"])
            self.series[k] = [x.copy() for x in v] if v.ndim > 1 else (
                [int(x) for x in v] if k in INT_COLUMNS else [float(x) for x in v])  # fmt: skip
        self.snapshots = {}
        for label, meta in scalars["snapshots"].items():
            snap = dict(meta)
            prefix = f"snapraw/{label}/"
            snap.update({k[len(prefix) :]: np.array(v) for k, v in arrays.items() if k.startswith(prefix)})
            self.snapshots[label] = snap
        self._init_measures()
        self.result = None
        if self.state["stopped"]:
            self.finish()
        return self

    # ------------------------------------------------------------ snapshots
    def snapshot_record(self, label):
        """The snapshot ``label`` with derived fields: fragment ids, ball stresses, principal stresses."""
        raw = self.snapshots[label]
        fj = self.sim.fj
        n = self.sim.n
        nb = raw["bonded"].sum(axis=1)
        frag = fragments(n, fj.a, fj.b, nb, self.geom["eligible"])
        bs = ball_stress_sums(n, raw["positions"], self.radius, fj.a, fj.b, raw["fj_out"], raw["lin_a"], raw["lin_b"],
                              raw["lin_out"], raw["wc_ball"], raw["wc_out"])  # fmt: skip
        bs /= (np.pi * self.radius**2)[:, None, None]
        bs = 0.5 * (bs + np.swapaxes(bs, 1, 2))
        smax, smin, ang = principal_stresses(bs)
        live = np.any(raw["lin_out"][:, :2] != 0, axis=1) if raw["lin_out"].size else np.zeros(0, bool)
        return {
            "attrs": {k: raw[k] for k in ("label", "step", "time", "sample")},
            "positions": raw["positions"],
            "velocity": raw["velocity"],
            "theta": raw["theta"],
            "omega": raw["omega"],
            "fragment_id": frag.labels,
            "bonded": raw["bonded"],
            "bonded_elements": nb.astype(np.int64),
            "active": raw["active"],
            "bond_force": raw["fj_out"][:, :2],
            "contact_a": raw["lin_a"][live],
            "contact_b": raw["lin_b"][live],
            "contact_force": raw["lin_out"][live, :2],
            "ball_stress": np.column_stack([bs[:, 0, 0], bs[:, 1, 1], bs[:, 0, 1]]),
            "principal_max": smax,
            "principal_min": smin,
            "principal_angle_deg": ang,
            "walls_p0": raw["walls_p0"],
            "walls_p1": raw["walls_p1"],
        }


def _nanmax(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(x.max()) if x.size else math.nan
