"""Run files: one HDF5 file per lab test (layout in docs/run-file.md).

Written atomically (a temporary file in the same folder, then a rename), at
every checkpoint (status "running", with a /checkpoint group that lets
``rockdem resume`` continue bit-identically) and at the end (status
"complete", no checkpoint). Readable with plain h5py: numbers are datasets,
text and small metadata are attributes (JSON where structured).
"""

import json
import os
import tempfile
from pathlib import Path

import h5py
import numpy as np

FORMAT = "rockdem-run"
FORMAT_VERSION = 1

UNITS = {
    "step": "-", "time": "s", "dt": "s", "strain_axial": "-", "stress_axial": "Pa", "stress_top": "Pa",
    "stress_bottom": "Pa", "stress_grip": "Pa", "stress_grip_top": "Pa", "stress_grip_bottom": "Pa",
    "force_mismatch": "-", "stress_circle_axial": "Pa", "strain_circle_axial": "-", "strain_circle_lateral": "-",
    "strain_lateral": "-", "circle_stress": "Pa", "circle_strain": "-", "circle_strain_rate": "1/s",
    "side_strain_xx": "-", "cracks_tension": "-", "cracks_shear": "-", "cracks_total": "-", "fragments": "-",
    "bonds_intact": "-", "kinetic_energy": "J", "strain_energy": "J", "energy_ratio": "-", "step_strain_rate": "-",
}  # fmt: skip


class RunFileError(ValueError):
    """The file is not a rockdem run file, or not one that can be resumed."""


def _json(obj):
    from ..labtests.job import _clean

    return json.dumps(_clean(obj))


def _atomic_h5(path, write):
    """Write an HDF5 file through ``write(h5file)`` into a temporary file, then rename it to ``path``."""
    path = Path(path)
    try:  # the shared helper, where present
        from .atomic import atomic_path  # type: ignore
    except ImportError:
        atomic_path = None
    if atomic_path is not None:
        with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
            write(f)
        return
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _put(group, name, value):
    arr = np.asarray(value)
    if arr.dtype == object:
        raise TypeError(f"{name}: object arrays cannot be stored")
    group.create_dataset(name, data=arr)


def _write_test(g, t, snapshots=True):
    """One LabTest's records into group g."""
    sim = t.sim
    series = t.series_arrays()
    sg = g.create_group("series")
    for k, v in series.items():
        _put(sg, k, v)
        sg[k].attrs["unit"] = UNITS.get(k, "")
    sg.attrs["convention"] = ("compression positive (ucs) / tension positive (tension) for *_axial, strain_lateral; "
                              "circle_stress, circle_strain, circle_strain_rate, side_strain_xx: mechanics, "
                              "tension/extension positive")  # fmt: skip
    cg = g.create_group("cracks")
    cracks = sim.cracks
    for k, v in cracks.items():
        _put(cg, k, v)
    if cracks["time"].size and series["time"].size:
        _put(cg, "strain_test", t.crack_strain(cracks["time"], series["strain_axial"]))
    cg.attrs["mode_names"] = json.dumps({"1": "tension", "2": "shear"})
    cg.attrs["count"] = int(cracks["step"].size)
    cg.attrs["note"] = ("stress/strain: the test's state at the last sample before the crack (set_context); "
                        "strain_test: the axial strain interpolated at the crack's time")  # fmt: skip
    gg = g.create_group("geometry")
    for k, v in t.geom.items():
        if isinstance(v, np.ndarray):
            _put(gg, k, v)
        else:
            gg.attrs[k] = v
    gg.attrs["test"] = t.test
    g.attrs["state"] = _json({k: v for k, v in t.state.items()})
    g.attrs["stop_reason"] = t.state["stop_reason"]
    g.attrs["warnings"] = _json(t.state["warnings"])
    g.attrs["parameters"] = _json(t.params)
    g.attrs["material"] = _json(t.material)
    if snapshots:
        snap = g.create_group("snapshots")
        order = sorted(t.snapshots, key=lambda k: (t.snapshots[k]["step"], k))
        snap.attrs["order"] = _json(order)
        for label in order:
            rec = t.snapshot_record(label)
            h = snap.create_group(label)
            for k, v in rec.items():
                if k == "attrs":
                    for ak, av in v.items():
                        h.attrs[ak] = av
                else:
                    _put(h, k, v)
    if t.result is not None:
        r = t.result
        mg = g.create_group("macro")
        mg.attrs["summary"] = _json(r["summary"])
        for k, v in r["summary"].items():
            mg.attrs[k] = np.nan if v is None else v
        for name in ("macro", "macro_circle"):
            d = r[name].to_dict()
            h = mg.create_group("platen" if name == "macro" and t.test == "ucs" else
                                "grip_circle" if name == "macro" else "circle")  # fmt: skip
            h.attrs["curve"] = ("series/strain_axial, series/stress_axial, series/strain_lateral" if name == "macro"
                                else "series/strain_circle_axial, series/stress_circle_axial, "
                                     "series/strain_circle_lateral")  # fmt: skip
            _put(h, "window_indices", np.asarray(d.pop("window_indices"), np.int64))
            h.attrs["window"] = np.asarray(d.pop("window"), float)
            for k, v in d.items():
                h.attrs[k] = v
        ag = g.create_group("analysis")
        st = ag.create_group("stages")
        stages = r["stages"]
        for k in stages[0]:
            vals = [s[k] for s in stages]
            if k == "name":
                st.attrs["names"] = _json(vals)
            else:
                _put(st, k, np.asarray(vals))
        fr = ag.create_group("fragments")
        _put(fr, "sizes", r["fragments"].sizes)
        _put(fr, "labels", r["fragments"].labels)
        fr.attrs["count"] = r["fragments"].count
        ro = ag.create_group("rosette")
        for k, v in r["rosette"].items():
            _put(ro, k, v)
        ck = ag.create_group("checks")
        for k, v in r["checks"].items():
            ck.attrs[k] = v
        ck.attrs["crack_counts_match_records"] = r["crack_counts_check"]


