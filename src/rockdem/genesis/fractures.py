"""Fractures and discrete fracture networks (DFN): input, generation, clipping, smooth joints (docs/genesis.md).

A *fracture* is a straight trace in the specimen's plane: centre (x, y) [m], dip [deg] (the
trace's angle from the x axis, counter-clockwise; 0 = horizontal, perpendicular to the loading
axis y) and length [m]. Fractures come from

- explicit ``[[fractures]]`` tables (x, y, dip, length) or a CSV file of them (``csv = "f.csv"``);
- stochastic ``[[fracture_sets]]``: centres uniform in the specimen, dips from a von Mises
  (2D Fisher) distribution about the set's mean dip with concentration kappa > 0, lengths
  fixed or from a power law p(l) ~ l^-a between bounds, added until the clipped trace length
  per specimen area (P21 [m/m^2]) is closest to the set's P21;
- regular ``[[fracture_sets]]`` (``spacing`` instead of ``p21``): parallel lines at the set's dip,
  ``spacing`` [m] apart (measured along their normal), each a row of traces of ``length`` with
  rock bridges between them so that the jointed fraction of the line is the ``persistence``
  p in (0, 1] (bridge = length (1 - p) / p; p = 1: through-going lines). The lines' offset
  and each row's start are uniform random (seeded); P21 = p / spacing away from the edges.

Every fracture is clipped to the specimen (rectangle [0, W] x [0, H] or the disk of diameter D
centred at (D/2, D/2)). After bonding, every flat joint and every touching pair whose segment
between the two ball centres crosses a fracture becomes a smooth joint (docs/model.md 2.3) with
the fracture's plane and its sj_* parameters (:func:`install_fractures`). A pair that crosses
several fractures takes the one whose crossing lies nearest the contact point.

A *network* is a dict of arrays: ``segments`` (M, 4) clipped ends x0, y0, x1, y1 [m], ``dip``
(M,) [deg in [0, 180)], ``set`` (M,) int64 (-1 explicit, k the k-th set), ``params``
{sj_*: (M,)} (SI, angles in degrees).
"""

import csv
import math
from pathlib import Path

import numpy as np

from ..model.params import REQUIRED, SMOOTH_JOINT, Param, schema, smooth_joint_values

MAX_FRACTURES = 100_000  # a set that would need more is refused (raise the lengths or lower P21)

FRACTURE_KEYS = schema(
    Param("x", "length", REQUIRED, "fracture centre x [m] (specimen coordinates)"),
    Param("y", "length", REQUIRED, "fracture centre y [m] (specimen coordinates)"),
    Param("dip", "angle", REQUIRED, "fracture trace angle from the x axis, counter-clockwise [deg]"),
    Param("length", "length", REQUIRED, "fracture trace length [m]", lo=0, lo_open=True),
)
FRACTURE_TABLE_KEYS = {"csv", *FRACTURE_KEYS, *SMOOTH_JOINT}
SET_KEYS = schema(
    Param("name", None, None, "set name"),
    Param("dip", "angle", REQUIRED, "mean dip of the set [deg]"),
    Param("kappa", "dimensionless", None, "von Mises-Fisher concentration of the dip [-] (> 0; required for a "
          "stochastic set)", lo=0, lo_open=True),
    Param("length", "length", None, "fixed fracture length [m]", lo=0, lo_open=True),
    Param("length_min", "length", None, "power law: smallest length [m]", lo=0, lo_open=True),
    Param("length_max", "length", None, "power law: largest length [m]", lo=0, lo_open=True),
    Param("exponent", "dimensionless", None, "power law: a in p(l) ~ l^-a [-]", lo=0),
    Param("p21", "per_length", None, "fracture trace length per specimen area P21 [m/m^2] (a stochastic set)", lo=0),
    Param("spacing", "length", None, "a regular set: distance between its parallel lines [m]", lo=0, lo_open=True),
    Param("persistence", "dimensionless", None, "a regular set: jointed fraction of each line (0, 1] [-] "
          "(default 1: through-going)", lo=0, hi=1, lo_open=True),
    Param("seed", "count", None, "the set's seed (default: from the specimen seed and the set index)", lo=0,
          hi=2**63 - 1, integer=True),
)


# ---------------------------------------------------------------- validation
def _sj(table, defaults, where):
    """The sj_* values of a fracture or set: its table over the [smooth_joint] defaults over the schema's."""
    merged = {**defaults, **{k: v for k, v in table.items() if k in SMOOTH_JOINT}}
    return smooth_joint_values(merged, where)


