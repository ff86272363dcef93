"""NUMBA_DISABLE_JIT=1 runs the kernels as plain Python (rockdem.kernels.jit): a small physics test must pass so.

The environment variable must be set before Numba is imported, hence a subprocess.
"""

import os
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).parent

CHECK = """
import numba, numpy as np
assert numba.config.DISABLE_JIT
from rockdem.kernels import forces
assert not hasattr(forces.flat_joint_forces, "py_func"), "kernels must be plain functions here"
"""


def test_small_tests_pass_without_jit():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    r = subprocess.run([sys.executable, "-c", CHECK], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    cmd = [
        sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
        "tests/test_two_balls.py::test_tensile_strength_to_1e9[4-1.0-0.001-0.0006]",
        "tests/test_two_balls.py::test_shear_strength_coulomb_to_1e9[-6000000.0-35.0]",
        "tests/test_bending.py::test_bending_stiffness_while_bonded[-1-4-1.0-30.0]",
        "tests/test_after_break.py::test_no_tension_then_deleted_then_linear_contact",
        "tests/test_kernels_reference.py::test_flat_joint_forces[1]",
    ]  # fmt: skip
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600, cwd=TESTS.parent)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-4000:]
    assert "5 passed" in r.stdout, r.stdout[-4000:]
