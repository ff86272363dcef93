"""The Python API's common path from one import: specimen, test, properties, DataFrame, Figure."""

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.figure import Figure

import rockdem as rd

pytestmark = pytest.mark.usefixtures("one_thread")
FAST = dict(speed="50mm/s", max_strain=0.003, sample_every=50)  # about the API, not the mechanics


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    spec = rd.make_specimen("small", seed=1)
    return rd.compression_test(spec, fj_coh="10MPa", out=tmp_path_factory.mktemp("api") / "ucs.h5", **FAST)


def test_the_common_path_gives_properties_a_dataframe_and_figures(job, tmp_path):
    props = job.properties()
    assert isinstance(props, dict) and props == job.summary()
    assert props["ucs_pa"] > 1e6 and props["young_pa"] > 1e9 and props["steps"] > 0
    assert job.main.sim.fj_params["fj_coh"][0] == 10e6  # the unit text was read
    fig = rd.plot.stress_strain(job)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "axial strain [%]" and "MPa" in ax.get_ylabel()
    (curve,) = [ln for ln in ax.lines if ln.get_label() == "stress"]
    y = curve.get_ydata()
    assert np.isclose(np.max(y), props["ucs_pa"] / 1e6, rtol=1e-9)  # the curve is the run's, in MPa
    fig.savefig(tmp_path / "ss.png")
    assert (tmp_path / "ss.png").read_bytes()[:4] == b"\x89PNG"
    for colour in ("cracks", "fragment", "radius"):
        assert isinstance(rd.plot.specimen(job, colour=colour), Figure)
    assert isinstance(rd.plot.rosette(job), Figure) and isinstance(rd.plot.principal_stress(job), Figure)
    with pytest.raises(ValueError, match="colour"):
        rd.plot.specimen(job, colour="rainbow")


def test_dataframe_has_one_row_of_the_properties(job):
    pytest.importorskip("pandas")
    df = job.to_dataframe()
    assert list(df.index) == [0] and df.loc[0, "test"] == "ucs"
    assert df.loc[0, "ucs_pa"] == job.properties()["ucs_pa"]


def test_a_run_file_gives_the_same_properties_and_figures(job):
    done = rd.load_job(job.path)
    assert done.properties() == job.properties()
    def curve(fig):
        return [ln for ln in fig.axes[0].lines if ln.get_label() == "stress"][0].get_ydata()

    np.testing.assert_array_equal(curve(rd.plot.stress_strain(job.path)), curve(rd.plot.stress_strain(done)))
    with pytest.raises(TypeError):
        rd.plot.stress_strain(42)


def test_import_rockdem_stays_light():
    code = ("import sys, rockdem; heavy = ('matplotlib', 'pandas', 'h5py', 'rockdem.labtests', 'rockdem.plot.report'); "
            "print(sorted(m for m in heavy if m in sys.modules)); "
            "rockdem.compression_test, rockdem.plot; print(sorted(m for m in heavy if m in sys.modules))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "[]"  # the import alone: the engine only
    assert out[1] == "['h5py', 'rockdem.labtests']"  # a test loads the run-file code; no plotting until a figure
    assert "make_specimen" in dir(rd)
    with pytest.raises(AttributeError):
        rd.no_such_thing  # noqa: B018