def _inside(x, y, shape, width, height, tol=0.0):
    if shape == "disk":
        r = 0.5 * width
        return (x - r) ** 2 + (y - r) ** 2 <= (r + tol) ** 2
    return -tol <= x <= width + tol and -tol <= y <= height + tol


def read_fracture_csv(path, where="fractures"):
    """Rows of a fracture CSV (header x, y, dip, length, optional sj_* columns; values may carry units)."""
    p = Path(path)
    try:
        with open(p, newline="") as f:
            rows = list(csv.DictReader(f))
    except FileNotFoundError:
        raise ValueError(f"{where}.csv: file {str(p)!r} does not exist") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{where}.csv: cannot read {str(p)!r} ({exc})") from None
    if not rows:
        raise ValueError(f"{where}.csv: {str(p)!r} has no fractures (a header x,y,dip,length and one row each)")
    cols = set(rows[0])
    missing = [k for k in FRACTURE_KEYS if k not in cols]
    unknown = sorted(c for c in cols if c not in FRACTURE_KEYS and c not in SMOOTH_JOINT)
    if missing or unknown:
        raise ValueError(f"{where}.csv: {str(p)!r} needs the columns x, y, dip, length (and optional sj_*); "
                         f"missing {missing}, unknown {unknown}")  # fmt: skip
    return [{k: v.strip() for k, v in r.items() if v is not None and v.strip() != ""} for r in rows]


def validate_fractures(raw, defaults, shape, width, height):
    """The explicit fractures of a raw ``fractures`` list: [{"x", "y", "dip", "length", "params"}] (SI).

    A table holds one fracture, or ``csv = "file.csv"`` with one fracture per row (the table's
    sj_* keys are the rows' defaults). ValueError names the fracture: bad or missing values, a
    centre outside the specimen, missing sj_kn / sj_ks.
    """
    if not isinstance(raw, list):
        raise ValueError(f"fractures: expected a list of tables ([[fractures]]), got {raw!r}")
    out = []
    for i, table in enumerate(raw):
        where = f"fractures.{i}."
        if not isinstance(table, dict):
            raise ValueError(f"fractures.{i}: expected a table, got {table!r}")
        bad = sorted(set(table) - FRACTURE_TABLE_KEYS)
        if bad:
            raise ValueError(f"fractures.{i}: unknown key(s) {bad}; known: csv, {', '.join(FRACTURE_KEYS)}, sj_*")
        if "csv" in table:
            if set(table) & set(FRACTURE_KEYS):
                raise ValueError(f"fractures.{i}: give either csv or x, y, dip, length, not both")
            rows = read_fracture_csv(table["csv"], f"fractures.{i}")
            base = {k: v for k, v in table.items() if k in SMOOTH_JOINT}
            entries = [({**base, **r}, f"fractures.{i} ({table['csv']} row {j + 1}) ") for j, r in enumerate(rows)]
        else:
            entries = [(table, where)]
        for entry, at in entries:
            f = {}
            for k, p in FRACTURE_KEYS.items():
                if k not in entry:
                    raise ValueError(f"{at}{k}: missing ({p.doc})")
                f[k] = p.parse(entry[k], at)
            if not _inside(f["x"], f["y"], shape, width, height):
                raise ValueError(f"{at}x, y: the centre ({f['x']:g}, {f['y']:g}) m lies outside the specimen "
                                 f"({_outline(shape, width, height)})")  # fmt: skip
            f["params"] = _sj(entry, defaults, at)
            out.append(f)
    return out


def _outline(shape, width, height):
    return f"disk of diameter {width:g} m" if shape == "disk" else f"[0, {width:g}] x [0, {height:g}] m"


