"""What a lab test does besides stepping: recorders with triggers, and stop rules.

The driver (:class:`rockdem.labtests.driver.LabTest`) runs the engine in chunks of
``sample_every`` steps and emits events; each attached recorder listens to some
events and, if it has a trigger, fires only when the trigger says so (as HOOMD-blue
attaches writers with a ``Periodic`` trigger). Events, in the order of one chunk:

- ``"start"``: once, before the first step;
- ``"sample"``: after each chunk (the :class:`Sampler` appends the row first);
- ``"peak"``: the test's stress reached a new maximum at this sample;
- ``"stop"``: a stop rule fired at this sample (the last one);
- ``"chunk"``: the end of the chunk (checkpoints, progress).

A recorder keeps whatever it needs between calls in :meth:`Recorder.state`, which
goes into the checkpoint, so a resumed test continues bit-identically.
"""

import math

import numpy as np

from ..analysis.fragments import fragments
from ..kernels.components import joined
from ..measure.sample import sample_sums
from ..measure.strain import CircleStrain, SideStrain
from ..state import MODE_SHEAR, MODE_TENSION, SIM_DT

# stop reasons (TestRecord.state["stop_reason"])
POST_PEAK, SPLIT, MAX_STRAIN, MAX_STEPS, BLOW_UP = "post_peak", "split", "max_strain", "max_steps", "blow_up"
BRIDGED = "bridged"  # the split rule's second form (:func:`bridged`)
# bridged: a modelling choice (docs/labtests.md, stop rules): at BRIDGE_STRAIN x the strain at the peak an intact
# specimen would carry that many times its peak; one carrying at most BRIDGE_FRACTION of it is broken across
BRIDGE_STRAIN, BRIDGE_FRACTION = 2.0, 0.1
# warning kinds
QUASI_STATIC = "quasi_static"


class Periodic:
    """Fires when the step count passes a multiple of ``period`` (since the previous sample); 0: never."""

    def __init__(self, period):
        self.period = int(period)

    def __call__(self, test):
        if self.period <= 0:
            return False
        steps = test.series["step"]
        prev = steps[-2] if len(steps) > 1 else -1
        return steps[-1] // self.period > prev // self.period


class Recorder:
    """Base class: ``events`` it listens to, an optional ``trigger(test) -> bool``, ``fire(test, event)``."""

    name = "recorder"
    events = ("sample",)
    trigger = None

    def fire(self, test, event):
        raise NotImplementedError

    def state(self):
        """JSON-ready state for a checkpoint."""
        return {}

    def restore(self, state):
        pass


class Sampler(Recorder):
    """Measures one row of the series at the start and after each chunk.

    Common columns (all tests): step, time, dt, the circle's stress, strain and strain
    rate tensors, the side-ball lateral strain, crack counts by mode, fragments,
    bonded elements, kinetic and strain energy and their ratio; then the test's own
    columns (``test.measure(row)``).
    """

    name = "sampler"
    events = ("start", "sample")

    def __init__(self, test):
        g = test.geom
        self.circle = CircleStrain(g["pos0"], g["center"], g["circle_radius"], ids=g["circle_ids"])
        self.side = SideStrain(g["pos0"], g["left_ids"], g["right_ids"])
        self.crack_seen = 0
        self.by_mode = [0, 0]
        self.fragments = 1
        self.labels = None  # fragment id per ball, as last counted
        self.fragments_at = -1  # crack count at which fragments were last counted
        self.joined = None  # the joints with a bonded element (kernels.components.joined) when last counted

    def fire(self, test, event):
        sim, g = test.sim, test.geom
        b = sim.balls
        row = {"step": sim.step, "time": sim.time, "dt": float(sim.sim[SIM_DT])}
        se, row["circle_stress"], bonds_intact = sample_sums(sim, g["center"], g["circle_radius"])
        row["circle_strain"] = self.circle.strain(b.pos)
        row["circle_strain_rate"] = self.circle.rate(b.pos, b.vel)
        row["side_strain_xx"] = self.side.strain(b.pos)
        n = sim.n_cracks
        if n > self.crack_seen:  # only the records added since the last sample are read
            modes = sim.cracks_since(self.crack_seen)["mode"]
            self.by_mode[0] += int(np.count_nonzero(modes == MODE_TENSION))
            self.by_mode[1] += int(np.count_nonzero(modes == MODE_SHEAR))
            self.crack_seen = n
        row["cracks_tension"], row["cracks_shear"] = self.by_mode
        row["cracks_total"] = n
        if n != self.fragments_at:
            # the fragments change only when a joint loses its last bonded element: count again only then
            keep = joined(sim.fj.bonded)
            if self.joined is None or not np.array_equal(keep, self.joined):
                fr = fragments(sim.n, sim.fj.a, sim.fj.b, keep, g["eligible"])
                self.fragments, self.labels, self.joined = fr.count, fr.labels, keep
            self.fragments_at = n
        row["fragments"] = self.fragments
        row["bonds_intact"] = bonds_intact
        ke = sim.kinetic_energy()
        row["kinetic_energy"] = ke
        row["strain_energy"] = se
        row["energy_ratio"] = ke / se if se > 0 else math.nan
        test.measure(row)
        test.append(row)

    def state(self):
        return {"crack_seen": self.crack_seen, "by_mode": list(self.by_mode), "fragments": self.fragments,
                "fragments_at": self.fragments_at}  # fmt: skip

    def restore(self, state):
        self.crack_seen = int(state["crack_seen"])
        self.by_mode = [int(v) for v in state["by_mode"]]
        self.fragments = int(state["fragments"])
        self.fragments_at = -1  # the labels are not saved: count again at the next sample (same bonds, same result)
        self.joined = None


