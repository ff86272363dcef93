"""Run files: one HDF5 file per lab test (layout in docs/run-file.md).

:func:`write_run` writes a :class:`~rockdem.io.records.RunRecord` atomically (a
temporary file in the same folder, then a rename): at every checkpoint (status
"running", with a /checkpoint group from which ``rockdem resume`` continues
bit-identically) and at the end (status "complete", no checkpoint). :func:`read_run`
is the one reader (report, VTK export and resume use it). Numbers are datasets, text
and small metadata are attributes (JSON where structured), so plain h5py reads the
file. A checkpoint carries a sha256 of its content, checked when it is read back.
"""

import hashlib
import json
from pathlib import Path

import h5py
import numpy as np

from .atomic import atomic_path
from .jsontext import to_json
from .records import RunRecord, TestRecord

FORMAT = "rockdem-run"
FORMAT_VERSION = 1


class RunFileError(ValueError):
    """The file is not a rockdem run file, or not one that can be read or resumed."""


def _put(group, name, value):
    arr = np.asarray(value)
    if arr.dtype == object:
        raise TypeError(f"{name}: object arrays cannot be stored")
    group.create_dataset(name, data=arr)


def _put_dict(group, d):
    """Arrays of ``d`` as datasets, other values as attributes."""
    for k, v in d.items():
        if isinstance(v, np.ndarray):
            _put(group, k, v)
        else:
            group.attrs[k] = v


# ---------------------------------------------------------------------- writing
def macro_group(test, name):
    """The /macro subgroup of the analysis curve ``name`` ("macro" | "macro_circle") of a ``test``."""
    if name != "macro":
        return "circle"
    return "grip_circle" if test == "tension" else "platen"


def _write_analysis(g, test, a):
    mg = g.create_group("macro")
    mg.attrs["summary"] = to_json(a["summary"])
    for k, v in a["summary"].items():
        mg.attrs[k] = to_json(v) if isinstance(v, dict) else (np.nan if v is None else v)
    for name, curve in (("macro", "series/strain_axial, series/stress_axial, series/strain_lateral"),
                        ("macro_circle", "series/strain_circle_axial, series/stress_circle_axial, "
                                         "series/strain_circle_lateral")):  # fmt: skip
        d = dict(a[name])
        h = mg.create_group(macro_group(test, name))
        h.attrs["curve"] = curve
        _put(h, "window_indices", np.asarray(d.pop("window_indices"), np.int64))
        h.attrs["window"] = np.asarray(d.pop("window"), float)
        for k, v in d.items():
            h.attrs[k] = v
    ag = g.create_group("analysis")
    st = ag.create_group("stages")
    stages = a["stages"]
    for k in stages[0]:
        vals = [s[k] for s in stages]
        if k == "name":
            st.attrs["names"] = to_json(vals)
        else:
            _put(st, k, np.asarray(vals))
    fr = ag.create_group("fragments")
    _put(fr, "sizes", a["fragments"]["sizes"])
    _put(fr, "labels", a["fragments"]["labels"])
    fr.attrs["count"] = int(a["fragments"]["count"])
    ro = ag.create_group("rosette")
    for k, v in a["rosette"].items():
        _put(ro, k, v)
    ck = ag.create_group("checks")
    for k, v in a["checks"].items():
        ck.attrs[k] = v
    ck.attrs["crack_counts_match_records"] = a["crack_counts_check"]


def _write_test(g, t, snapshots=True):
    sg = g.create_group("series")
    for k, v in t.series.items():
        _put(sg, k, v)
        sg[k].attrs["unit"] = t.units.get(k, "")
    sg.attrs["convention"] = ("loading sense positive for *_axial, strain_lateral (ucs, biaxial: compression; "
                              "tension: tension; brazilian: the splitting tension and the platen approach; "
                              "docs/run-file.md); "
                              "circle_stress, circle_strain, circle_strain_rate, side_strain_xx: mechanics, "
                              "tension/extension positive")  # fmt: skip
    cg = g.create_group("cracks")
    for k, v in t.cracks.items():
        _put(cg, k, v)
    cg.attrs["mode_names"] = json.dumps({"1": "tension", "2": "shear"})
    cg.attrs["count"] = int(len(t.cracks.get("step", ())))
    cg.attrs["note"] = ("stress/strain: the test's state at the last sample before the crack (set_context); "
                        "strain_test: the axial strain interpolated at the crack's time")  # fmt: skip
    gg = g.create_group("geometry")
    _put_dict(gg, t.geometry)
    gg.attrs["test"] = t.test
    g.attrs["state"] = to_json(t.state)
    g.attrs["stop_reason"] = t.state.get("stop_reason", "")
    g.attrs["warnings"] = to_json([w["message"] for w in t.state.get("warnings", [])])
    g.attrs["parameters"] = to_json(t.parameters)
    g.attrs["material"] = to_json(t.material)
    if snapshots:
        snap = g.create_group("snapshots")
        snap.attrs["order"] = to_json(t.labels)
        for rec in t.snapshots:
            h = snap.create_group(rec["attrs"]["label"])
            for k, v in rec.items():
                if k == "attrs":
                    for ak, av in v.items():
                        h.attrs[ak] = av
                else:
                    _put(h, k, v)
    if t.analysis is not None:
        _write_analysis(g, t.test, t.analysis)