def validate_sets(raw, defaults):
    """The fracture sets of a raw ``fracture_sets`` list, SI values with ``params`` (sj_*), checked."""
    if not isinstance(raw, list):
        raise ValueError(f"fracture_sets: expected a list of tables ([[fracture_sets]]), got {raw!r}")
    out = []
    for k, table in enumerate(raw):
        where = f"fracture_sets.{k}."
        if not isinstance(table, dict):
            raise ValueError(f"fracture_sets.{k}: expected a table, got {table!r}")
        bad = sorted(set(table) - set(SET_KEYS) - set(SMOOTH_JOINT))
        if bad:
            raise ValueError(f"fracture_sets.{k}: unknown key(s) {bad}; known: {', '.join(SET_KEYS)}, sj_*")
        s = {}
        for key, p in SET_KEYS.items():
            if key in table:
                s[key] = table[key] if key == "name" else p.parse(table[key], where)
            elif p.required:
                raise ValueError(f"{where}{key}: missing ({p.doc})")
            else:
                s[key] = p.default
        s["name"] = str(s["name"] if s["name"] is not None else f"set{k}")
        power = [key for key in ("length_min", "length_max", "exponent") if s[key] is not None]
        if s["spacing"] is not None:  # a regular set of parallel lines
            _check_regular(s, power, where)
            s["params"] = _sj(table, defaults, where)
            out.append(s)
            continue
        for key in ("p21", "kappa"):
            if s[key] is None:
                raise ValueError(f"{where}{key}: missing ({SET_KEYS[key].doc}; or give spacing for a regular set)")
        if s["persistence"] is not None:
            raise ValueError(f"{where}persistence: only for a regular set (give spacing instead of p21)")
        if s["length"] is not None and power:
            raise ValueError(f"{where}length: give a fixed length or length_min, length_max, exponent, not both")
        if s["length"] is None:
            if len(power) != 3:
                raise ValueError(f"{where}length: missing (a fixed length, or length_min, length_max and exponent "
                                 f"of a power law)")  # fmt: skip
            if s["length_min"] > s["length_max"]:
                raise ValueError(f"{where}length_min: {s['length_min']:g} m is larger than length_max "
                                 f"{s['length_max']:g} m")  # fmt: skip
        s["length_dist"] = "fixed" if s["length"] is not None else "power"
        s["params"] = _sj(table, defaults, where)
        out.append(s)
    return out


def _check_regular(s, power, where):
    """A regular set: spacing, not p21; no power law; a length when the persistence is below 1."""
    if s["p21"] is not None:
        raise ValueError(f"{where}p21: give p21 (a stochastic set) or spacing (a regular one), not both")
    if power:
        raise ValueError(f"{where}{power[0]}: a regular set has one fixed length (or none: through-going lines)")
    if s["kappa"] is not None:
        raise ValueError(f"{where}kappa: a regular set's lines are parallel (no dip scatter); leave kappa out")
    if s["persistence"] is None:
        s["persistence"] = 1.0
    if s["persistence"] < 1.0 and s["length"] is None:
        raise ValueError(f"{where}length: missing (a regular set with persistence {s['persistence']:g} < 1 needs "
                         "the length of its traces)")  # fmt: skip
    s["length_dist"] = "regular"


def check_set_size(s, area, where, span=None):
    """ValueError if set ``s`` would need more than MAX_FRACTURES fractures for its P21 over ``area`` [m^2]
    (a regular set: its lines across the specimen's diagonal ``span`` [m] times the traces per line)."""
    if s["length_dist"] == "regular":
        span = span if span is not None else 2.0 * math.sqrt(area)
        per_line = 1.0 if s["persistence"] >= 1.0 else span * s["persistence"] / s["length"] + 2.0
        n = (span / s["spacing"] + 1.0) * per_line
        if n > MAX_FRACTURES:
            raise ValueError(f"{where}spacing: {s['spacing']:g} m needs about {n:.3g} traces (at most "
                             f"{MAX_FRACTURES}); raise the spacing or the length")  # fmt: skip
        return
    mean = s["length"] if s["length_dist"] == "fixed" else mean_power_length(s["length_min"], s["length_max"],
                                                                              s["exponent"])  # fmt: skip
    if s["p21"] * area / mean > MAX_FRACTURES:
        raise ValueError(f"{where}p21: {s['p21']:g} m/m^2 needs about {s['p21'] * area / mean:.3g} fractures of mean "
                         f"length {mean:g} m (at most {MAX_FRACTURES}); lower p21 or raise the lengths")  # fmt: skip


# ---------------------------------------------------------------- sampling
def power_lengths(rng, n, lmin, lmax, a):
    """``n`` lengths from p(l) ~ l^-a on [lmin, lmax] [m] (inverse CDF; a = 1: log-uniform)."""
    u = rng.random(n)
    if lmax == lmin:
        return np.full(n, lmin)
    if abs(a - 1.0) < 1e-12:
        return lmin * (lmax / lmin) ** u
    e = 1.0 - a
    return (lmin**e + u * (lmax**e - lmin**e)) ** (1.0 / e)