def _write_checkpoint(g, t):
    sim_state, arrays, scalars = t.checkpoint_state()
    sg = g.create_group("sim")
    for k, v in sim_state.items():
        _put(sg, k, v)
    dg = g.create_group("driver")
    for k, v in arrays.items():
        _put(dg, k, v)
    g.attrs["scalars"] = json.dumps(scalars)  # exact: floats round-trip, inf/nan kept
    g.attrs["class"] = type(t).__name__


def write_run(path, job, checkpoint=False):
    """Write the run file of ``job`` (see docs/run-file.md); atomic."""
    from .._version import __version__

    main = job.main

    def write(f):
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["test"] = job.test
        f.attrs["status"] = "complete" if (job.complete and not checkpoint) else "running"
        f.attrs["code_version"] = __version__
        f.attrs["info"] = _json(job.info)
        for k in ("specimen_path", "specimen_hash", "created_utc"):
            if job.info.get(k) is not None:
                f.attrs[k] = str(job.info[k])
        f.attrs["seed"] = -1 if job.info.get("seed") is None else int(job.info["seed"])
        f.attrs["check_rate"] = job.rate is not None
        f.attrs["warnings"] = _json([w for t in job.tests for w in t.state["warnings"]])
        if job.complete:
            f.attrs["summary"] = _json(job.summary())
        pg = f.create_group("parameters")
        for k, v in main.params.items():
            pg.attrs[k] = v
        mg = pg.create_group("material")
        for k, v in main.material.items():
            mg.attrs[k] = v
        fjg = pg.create_group("flat_joint")
        for k, v in main.sim.fj_params.items():
            _put(fjg, k, v)
        sp = f.create_group("specimen")
        b = main.sim.balls
        _put(sp, "radius", b.radius)
        _put(sp, "density", main.sim.density)
        _put(sp, "bond_a", main.sim.fj.a)
        _put(sp, "bond_b", main.sim.fj.b)
        _put(sp, "bond_rbar", main.sim.fj.rbar)
        _put(sp, "bond_nr", main.sim.fj.nr)
        sp.attrs["n_balls"] = main.sim.n
        sp.attrs["n_bonds"] = int(main.sim.fj.a.size)
        for k in ("width", "height", "h0"):
            sp.attrs[k] = float(main.geom.get(k, np.nan))
        _write_test(f, main, snapshots=True)
        if job.rate is not None:
            rg = f.create_group("rate_check")
            rg.attrs["speed"] = job.rate.params["speed"]
            _write_test(rg, job.rate, snapshots=False)
        if checkpoint:
            ck = f.create_group("checkpoint")
            ck.attrs["phase"] = job.phase
            for label, t in zip(job.labels, job.tests):
                _write_checkpoint(ck.create_group(label), t)

    _atomic_h5(path, write)


# ---------------------------------------------------------------------- reading
def _read_group(g):
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            out[name] = obj[()]

    g.visititems(visit)
    return out


def _open(path):
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"run file {str(path)!r} does not exist")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise RunFileError(f"{str(path)!r} is not an HDF5 file") from None
    if f.attrs.get("format") != FORMAT:
        f.close()
        raise RunFileError(f"{str(path)!r} is not a rockdem run file (no format={FORMAT!r} attribute)")
    return f


def read_summary(path):
    """(status, summary dict or None) of a run file."""
    with _open(path) as f:
        s = f.attrs.get("summary")
        return str(f.attrs["status"]), (json.loads(s) if s is not None else None)


def read_run(path, group="/"):
    """A run file as plain dicts: attrs, series, cracks, macro (summary), parameters."""
    with _open(path) as f:
        g = f[group]
        out = {
            "attrs": {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()},
            "series": {k: g["series"][k][()] for k in g["series"]},
            "cracks": {k: g["cracks"][k][()] for k in g["cracks"]},
            "parameters": dict(f["parameters"].attrs),
        }
        if "macro" in g:
            out["summary"] = json.loads(g["macro"].attrs["summary"])
        return out


class FinishedRun:
    """A complete run file opened by resume: nothing to run."""

    complete = True

    def __init__(self, path, summary):
        self.path = path
        self._summary = summary

    def summary(self):
        return dict(self._summary)


def load_job(path):
    """The :class:`~rockdem.labtests.job.Job` saved in a run file's checkpoint (or a FinishedRun)."""
    from ..labtests.job import TESTS, Job

    with _open(path) as f:
        status = str(f.attrs["status"])
        if status == "complete":
            return FinishedRun(path, json.loads(f.attrs["summary"]))
        if "checkpoint" not in f:
            raise RunFileError(f"run file {str(path)!r} is not complete and has no checkpoint to resume from "
                               "(run with checkpoint_every > 0)")  # fmt: skip
        test = str(f.attrs["test"])
        cls = TESTS[test]
        ck = f["checkpoint"]
        tests = {}
        for label in ("main", "rate_check"):
            if label not in ck:
                continue
            g = ck[label]
            sim_state = _read_group(g["sim"])
            arrays = _read_group(g["driver"])
            scalars = json.loads(g.attrs["scalars"])
            tests[label] = cls.restore(sim_state, arrays, scalars)
        info = json.loads(f.attrs["info"])
        phase = int(ck.attrs["phase"])
    job = Job(test, tests["main"], tests.get("rate_check"), path=path, info=info)
    job.phase = phase
    return job