def checkpoint_hash(cp):
    """sha256 (hex) of a checkpoint: every array (name, dtype, shape, bytes) and the scalars' JSON."""
    h = hashlib.sha256()
    for part in ("sim", "driver"):
        for k in sorted(cp[part]):
            a = np.ascontiguousarray(cp[part][k])
            h.update(f"{part}/{k}:{a.dtype.str}:{a.shape}".encode())
            h.update(a.tobytes())
    h.update(json.dumps(cp["scalars"], sort_keys=True).encode())
    h.update(str(cp["class"]).encode())
    return h.hexdigest()


def _write_checkpoint(g, cp):
    sg = g.create_group("sim")
    for k, v in cp["sim"].items():
        _put(sg, k, v)
    dg = g.create_group("driver")
    for k, v in cp["driver"].items():
        _put(dg, k, v)
    g.attrs["scalars"] = json.dumps(cp["scalars"])  # exact: floats round-trip, inf/nan kept
    g.attrs["class"] = cp["class"]
    g.attrs["content_hash"] = checkpoint_hash(cp)


def write_run(path, rec: RunRecord):
    """Write the run file of ``rec`` (see docs/run-file.md) atomically."""

    def write(f):
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["test"] = rec.test
        f.attrs["status"] = rec.status
        f.attrs["code_version"] = str(rec.info.get("code_version", ""))
        f.attrs["info"] = to_json(rec.info)
        for k in ("specimen_path", "specimen_hash", "created_utc"):
            if rec.info.get(k) is not None:
                f.attrs[k] = str(rec.info[k])
        f.attrs["seed"] = -1 if rec.info.get("seed") is None else int(rec.info["seed"])
        f.attrs["check_rate"] = rec.rate_check is not None
        f.attrs["warnings"] = to_json(rec.warnings)
        if rec.summary is not None:
            f.attrs["summary"] = to_json(rec.summary)
        pg = f.create_group("parameters")
        for k, v in rec.main.parameters.items():
            pg.attrs[k] = np.nan if v is None else v  # None: the default rule (e.g. quasi_static_limit)
        mg = pg.create_group("material")
        for k, v in rec.main.material.items():
            mg.attrs[k] = v
        fjg = pg.create_group("flat_joint")
        for k, v in rec.flat_joint.items():
            _put(fjg, k, v)
        _put_dict(f.create_group("specimen"), rec.specimen)
        _write_test(f, rec.main, snapshots=True)
        if rec.rate_check is not None:
            rg = f.create_group("rate_check")
            rg.attrs["speed"] = rec.rate_check.parameters["speed"]
            _write_test(rg, rec.rate_check, snapshots=False)
        cps = [(label, t.checkpoint) for label, t in (("main", rec.main), ("rate_check", rec.rate_check))
               if t is not None and t.checkpoint is not None]  # fmt: skip
        if cps:
            ck = f.create_group("checkpoint")
            ck.attrs["phase"] = rec.phase
            for label, cp in cps:
                _write_checkpoint(ck.create_group(label), cp)

    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        write(f)


# ---------------------------------------------------------------------- reading
def _text(v):
    return v.decode() if isinstance(v, bytes) else v


def _attrs(obj):
    out = {}
    for k, v in obj.attrs.items():
        v = _text(v)
        if isinstance(v, np.ndarray):
            v = v.tolist()
        elif hasattr(v, "item"):
            v = v.item()
        out[k] = v
    return out


def _json_attr(obj, name, default=None):
    v = obj.attrs.get(name)
    if v is None:
        return default
    try:
        return json.loads(_text(v))
    except (TypeError, ValueError):
        return default


def _datasets(g):
    return {k: g[k][()] for k in g if isinstance(g[k], h5py.Dataset)}


def _tree(g):
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            out[name] = obj[()]

    g.visititems(visit)
    return out


def open_run(path):
    """The run file ``path`` opened with h5py (RunFileError for a missing, foreign or unreadable file)."""
    path = Path(path)
    if path.is_dir():
        raise RunFileError(f"{str(path)!r} is a directory, not a run file")
    if not path.is_file():
        raise RunFileError(f"run file {str(path)!r} does not exist")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise RunFileError(f"{str(path)!r} is not an HDF5 file") from None
    if _text(f.attrs.get("format")) != FORMAT:
        f.close()
        raise RunFileError(f"{str(path)!r} is not a rockdem run file (no format={FORMAT!r} attribute)")
    return f