def mean_power_length(lmin, lmax, a):
    """Mean of p(l) ~ l^-a on [lmin, lmax] [m]."""
    if lmax == lmin:
        return lmin

    def moment(k):  # integral of l^(k - a) over [lmin, lmax]
        e = k + 1.0 - a
        return math.log(lmax / lmin) if abs(e) < 1e-12 else (lmax**e - lmin**e) / e

    return moment(1) / moment(0)


def clip_segment(p0, p1, shape, width, height):
    """The part of segment p0-p1 inside the specimen as (q0, q1), or None if none of it is inside."""
    p0 = np.asarray(p0, float)
    d = np.asarray(p1, float) - p0
    lo, hi = 0.0, 1.0
    if shape == "disk":
        r = 0.5 * width
        f = p0 - r
        a = d @ d
        b = 2.0 * (f @ d)
        c = f @ f - r * r
        disc = b * b - 4.0 * a * c
        if a == 0.0 or disc <= 0.0:
            return None
        sq = math.sqrt(disc)
        lo, hi = max(lo, (-b - sq) / (2 * a)), min(hi, (-b + sq) / (2 * a))
    else:
        for k, size in ((0, width), (1, height)):  # Liang-Barsky
            for edge, sign in ((0.0, -1.0), (size, 1.0)):
                num = sign * (edge - p0[k])
                den = sign * d[k]
                if den == 0.0:
                    if num < 0.0:
                        return None
                elif den > 0.0:
                    hi = min(hi, num / den)
                else:
                    lo = max(lo, num / den)
    if hi <= lo:
        return None
    return p0 + lo * d, p0 + hi * d


def _trace(x, y, dip, length):
    u = np.array([math.cos(math.radians(dip)), math.sin(math.radians(dip))])
    c = np.array([x, y])
    return c - 0.5 * length * u, c + 0.5 * length * u


def _uniform_point(rng, shape, width, height):
    if shape == "disk":
        r = 0.5 * width
        while True:
            p = rng.uniform(0.0, width, 2)
            if (p[0] - r) ** 2 + (p[1] - r) ** 2 <= r * r:
                return p
    return np.array([rng.uniform(0.0, width), rng.uniform(0.0, height)])


def set_seed_sequence(s, k, seed):
    """The random stream of set ``k``: its own ``seed`` if given, else derived from the specimen ``seed``."""
    if s["seed"] is not None:
        return np.random.SeedSequence(s["seed"])
    return np.random.SeedSequence(seed, spawn_key=(100 + k,))


def regular_set(s, rng, shape, width, height):
    """Traces of a regular set (module docstring): list of (x, y, dip, length, q0, q1), clipped.

    Lines at dip d (direction u = (cos d, sin d), normal n = (-sin d, cos d)) through the specimen's
    centre c plus o n, o = o0 + j spacing (o0 uniform in [0, spacing)), over the half-diagonal R; on
    each line traces [t, t + length] at t = t0 + i (length / p) (t0 uniform in [0, length / p)).
    """
    dip = s["dip"] % 180.0
    u = np.array([math.cos(math.radians(dip)), math.sin(math.radians(dip))])
    n = np.array([-u[1], u[0]])
    c = np.array([0.5 * width, 0.5 * (width if shape == "disk" else height)])
    half = 0.5 * math.hypot(width, width if shape == "disk" else height)
    sp, p = s["spacing"], s["persistence"]
    o0 = rng.uniform(0.0, sp)
    out = []
    for j in range(math.ceil((-half - o0) / sp), math.floor((half - o0) / sp) + 1):
        base = c + (o0 + j * sp) * n
        if p >= 1.0:
            spans = [(-half - 1.0, half + 1.0)]  # the whole line (clipped below)
        else:
            period = s["length"] / p
            t0 = rng.uniform(0.0, period)
            first = math.floor((-half - s["length"] - t0) / period)
            spans = [(t0 + i * period, t0 + i * period + s["length"])
                     for i in range(first, math.ceil((half - t0) / period) + 1)]  # fmt: skip
        for ta, tb in spans:
            clipped = clip_segment(base + ta * u, base + tb * u, shape, width, height)
            if clipped is None:
                continue
            mid = 0.5 * (clipped[0] + clipped[1])
            out.append((float(mid[0]), float(mid[1]), dip, float(tb - ta), clipped[0], clipped[1]))
    return out


