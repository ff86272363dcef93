"""Specimen files (docs/specimen-file.md): round trip, plain-h5py layout, atomic writes, bad files."""

import json

import h5py
import numpy as np
import pytest

from rockdem import __version__
from rockdem.genesis import make_specimen
from rockdem.io import specimen_file as sf
from rockdem.io.specimen_file import load_specimen, save_specimen


@pytest.fixture(scope="module")
def spec():
    return make_specimen("small", seed=5)


@pytest.fixture(scope="module")
def saved(spec, tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "small.h5"
    save_specimen(spec, path)
    return path


def test_round_trip_is_bit_identical(spec, saved):
    back = load_specimen(saved)
    assert back.content_hash() == spec.content_hash()
    for name in ("positions", "radius", "density", "theta", "phase", "pairs", "gc0", "dth0", "bonded", "fse",
                 "lin_emod", "lin_kratio", "lin_fric"):  # fmt: skip
        a, b = getattr(spec, name), getattr(back, name)
        assert a.dtype == b.dtype and np.array_equal(a, b), name
    assert set(back.fj_params) == set(spec.fj_params)
    for k in spec.fj_params:
        a, b = back.fj_params[k], spec.fj_params[k]
        assert a.dtype == b.dtype and np.array_equal(a, b), k
    assert (back.shape, back.width, back.height) == (spec.shape, spec.width, spec.height)
    assert back.phases == spec.phases
    assert back.meta == json.loads(json.dumps(spec.meta))
    assert back.meta["seed"] == 5 and back.meta["code_version"] == __version__


def test_file_is_readable_with_plain_h5py(spec, saved):
    with h5py.File(saved, "r") as f:
        assert f.attrs["format"] == "rockdem-specimen" and f.attrs["format_version"] == 1
        assert f.attrs["content_hash"] == spec.content_hash()
        assert f.attrs["code_version"] == __version__ and f.attrs["seed"] == 5
        assert f["balls/positions"].shape == (spec.n_balls, 2)
        assert f["joints/pairs"].shape == (spec.n_bonds, 2)
        assert f["joints/bonded"].dtype == np.uint8
        assert set(f["joints/params"]) >= {"fj_emod", "fj_kratio", "fj_ten", "fj_coh", "fj_fa", "fj_fric", "fj_nr"}
        assert f["stats"].attrs["balls"] == spec.n_balls
        assert f["stats/radius_hist_counts"][()].sum() == spec.n_balls
        gen = json.loads(f["generator"].attrs["json"])
        assert gen["preset"] == "small" and gen["seed"] == 5
        meta = json.loads(f["meta_json"][()])
        assert meta["stats"]["bonds"] == spec.n_bonds


def test_other_parameters_on_a_loaded_specimen(spec, saved):
    before = saved.read_bytes()
    back = load_specimen(saved)
    sim = back.with_params(fj_emod="10GPa", fj_kratio=3, fj_ten="2MPa", fj_coh="5MPa").to_system()
    r = sim.balls.radius
    assert np.allclose(sim.fj.kn, 10e9 / (r[sim.fj.a] + r[sim.fj.b]))
    assert np.allclose(sim.fj.ks, sim.fj.kn / 3) and np.allclose(sim.fj.coh, 5e6)
    assert sim.fj.a.size == spec.n_bonds and np.all(sim.fj.bonded[:, :4] == 1)
    sim.add_wall((-1, spec.bounds()[1]), (1, spec.bounds()[1]), velocity=(0, 0.05))
    sim.run(50)
    assert np.isfinite(sim.balls.pos).all() and sim.n_cracks == 0
    assert saved.read_bytes() == before  # the file is untouched
    assert load_specimen(saved).content_hash() == spec.content_hash()


def test_failed_write_leaves_nothing(spec, tmp_path, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(sf, "_write_stats", boom)
    path = tmp_path / "x.h5"
    with pytest.raises(RuntimeError, match="disk full"):
        save_specimen(spec, path)
    assert list(tmp_path.iterdir()) == []
    path.write_bytes(b"old")  # an existing file survives a failed overwrite
    with pytest.raises(RuntimeError):
        save_specimen(spec, path)
    assert path.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["x.h5"]


def test_overwrite_replaces(spec, tmp_path):
    path = tmp_path / "x.h5"
    path.write_bytes(b"old")
    save_specimen(spec, path)
    assert load_specimen(path).content_hash() == spec.content_hash()
    assert [p.name for p in tmp_path.iterdir()] == ["x.h5"]


def test_bad_files(tmp_path, saved):
    with pytest.raises(ValueError, match="does not exist"):
        load_specimen(tmp_path / "none.h5")
    with pytest.raises(ValueError, match="not a file"):
        load_specimen(tmp_path)
    text = tmp_path / "notes.h5"
    text.write_text("not a specimen")
    with pytest.raises(ValueError, match="not a readable HDF5 file"):
        load_specimen(text)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.arange(3)
    with pytest.raises(ValueError, match="not a rockdem specimen"):
        load_specimen(other)
    damaged = tmp_path / "damaged.h5"
    damaged.write_bytes(saved.read_bytes())
    with h5py.File(damaged, "r+") as f:
        f["balls/radius"][0] *= 1.01
    with pytest.raises(ValueError, match="damaged"):
        load_specimen(damaged)
    with h5py.File(damaged, "r+") as f:
        del f["balls/radius"]
    with pytest.raises(ValueError, match="damaged"):
        load_specimen(damaged)
    with pytest.raises(ValueError, match="Specimen"):
        save_specimen({"positions": 1}, tmp_path / "y.h5")


def test_specimen_without_genesis_meta(tmp_path):
    spec = make_specimen("hex-lattice")
    spec.meta = {"kind": "hand-made", "note": np.float64(1.5), "ids": np.arange(3)}
    path = tmp_path / "hex.h5"
    save_specimen(spec, path)
    back = load_specimen(path)
    assert back.content_hash() == spec.content_hash()
    assert back.meta == {"kind": "hand-made", "note": 1.5, "ids": [0, 1, 2]}


def _system_state(sim):
    return {k: v for k, v in sim.state_dict().items()}


def test_into_system_is_to_system(spec, saved):
    """Moving a loaded specimen into its System (no second copy) gives the System to_system copies, bit for bit,
    before and after running; the moved specimen is emptied, the file and other specimens untouched."""
    mat = {"fj_emod": "10GPa", "fj_kratio": 3, "fj_ten": "2MPa", "fj_coh": "5MPa"}
    kept = load_specimen(saved).with_params(**mat)
    moved = load_specimen(saved).with_params(**mat)
    sims = [kept.to_system(), moved.into_system()]
    assert moved.positions is None and moved.fse is None and moved.fj_params is None
    assert kept.content_hash() == load_specimen(saved).with_params(**mat).content_hash()
    for step in (0, 200):
        for sim in sims:
            if step:
                sim.add_wall((-1, spec.bounds()[1]), (1, spec.bounds()[1]), velocity=(0, 0.05))
                sim.run(step)
        a, b = (_system_state(s) for s in sims)
        assert a.keys() == b.keys()
        for k in a:
            assert a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k]), k
    assert not np.shares_memory(sims[0].fj.fse, kept.fse)


