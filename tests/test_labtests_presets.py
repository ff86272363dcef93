"""Lab tests on genesis specimens (presets ``small`` and ``hex-lattice``, rockdem.genesis.presets).

Speeds as in test_labtests_compression (small specimens: quasi-static at larger
step strain rates; here checked directly by the rate check). One Numba thread.
"""

import numpy as np
import pytest

from rockdem.genesis import make_preset_specimen
from rockdem.labtests import compression_test

SQ3 = np.sqrt(3.0)


pytestmark = pytest.mark.usefixtures("one_thread")


def test_hex_lattice_preset_elastic_constants():
    """Circle E and nu of the hex-lattice preset within 2% of the lattice-spring values
    (K_n = E* t, K_s = K_n / kappa*: nu = (K_n - K_s)/(3 K_n + K_s), E = 2 sqrt(3) K_n (K_n + K_s)/(3 K_n + K_s))."""
    spec = make_preset_specimen("hex-lattice")
    job = compression_test(spec, speed="10mm/s", max_strain=5e-4, fj_ten="1GPa", fj_coh="1GPa")
    kn = float(spec.fj_params["fj_emod"][0])
    ks = kn / float(spec.fj_params["fj_kratio"][0])
    out = job.summary()
    assert out["young_circle_pa"] == pytest.approx(2 * SQ3 * kn * (kn + ks) / (3 * kn + ks), rel=0.02)
    assert out["poisson_circle"] == pytest.approx((kn - ks) / (3 * kn + ks), rel=0.02)
    assert out["poisson"] == pytest.approx(out["poisson_circle"], rel=0.05)  # side balls agree


def test_small_preset_ucs_stress_measures_and_rate_check():
    spec = make_preset_specimen("small")
    job = compression_test(spec, speed="10mm/s", check_rate=True)
    out = job.summary()
    assert abs(out["rate_change"]) < 0.02  # docs/model.md 7.5: half the rate, UCS within 2%
    s = job.main.series_arrays()
    p, c = s["stress_axial"], s["stress_circle_axial"]
    ip = int(np.argmax(p))
    # platen and circle agree while the damage is diffuse; near the peak it localises off-centre
    sel = (np.arange(p.size) <= ip) & (p >= 0.25 * p[ip]) & (p <= 0.8 * p[ip])
    assert sel.sum() > 50
    assert np.all(np.abs(c[sel] / p[sel] - 1) < 0.05)
    assert job.main.result["checks"]["max_energy_ratio_pre_peak"] < 0.01
    assert np.all(s["fragments"][s["cracks_total"] == 0] == 1)