def generate_set(s, k, seed, shape, width, height, area):
    """Fractures of set ``s`` (index ``k``): list of (x, y, dip, length, q0, q1), clipped, P21 closest to the set's
    (a regular set: :func:`regular_set`)."""
    rng = np.random.default_rng(set_seed_sequence(s, k, seed))
    if s["length_dist"] == "regular":
        return regular_set(s, rng, shape, width, height)
    target = s["p21"] * area
    out = []
    total = 0.0
    while total < target:
        if len(out) >= MAX_FRACTURES:
            raise ValueError(f"fracture_sets.{k}.p21: more than {MAX_FRACTURES} fractures needed")
        c = _uniform_point(rng, shape, width, height)
        dip = (s["dip"] + math.degrees(rng.vonmises(0.0, s["kappa"]))) % 180.0
        if s["length_dist"] == "fixed":
            length = s["length"]
        else:
            length = float(power_lengths(rng, 1, s["length_min"], s["length_max"], s["exponent"])[0])
        clipped = clip_segment(*_trace(c[0], c[1], dip, length), shape, width, height)
        if clipped is None:
            continue
        lc = float(np.hypot(*(clipped[1] - clipped[0])))
        if total + lc - target > target - total and out:  # the one more overshoots more than it makes up
            break
        out.append((float(c[0]), float(c[1]), dip, length, clipped[0], clipped[1]))
        total += lc
    return out


def fracture_network(cfg):
    """The network (module docstring) of a GenesisConfig's explicit fractures and sets, clipped."""
    shape, w, h = cfg.shape, cfg.width, cfg.height
    rows = []  # (q0, q1, dip, set, params)
    for f in cfg.fractures:
        clipped = clip_segment(*_trace(f["x"], f["y"], f["dip"], f["length"]), shape, w, h)
        if clipped is not None:
            rows.append((clipped[0], clipped[1], f["dip"] % 180.0, -1, f["params"]))
    for k, s in enumerate(cfg.fracture_sets):
        for _x, _y, dip, _length, q0, q1 in generate_set(s, k, cfg.seed, shape, w, h, cfg.area):
            rows.append((q0, q1, dip, k, s["params"]))
    return network_from_rows(rows)


def network_from_rows(rows):
    """A network dict from rows (q0, q1, dip [deg], set, params {sj_*})."""
    m = len(rows)
    seg = np.array([[*q0, *q1] for q0, q1, *_ in rows], np.float64).reshape(m, 4)
    params = {k: np.array([r[4][k] for r in rows], np.int64 if SMOOTH_JOINT[k].integer else np.float64)
              for k in SMOOTH_JOINT}  # fmt: skip
    return {"segments": seg, "dip": np.array([r[2] for r in rows], np.float64),
            "set": np.array([r[3] for r in rows], np.int64), "params": params}  # fmt: skip


def explicit_network(fractures, shape, width, height, defaults=None):
    """A network of explicit fractures given in Python: [{"x", "y", "dip", "length", sj_*...}] (validated)."""
    return network_from_rows([
        (*clip_segment(*_trace(f["x"], f["y"], f["dip"], f["length"]), shape, width, height), f["dip"] % 180.0, -1,
         f["params"])
        for f in validate_fractures(list(fractures), defaults or {}, shape, width, height)
    ])  # fmt: skip


def network_length(network):
    """Total clipped trace length [m]."""
    s = network["segments"]
    return float(np.sum(np.hypot(s[:, 2] - s[:, 0], s[:, 3] - s[:, 1])))