def test_joints_installed_in_any_order_and_batches_are_the_same(spec):
    """Flat joints given unsorted, in two batches, or as (b, a) are the joints given sorted at once (the same
    slots and state); the installation gap is |x_b - x_a| - R_a - R_b."""
    from rockdem.engine import System

    pairs = spec.pairs
    mat = {k: v for k, v in spec.fj_params.items()}
    one = System(spec.positions, spec.radius, spec.density, lin_emod=spec.lin_emod, lin_kratio=spec.lin_kratio,
                 lin_fric=spec.lin_fric)  # fmt: skip
    one.add_flat_joints(pairs, **mat)
    two = System(spec.positions, spec.radius, spec.density, lin_emod=spec.lin_emod, lin_kratio=spec.lin_kratio,
                 lin_fric=spec.lin_fric)  # fmt: skip
    rng = np.random.default_rng(3)
    perm = rng.permutation(pairs.shape[0])
    half = perm.size // 2
    two.add_flat_joints(pairs[np.sort(perm[:half])], **{k: v[np.sort(perm[:half])] for k, v in mat.items()})
    two.add_flat_joints(pairs[perm[half:], ::-1], **{k: v[perm[half:]] for k, v in mat.items()})
    for name in one.fj._fields:
        x, y = getattr(one.fj, name), getattr(two.fj, name)
        assert x.dtype == y.dtype and np.array_equal(x, y), name
    for k in one.fj_params:
        assert np.array_equal(one.fj_params[k], two.fj_params[k]), k
    p, r, a, b = spec.positions, spec.radius, one.fj.a, one.fj.b
    assert np.array_equal(one.fj.gc0, np.linalg.norm(p[b] - p[a], axis=1) - r[a] - r[b])


