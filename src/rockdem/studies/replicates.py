"""The replicate spread of a study: rows that share every parameter but the packing seed.

A study whose rows carry a ``seed`` column (the same material on several packings) has
replicates; :func:`replicate_spread` gives, per material, the number of seeds and the
mean and sample standard deviation (n - 1) of each property. Generic: any column named
``seed`` works, whatever else the rows hold.
"""

import math


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def mean_std(values):
    """(mean, sample standard deviation, n) of the finite values; std is None for n < 2, all None for n = 0."""
    v = [float(x) for x in values if _finite(x)]
    if not v:
        return None, None, 0
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, None, 1
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)), len(v)


def replicate_spread(rows, params, props, seed_key="seed"):
    """Groups of rows equal in every column of ``params`` (``seed_key`` excepted) and with 2+ distinct seeds.

    Returns [{"key": {param: value}, "seeds": [seed, ...], "materials": [id, ...],
    "stats": {prop: (mean, std, n)}}] in the rows' order; [] when no row has a seed or
    no material was run on more than one seed.
    """
    if not any(seed_key in r for r in rows):
        return []
    keys = [p for p in params if p != seed_key]
    groups = {}
    for r in rows:
        k = tuple(repr(r.get(p)) for p in keys)
        groups.setdefault(k, []).append(r)
    out = []
    for members in groups.values():
        seeds = [m.get(seed_key) for m in members]
        if len(set(map(repr, seeds))) < 2:
            continue
        out.append({"key": {p: members[0].get(p) for p in keys}, "seeds": seeds,
                    "materials": [m.get("material") for m in members],
                    "stats": {p: mean_std([m.get(p) for m in members]) for p in props}})  # fmt: skip
    return out