def _read_analysis(g, test):
    if "macro" not in g:
        return None
    mg = g["macro"]
    out = {"summary": _json_attr(mg, "summary", {})}
    for name in ("macro", "macro_circle"):
        key = macro_group(test, name)
        if key in mg:
            h = mg[key]
            d = _attrs(h)
            d["window_indices"] = h["window_indices"][()].tolist()
            out[name] = d
    if "analysis" in g:
        ag = g["analysis"]
        if "stages" in ag:
            st = _datasets(ag["stages"])
            names = _json_attr(ag["stages"], "names", [])
            n = len(st.get("stage", []))
            out["stages"] = [{**{k: v[i].item() for k, v in st.items()}, "name": names[i] if i < len(names) else ""}
                             for i in range(n)]  # fmt: skip
        if "fragments" in ag:
            fr = _datasets(ag["fragments"])
            out["fragments"] = {**fr, "count": int(ag["fragments"].attrs.get("count", len(fr.get("sizes", []))))}
        if "rosette" in ag:
            out["rosette"] = _datasets(ag["rosette"])
        if "checks" in ag:
            out["checks"] = _attrs(ag["checks"])
    return out


def _read_checkpoint(g, path, label):
    cp = {"sim": _tree(g["sim"]), "driver": _tree(g["driver"]), "scalars": json.loads(_text(g.attrs["scalars"])),
          "class": _text(g.attrs["class"])}  # fmt: skip
    stored = _text(g.attrs.get("content_hash"))
    if stored is None or checkpoint_hash(cp) != stored:
        raise RunFileError(f"run file {str(path)!r} is damaged: its {label} checkpoint does not match its content "
                           "hash (start the run again)")  # fmt: skip
    return cp


def _read_test(f, g, label, snapshots, checkpoint, path):
    test = _text(f.attrs["test"])
    units = {k: _text(g["series"][k].attrs.get("unit", "")) for k in g["series"]} if "series" in g else {}
    geometry = {**_attrs(g["geometry"]), **_datasets(g["geometry"])} if "geometry" in g else {}
    rec = TestRecord(
        test=test,
        series=_datasets(g["series"]) if "series" in g else {},
        units=units,
        cracks=_datasets(g["cracks"]) if "cracks" in g else {},
        geometry=geometry,
        state=_json_attr(g, "state", {}),
        parameters=_json_attr(g, "parameters", {}),
        material=_json_attr(g, "material", {}),
        analysis=_read_analysis(g, test),
    )
    if snapshots and "snapshots" in g:
        order = _json_attr(g["snapshots"], "order") or sorted(g["snapshots"])
        want = None if snapshots is True else set(snapshots)
        for lab in order:
            if lab in g["snapshots"] and (want is None or lab in want):
                h = g["snapshots"][lab]
                rec.snapshots.append({"attrs": _attrs(h), **_datasets(h)})
    if checkpoint and "checkpoint" in f and label in f["checkpoint"]:
        rec.checkpoint = _read_checkpoint(f["checkpoint"][label], path, label)
    return rec


def read_run(path, snapshots=True, checkpoint=False):
    """A run file as a :class:`~rockdem.io.records.RunRecord`.

    ``snapshots``: True (all), False (none) or a list of labels to read; ``checkpoint``:
    also read (and check the hash of) the checkpoint. Raises RunFileError for a
    missing, foreign or damaged file.
    """
    with open_run(path) as f:
        try:
            main = _read_test(f, f, "main", snapshots, checkpoint, path)
            rate = _read_test(f, f["rate_check"], "rate_check", False, checkpoint, path) if "rate_check" in f else None
            sp = f["specimen"]
            specimen = {**_attrs(sp), **_datasets(sp)}
            status = _text(f.attrs["status"])
            return RunRecord(
                test=main.test, status=status, info=_json_attr(f, "info", {}), summary=_json_attr(f, "summary"),
                warnings=_json_attr(f, "warnings", []), specimen=specimen,
                flat_joint=_datasets(f["parameters/flat_joint"]) if "parameters/flat_joint" in f else {},
                main=main, rate_check=rate,
                phase=int(f["checkpoint"].attrs.get("phase", 0)) if "checkpoint" in f else 0,
            )  # fmt: skip
        except (KeyError, OSError, TypeError, ValueError) as exc:
            if isinstance(exc, RunFileError):
                raise
            raise RunFileError(f"run file {str(path)!r} is damaged or incomplete ({exc})") from None


def read_summary(path):
    """(status, summary dict or None) of a run file (cheap: attributes only)."""
    with open_run(path) as f:
        s = f.attrs.get("summary")
        return str(_text(f.attrs["status"])), (json.loads(_text(s)) if s is not None else None)