def test_flat_joints_installed_with_a_saved_state(spec):
    """add_flat_joints(state=...) is the joints installed as new and their state written over afterwards (what
    Specimen.to_system did before), bit for bit: taken over (take_state), copied, in another order, or wider
    than fj_nr (the extra elements dropped); only for a System's first flat joints."""
    from rockdem.engine import System

    def system():
        return System(spec.positions, spec.radius, spec.density, lin_emod=spec.lin_emod,
                      lin_kratio=spec.lin_kratio, lin_fric=spec.lin_fric)  # fmt: skip

    rng = np.random.default_rng(7)
    k = spec.n_bonds
    state = {"gc0": spec.gc0 + 1e-6 * rng.random(k), "dth0": rng.normal(0.0, 1e-3, k),
             "bonded": (rng.random((k, 4)) < 0.7).astype(np.uint8), "fse": rng.normal(0.0, 1e3, (k, 4))}  # fmt: skip
    mat = {n: v for n, v in spec.fj_params.items()}
    for nr in (4, 3):
        p = {**mat, "fj_nr": nr}
        want = system()
        want.add_flat_joints(spec.pairs, **p)  # the joints as new, then their state written over
        want.fj.gc0[:] = state["gc0"]
        want.fj.dth0[:] = state["dth0"]
        want.fj.bonded[:] = state["bonded"][:, :nr]
        want.fj.fse[:] = state["fse"][:, :nr]
        taken = {n: v.copy() for n, v in state.items()}
        perm = rng.permutation(k)
        ways = {"copied": (spec.pairs, state, False, p), "taken": (spec.pairs, taken, True, p),
                "shuffled": (spec.pairs[perm][:, ::-1], {n: v[perm] for n, v in state.items()}, False,
                             {n: v[perm] if np.ndim(v) else v for n, v in p.items()})}  # fmt: skip
        for way, (pairs, st, take, params) in ways.items():
            got = system()
            got.add_flat_joints(pairs, state=st, take_state=take, **params)
            for name in want.fj._fields:
                x, y = getattr(want.fj, name), getattr(got.fj, name)
                assert x.dtype == y.dtype and np.array_equal(x, y), (nr, way, name)
            if way == "taken":
                assert np.shares_memory(got.fj.fse, taken["fse"]) == (nr == 4)  # (k, 4) is the System's layout
            else:
                assert not np.shares_memory(got.fj.fse, st["fse"])
    again = system()
    again.add_flat_joints(spec.pairs[:10], **{n: v[:10] for n, v in mat.items()})
    with pytest.raises(ValueError, match="first flat joints"):
        again.add_flat_joints(spec.pairs[10:], state={n: v[10:] for n, v in state.items()},
                              **{n: v[10:] for n, v in mat.items()})  # fmt: skip
