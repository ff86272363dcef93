"""A specimen: a bonded packing ready for laboratory tests.

Made by :mod:`rockdem.genesis`, saved and loaded by :mod:`rockdem.io.specimen_file`,
turned into a :class:`~rockdem.engine.System` by :meth:`Specimen.to_system`,
optionally with other flat-joint (or smooth-joint) parameters (one packing, many materials).
"""

import hashlib
from dataclasses import dataclass, field

import numpy as np

from . import heap
from .engine import System
from .model.params import FLAT_JOINT, SMOOTH_JOINT, compact, flat_joint_arrays, smooth_joint_arrays

SJ_STATE = ("pairs", "normal", "un", "ud", "fs", "bonded", "fracture")  # the smooth-joint arrays, besides params
FRACTURE_ARRAYS = ("segments", "dip", "set")


def _buffer(a):
    """The bytes of a C-contiguous array as a buffer (what ``a.tobytes()`` copies, without the copy)."""
    return memoryview(a.reshape(-1).view(np.uint8)) if a.size else b""


@dataclass
class Specimen:
    """Geometry and bonds of a specimen (SI units, unit thickness).

    Attributes:
        positions: (N, 2) ball centres [m].
        radius: (N,) [m].
        density: (N,) ball density [kg/m^3].
        theta: (N,) rotations [rad].
        phase: (N,) int phase index into ``phases``.
        pairs: (F, 2) flat-joint ball pairs (a < b), sorted.
        fj_params: {fj_* name: (F,) array} per-joint parameters (fj_fa in degrees).
        gc0: (F,) joint gaps at installation [m]; dth0: (F,) relative rotations at installation [rad].
        bonded: (F, R) uint8 element states; fse: (F, R) element shear forces [N]
            (the locked-in state after relaxation).
        lin_emod, lin_kratio, lin_fric: (N,) linear-contact parameters per ball.
        shape: "rectangle" (width x height) or "disk" (diameter = width = height).
        width, height: outer size [m].
        phases: list of dicts, one per phase (name and its parameters).
        meta: generator parameters, seed, statistics, code version.
        smooth_joints: {} or the smooth joints (docs/model.md 2.3): "pairs" (S, 2) int64 (a < b,
            sorted), "normal" (S, 2) unit joint normals (a's side to b's), "un", "ud" (S,) normal
            opening and dilation [m], "fs" (S,) shear force [N], "bonded" (S,) uint8,
            "fracture" (S,) int64 (the fracture each lies on, -1 none), "params" {sj_*: (S,)}.
        fractures: {} or the fracture network (rockdem.genesis.fractures): "segments" (M, 4)
            clipped ends [m], "dip" (M,) [deg], "set" (M,) int64 (-1 explicit), "params" {sj_*: (M,)}.
    """

    positions: np.ndarray
    radius: np.ndarray
    density: np.ndarray
    theta: np.ndarray
    phase: np.ndarray
    pairs: np.ndarray
    fj_params: dict
    gc0: np.ndarray
    dth0: np.ndarray
    bonded: np.ndarray
    fse: np.ndarray
    lin_emod: np.ndarray
    lin_kratio: np.ndarray
    lin_fric: np.ndarray
    shape: str = "rectangle"
    width: float = 0.0
    height: float = 0.0
    phases: list = field(default_factory=list)
    meta: dict = field(default_factory=dict)
    smooth_joints: dict = field(default_factory=dict)
    fractures: dict = field(default_factory=dict)

    @property
    def n_balls(self):
        return int(self.positions.shape[0])

    @property
    def n_bonds(self):
        return int(self.pairs.shape[0])

    @property
    def n_smooth(self):
        """Number of smooth joints."""
        return int(self.smooth_joints["pairs"].shape[0]) if self.smooth_joints else 0

    def bounds(self):
        """(xmin, ymin, xmax, ymax) of the ball outlines [m]."""
        p, r = self.positions, self.radius
        return (float((p[:, 0] - r).min()), float((p[:, 1] - r).min()), float((p[:, 0] + r).max()),
                float((p[:, 1] + r).max()))  # fmt: skip

    @classmethod
    def from_system(cls, sim, **kw):
        """Capture the balls, flat joints and smooth joints of a System (velocities are not kept)."""
        b, fj, sj = sim.balls, sim.fj, sim.sj
        keep = np.flatnonzero(fj.active)
        pairs = np.empty((keep.size, 2), np.int64)  # (no column_stack temporaries)
        pairs[:, 0] = fj.a[keep]
        pairs[:, 1] = fj.b[keep]
        if sj.a.size and "smooth_joints" not in kw:
            kw["smooth_joints"] = {
                "pairs": np.column_stack([sj.a, sj.b]), "normal": sj.normal.copy(), "un": sj.un.copy(),
                "ud": sj.ud.copy(), "fs": sj.fs.copy(), "bonded": sj.bonded.copy(), "fracture": sim.sj_tag.copy(),
                "params": {k: compact(np.array(v)) for k, v in sim.sj_params.items()},
            }  # fmt: skip
        return cls(
            positions=b.pos.copy(), radius=b.radius.copy(), density=sim.density.copy(), theta=b.theta.copy(),
            phase=kw.pop("phase", np.zeros(sim.n, np.int64)), pairs=pairs,
            fj_params={k: compact(v[keep]) for k, v in sim.fj_params.items()}, gc0=fj.gc0[keep],
            dth0=fj.dth0[keep], bonded=fj.bonded[keep], fse=fj.fse[keep],  # (fancy indexing copies)
            lin_emod=b.lin_emod.copy(), lin_kratio=b.lin_kratio.copy(), lin_fric=b.lin_fric.copy(), **kw,
        )  # fmt: skip

    def with_params(self, material=None, **overrides):
        """A copy whose flat joints take new parameters: a :class:`~rockdem.model.params.Material`
        and/or keyword values (scalars, unit text or per-joint arrays).

        Unknown names raise ValueError. Changing fj_emod or fj_kratio also sets the
        linear-contact modulus or ratio of every ball (docs/model.md 2.1 defaults);
        fj_fric sets the linear friction. Changing fj_nr resets the element
        state to all bonded with zero shear. sj_* names set the smooth joints' parameters
        (sj_bonded also their state: 1 bonds every smooth joint, 0 unbonds it); on a specimen
        without smooth joints they are checked and change nothing.
        """
        if material is not None and overrides:
            overrides = {**material, **overrides}
        elif material is not None:
            overrides = material
        sj_over = {k: v for k, v in overrides.items() if k in SMOOTH_JOINT}
        if sj_over:
            overrides = {k: v for k, v in overrides.items() if k not in SMOOTH_JOINT}
        p = flat_joint_arrays(overrides, self.n_bonds, require_all=False)
        new = dict(self.fj_params)  # arrays are replaced, never written in place
        new.update(p)
        out = Specimen(**{**self.__dict__, "fj_params": new, "meta": dict(self.meta)})
        if sj_over:
            ps = smooth_joint_arrays(sj_over, self.n_smooth, require_all=False)  # (checked even without joints)
            if self.n_smooth:
                sjd = {**self.smooth_joints, "params": {**self.smooth_joints["params"], **ps}}
                if "sj_bonded" in ps:
                    sjd["bonded"] = ps["sj_bonded"].astype(np.uint8)
                out.smooth_joints = sjd
        n = self.n_balls
        if "fj_emod" in overrides and np.ndim(overrides["fj_emod"]) == 0:
            out.lin_emod = np.full(n, p["fj_emod"][0]) if p["fj_emod"].size else out.lin_emod
        if "fj_kratio" in overrides and np.ndim(overrides["fj_kratio"]) == 0:
            out.lin_kratio = np.full(n, p["fj_kratio"][0]) if p["fj_kratio"].size else out.lin_kratio
        if "fj_fric" in overrides and np.ndim(overrides["fj_fric"]) == 0:
            out.lin_fric = np.full(n, p["fj_fric"][0]) if p["fj_fric"].size else out.lin_fric
        if "fj_nr" in p:
            nrmax = int(p["fj_nr"].max()) if self.n_bonds else 1
            out.bonded = (np.arange(nrmax)[None, :] < p["fj_nr"][:, None]).astype(np.uint8)
            out.fse = np.zeros(out.bonded.shape)
        return out

    def to_system(self, **system_kwargs):
        """A System with these balls and joints, in the saved (relaxed) state (the specimen keeps its arrays)."""
        return self._build_system(system_kwargs, move=False)

    def into_system(self, **system_kwargs):
        """:meth:`to_system` for a specimen that is not needed afterwards: the same System, but the joints'
        gaps, rotations, element states and shear forces move into it instead of being copied, and the
        specimen is emptied as it goes (its arrays become None: using it afterwards fails).

        A loaded specimen's arrays are then never held twice: about 190 bytes per ball of joint
        arrays less at the peak (docs/performance.md, "Scaling").
        """
        return self._build_system(system_kwargs, move=True)

    def _build_system(self, system_kwargs, move):
        sim = System(self.positions, self.radius, self.density, lin_emod=self.lin_emod, lin_kratio=self.lin_kratio,
                     lin_fric=self.lin_fric, **system_kwargs)  # fmt: skip
        sim.balls.theta[:] = self.theta
        pairs = self.pairs
        if move:  # the System holds copies of these (or shares them): drop the specimen's references
            for name in ("positions", "radius", "density", "theta", "lin_emod", "lin_kratio", "lin_fric", "pairs"):
                setattr(self, name, None)
        heap.give_back()  # what the balls' checks freed, before the joints come (rockdem.heap)
        state = {"gc0": self.gc0, "dth0": self.dth0, "bonded": self.bonded, "fse": self.fse}
        sim.add_flat_joints(pairs, state=state, take_state=move,  # moved: never allocated twice, never computed
                            **{k: v for k, v in self.fj_params.items() if k in FLAT_JOINT})  # fmt: skip
        del pairs, state
        if move:
            self.gc0 = self.dth0 = self.bonded = self.fse = None
        if self.n_smooth:
            d = self.smooth_joints
            sim.add_smooth_joints(d["pairs"], normal=d["normal"], tag=d["fracture"],
                                  **{k: v for k, v in d["params"].items() if k in SMOOTH_JOINT})  # fmt: skip
            sj = sim.sj  # pairs are sorted (a < b), as stored; the normals keep their saved orientation
            for name in ("un", "ud", "fs", "bonded"):
                getattr(sj, name)[:] = d[name]
        if move:
            self.fj_params, self.smooth_joints = None, None
        heap.give_back()
        return sim

    def content_hash(self):
        """sha256 of the geometry, bonds and parameters (hex)."""
        h = hashlib.sha256()
        for arr in (self.positions, self.radius, self.density, self.theta, self.phase, self.pairs, self.gc0,
                    self.dth0, self.bonded, self.fse, self.lin_emod, self.lin_kratio, self.lin_fric):  # fmt: skip
            a = np.ascontiguousarray(arr)
            h.update(str(a.dtype).encode() + str(a.shape).encode())
            h.update(_buffer(a))
        for k in sorted(self.fj_params):
            h.update(k.encode())
            h.update(_buffer(np.ascontiguousarray(self.fj_params[k])))
        h.update(f"{self.shape}:{float(self.width)!r}:{float(self.height)!r}".encode())
        for tag, group, names in (("smooth_joints", self.smooth_joints, SJ_STATE),
                                  ("fractures", self.fractures, FRACTURE_ARRAYS)):  # fmt: skip
            if group:  # (absent from the hash of a specimen without them: older hashes stay valid)
                h.update(tag.encode())
                for k in names:
                    a = np.ascontiguousarray(group[k])
                    h.update(k.encode() + str(a.dtype).encode() + str(a.shape).encode())
                    h.update(_buffer(a))
                for k in sorted(group["params"]):
                    h.update(k.encode())
                    h.update(_buffer(np.ascontiguousarray(group["params"][k])))
        return h.hexdigest()