class Snapshot(Recorder):
    """Keeps the full state (positions, bonds, contact forces) under ``label`` (a text, or a function of the step)."""

    name = "snapshot"

    def __init__(self, label, events, trigger=None):
        self.label = label
        self.events = events
        self.trigger = trigger

    def fire(self, test, event):
        label = self.label(test.sim.step) if callable(self.label) else self.label
        test.take_snapshot(label)


def periodic_label(step):
    return f"step_{step:09d}"


class QuasiStaticWarning(Recorder):
    """Warns (once per test) when the step strain rate exceeds the quasi-static limit (docs/model.md 7.5)."""

    name = "quasi_static_warning"
    events = ("start", "sample")

    def __init__(self, limit):
        self.limit = float(limit)
        self.warned = False

    def fire(self, test, event):
        rate = test.last("step_strain_rate")
        if self.warned or not rate > self.limit:
            return
        self.warned = True
        hint = ""
        if event == "start":
            hint = f" (lower the speed below {test.params['speed'] * self.limit / rate:.3g} m/s)"
        test.warn(QUASI_STATIC, f"step strain rate {rate:.3g} is above the quasi-static limit {self.limit:.3g}{hint}")

    def state(self):
        return {"warned": self.warned}

    def restore(self, state):
        self.warned = bool(state["warned"])


class Checkpointer(Recorder):
    """Calls ``write()`` every ``every`` steps while the test runs (the job writes the run file)."""

    name = "checkpointer"
    events = ("chunk",)

    def __init__(self, every, write):
        self.trigger = Periodic(every)
        self.write = write

    def fire(self, test, event):
        if not test.state.stopped:
            self.write()


class Progress(Recorder):
    """Calls ``report(test.progress_info())`` at the end of every chunk."""

    name = "progress"
    events = ("chunk",)

    def __init__(self, report):
        self.report = report

    def fire(self, test, event):
        self.report(test.progress_info())


# ---------------------------------------------------------------- stop rules
def post_peak(test, fraction):
    """The stress fell to ``fraction`` x peak after the peak, once the specimen can soften (``test.can_soften()``:
    it has cracked; a Brazilian disk: its centre has cracked).

    An intact bonded specimen cannot soften, so start-up oscillations cannot stop a test.
    """
    st, s = test.state, test.last("stress_axial")
    i = len(test.series["step"]) - 1
    return test.can_soften() and st.peak > 0 and i > st.peak_sample and s <= fraction * st.peak


def split(test):
    """No fragment holds balls of both grips (tension): the specimen is in two across its gauge length."""
    labels = test.fragment_labels()
    g = test.geom
    if labels is None or "grip_top" not in g:
        return False
    top = set(labels[g["grip_top"]].tolist()) - {-1}
    bottom = set(labels[g["grip_bottom"]].tolist()) - {-1}
    return test.state.peak > 0 and top.isdisjoint(bottom)


def bridged(test):
    """Broken across but for a bridge (tension): at least BRIDGE_STRAIN x the strain at the peak, and the stress
    (circle and grips alike) at most BRIDGE_FRACTION x the peak, once the specimen has cracked.

    A crack across the gauge length whose branches overlap, or that runs round a ball, can leave a chain of
    balls still bonded from grip to grip: :func:`split` never holds, while the chain carries a few percent of
    the peak over any strain (resolution study, docs/genesis.md).
    """
    st = test.state
    if st.peak <= 0 or test.last("cracks_total") <= 0:
        return False
    i = len(test.series["step"]) - 1
    e_peak = test.series["strain_axial"][st.peak_sample]
    if i <= st.peak_sample or e_peak <= 0 or test.last("strain_axial") < BRIDGE_STRAIN * e_peak:
        return False
    return max(test.last("stress_axial"), test.last("stress_grip")) <= BRIDGE_FRACTION * st.peak


def stop_reason(test):
    """The first stop rule that holds at the last sample, or ''.

    The test's stop rule (``test.stop_rule()``: post_peak, or split for a tension test by
    default; the split rule stops a bridged specimen too), then the maximum strain and the maximum steps.
    """
    p = test.params
    rule = test.stop_rule()
    if rule == POST_PEAK and post_peak(test, p["stop_fraction"]):
        return POST_PEAK
    if rule == SPLIT and split(test):
        return SPLIT
    if rule == SPLIT and bridged(test):
        return BRIDGED
    if test.last("strain_axial") >= p["max_strain"]:
        return MAX_STRAIN
    if p["max_steps"] and test.sim.step >= p["max_steps"]:
        return MAX_STEPS
    return ""