# ---------------------------------------------------------------- crossing
def crossed_fracture(pos, radius, pairs, segments, chunk_cells=2_000_000):
    """For each pair (k, 2) the fracture whose segment its centre-to-centre segment crosses, or -1.

    Crossing: the two segments intersect (ends included; parallel segments never cross). A
    pair crossing several fractures takes the one whose crossing point lies nearest its contact
    point x_a + (R_a + g_c/2) n (docs/model.md 2). Vectorised in chunks of pairs.
    """
    pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
    out = np.full(pairs.shape[0], -1, np.int64)
    m = segments.shape[0]
    if m == 0 or pairs.shape[0] == 0:
        return out
    q0 = segments[None, :, 0:2]
    s = segments[None, :, 2:4] - segments[None, :, 0:2]
    step = max(1, chunk_cells // m)
    for lo in range(0, pairs.shape[0], step):
        a, b = pairs[lo:lo + step, 0], pairs[lo:lo + step, 1]
        p = pos[a][:, None, :]
        r = (pos[b] - pos[a])[:, None, :]
        d = np.hypot(r[:, 0, 0], r[:, 0, 1])
        tc = (radius[a] + 0.5 * (d - radius[a] - radius[b])) / d  # contact point along a -> b
        den = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
        qp = q0 - p
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / den
            u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / den
        hit = (den != 0.0) & (t >= 0.0) & (t <= 1.0) & (u >= 0.0) & (u <= 1.0)
        dist = np.where(hit, np.abs(t - tc[:, None]), np.inf)
        best = np.argmin(dist, axis=1)
        out[lo:lo + step] = np.where(np.isfinite(dist[np.arange(best.size), best]), best, -1)
    return out


def candidate_pairs_for_fractures(sim, tol=None):
    """The pairs that may become smooth joints: active flat joints and touching pairs (gap <= round-off), (k, 2)."""
    from .stats import touching_pairs

    fj = sim.fj
    act = fj.active != 0
    joined = np.vstack([np.column_stack([fj.a[act], fj.b[act]]), touching_pairs(sim.balls.pos, sim.balls.radius, tol)])
    return np.unique(joined, axis=0) if joined.size else joined.reshape(0, 2)


def install_fractures(sim, network):
    """Turn the pairs of ``sim`` that cross a fracture of ``network`` into smooth joints (genesis, after bonding).

    Candidates: :func:`candidate_pairs_for_fractures`; each crossing pair takes its fracture's plane
    (normal (-sin dip, cos dip)) and sj_* parameters, and the fracture index as its ``sj_tag``.
    Returns the number of smooth joints installed.
    """
    pairs = candidate_pairs_for_fractures(sim)
    fid = crossed_fracture(sim.balls.pos, sim.balls.radius, pairs, network["segments"])
    hit = fid >= 0
    if not hit.any():
        return 0
    f = fid[hit]
    params = {k: v[f] for k, v in network["params"].items()}
    sim.add_smooth_joints(pairs[hit], dip=network["dip"][f], tag=f, **params)
    return int(hit.sum())


def fracture_stats(spec, area):
    """{fractures, fracture_length [m], fracture_p21 [m/m^2], smooth_joints, smooth_joints_bonded} of ``spec``."""
    length = network_length(spec.fractures)
    sj = spec.smooth_joints
    return {"fractures": int(spec.fractures["segments"].shape[0]), "fracture_length": length,
            "fracture_p21": length / area, "smooth_joints": spec.n_smooth,
            "smooth_joints_bonded": int(np.sum(sj["bonded"])) if sj else 0}  # fmt: skip


def with_fractures(spec, network):
    """A copy of Specimen ``spec`` (no fractures yet) with ``network`` installed (one packing, many networks).

    The same marking as genesis (:func:`install_fractures`) on the saved, relaxed state; the
    result keeps the phases, shape and meta (its statistics updated: bonds and the fracture
    keys) and gets ``fractures`` = ``network``.
    """
    from ..specimen import Specimen

    if spec.n_smooth or spec.fractures:
        raise ValueError("with_fractures: the specimen already has fractures")
    sim = spec.to_system()
    install_fractures(sim, network)
    meta = dict(spec.meta)
    out = Specimen.from_system(sim, phase=spec.phase.copy(), shape=spec.shape, width=spec.width, height=spec.height,
                               phases=list(spec.phases), meta=meta, fractures=network)  # fmt: skip
    if isinstance(meta.get("stats"), dict):
        area = math.pi * 0.25 * spec.width**2 if spec.shape == "disk" else spec.width * spec.height
        meta["stats"] = {**meta["stats"], "bonds": out.n_bonds, "bonds_per_ball": 2.0 * out.n_bonds / out.n_balls,
                         **fracture_stats(out, area)}  # fmt: skip
    return out


def joint_area_per_length(spec, fracture=0):
    """Summed smooth-joint cross-sections on fracture ``fracture`` per unit of its trace length, sum A / (L t) [-].

    A joint's macroscopic strength and stiffness per unit area are its contacts' (sj_coh, sj_kn, ...)
    times this factor: tau L t = sum_c F_s,c and sum A = sum_c 2 Rbar_c t (docs/model.md 2.3).
    """
    sj, fr = spec.smooth_joints, spec.fractures
    on = sj["fracture"] == fracture
    a, b = sj["pairs"][on, 0], sj["pairs"][on, 1]
    rmul = np.broadcast_to(sj["params"]["sj_rmul"], sj["fracture"].shape)[on]
    area = np.sum(2.0 * rmul * np.minimum(spec.radius[a], spec.radius[b]))
    s = fr["segments"][fracture]
    return float(area / math.hypot(s[2] - s[0], s[3] - s[1]))
