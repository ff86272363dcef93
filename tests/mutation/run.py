"""Mutation check: apply each deliberate bug of tests/mutation/mutations.py to a copy of the
repository and check that its tests fail.

    python tests/mutation/run.py                 # every mutation; exit 1 if any survives
    python tests/mutation/run.py --only young-secant window-widened
    python tests/mutation/run.py --list
    python tests/mutation/run.py --tests-from REV   # the test suite of git revision REV (tests/ only)
    python tests/mutation/run.py --whole-files      # run whole test files, not the listed node ids

How: the repository (src, tests, docs, pyproject.toml, README.md) is copied once to a
temporary folder; the listed tests of every mutation are first run on the clean copy (they
must pass; this also fills a warm Numba cache). Then, for each mutation, its edits are
applied (each ``old`` text must occur exactly once), its tests run with ``pytest -x``, and
the files are restored (with their timestamps). Numba caches compiled kernels and does not
notice edits to inlined callees, so a mutation that edits a file holding kernels runs with
a fresh, empty ``NUMBA_CACHE_DIR`` (every kernel compiled from the mutated source; the copy's
``__pycache__`` kernel files are removed first); the others share the clean copy's cache.

A mutation is *caught* when pytest reports failed tests (exit code 1); a pass (0) is a
*survivor*; any other exit code (collection error, time-out) is an *error*. The script
exits 0 only if every mutation is caught. Exit 2: bad input or a failing baseline.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

from mutations import MUTATIONS  # noqa: E402

COPY = ("src", "tests", "docs", "benchmarks", "pyproject.toml", "README.md")
IGNORE = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "*.pyc", ".pytest_cache", "*.egg-info")
KERNEL = re.compile(r"@(njit|pjit)\b|numba\.")


def check_edits(root, m):
    """Problems of mutation ``m`` against the sources under ``root`` (empty: it applies)."""
    out = []
    for f, old, new in m.edits:
        p = root / f
        if not f.startswith("src/"):
            out.append(f"{m.name}: {f}: a mutation edits the package (src/), not the tests")
        if not p.is_file():
            out.append(f"{m.name}: no file {f}")
            continue
        n = p.read_text().count(old)
        if n != 1:
            out.append(f"{m.name}: {f}: the text to replace occurs {n} times (needs exactly 1): {old!r}")
        if old == new:
            out.append(f"{m.name}: {f}: the replacement equals the original")
    for t in m.tests:
        path, *name = t.split("::")
        if not (root / path).is_file():
            out.append(f"{m.name}: no test file {path}")
        elif name and f"def {name[-1].split('[')[0]}(" not in (root / path).read_text():
            out.append(f"{m.name}: no test {name[-1]} in {path}")
    return out


def needs_fresh_cache(root, m):
    """True when an edited file holds Numba kernels (or is one of the kernels)."""
    return any(f.startswith("src/rockdem/kernels/") or KERNEL.search((root / f).read_text()) for f, _, _ in m.edits)


def clean_kernel_caches(root):
    for p in (root / "src").rglob("*"):
        if p.suffix in (".nbi", ".nbc"):
            p.unlink()


def pytest(root, tests, cache, timeout, whole_files):
    """Run ``tests`` in the copy ``root``; returns (exit code, seconds, last lines of output)."""
    if whole_files:
        tests = sorted({t.split("::")[0] for t in tests})
    env = {**os.environ, "PYTHONPATH": str(root / "src"), "NUMBA_CACHE_DIR": str(cache), "PYTHONDONTWRITEBYTECODE": "1"}
    env.pop("NUMBA_DISABLE_JIT", None)
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-o", "addopts=", *tests]
    t0 = time.perf_counter()
    try:
        r = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True, timeout=timeout)
        rc, text = r.returncode, r.stdout + r.stderr
    except subprocess.TimeoutExpired as exc:
        rc, text = 124, f"timed out after {timeout} s\n{exc.stdout or ''}"
    lines = [ln for ln in text.splitlines() if ln.strip()]
    return rc, time.perf_counter() - t0, "\n".join(lines[-6:])


def make_copy(dest, tests_from):
    for name in COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=IGNORE)
        elif src.is_file():
            shutil.copy2(src, dest / name)
    if tests_from:
        shutil.rmtree(dest / "tests")
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", tests_from, "tests"], capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", str(dest)], input=tar.stdout, check=True)
        shutil.copytree(HERE, dest / "tests" / "mutation", ignore=IGNORE, dirs_exist_ok=True)
    clean_kernel_caches(dest)
    # the copy's rockdem must be the one imported
    r = subprocess.run([sys.executable, "-c", "import rockdem; print(rockdem.__file__)"], cwd=dest,
                       env={**os.environ, "PYTHONPATH": str(dest / "src")}, capture_output=True, text=True)  # fmt: skip
    if not r.stdout.strip().startswith(str(dest)):
        raise SystemExit(f"error: the copy imports rockdem from {r.stdout.strip() or r.stderr.strip()}")


def existing_tests(root, tests):
    """The node ids among ``tests`` whose file exists in the copy (an older suite lacks some)."""
    return [t for t in tests if (root / t.split("::")[0]).is_file()]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutations")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--tests-from", metavar="REV", help="use the tests/ of git revision REV (e.g. to measure an "
                    "older suite; implies --whole-files)")  # fmt: skip
    ap.add_argument("--whole-files", action="store_true", help="run the listed tests' whole files")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per pytest run (default 900)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary copy (its path is printed)")
    ap.add_argument("-v", "--verbose", action="store_true", help="print the failing test of every caught mutation")
    a = ap.parse_args(argv)

    muts = MUTATIONS
    if a.only:
        unknown = sorted(set(a.only) - {m.name for m in MUTATIONS})
        if unknown:
            print(f"error: unknown mutation(s) {', '.join(unknown)}; see --list", file=sys.stderr)
            return 2
        muts = [m for m in MUTATIONS if m.name in a.only]
    if a.list:
        for m in muts:
            files = ", ".join(sorted({f for f, _, _ in m.edits}))
            print(f"{m.name:34s} {files}: {m.why}")
        return 0
    whole = a.whole_files or bool(a.tests_from)
    problems = [p for m in muts for p in check_edits(ROOT, m)]
    if problems:
        print("error: the mutation list does not apply:\n  " + "\n  ".join(problems), file=sys.stderr)
        return 2

    t_start = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="rockdem-mutation-"))
    root = tmp / "repo"
    root.mkdir()
    try:
        make_copy(root, a.tests_from)
        warm = tmp / "numba-cache-clean"
        union = existing_tests(root, sorted({t for m in muts for t in m.tests}))
        rc, sec, tail = pytest(root, union, warm, a.timeout * 2, whole)
        print(f"baseline: {len(union)} test selections on the clean copy: exit {rc} in {sec:.0f} s", flush=True)
        if rc != 0:
            print(f"error: the listed tests fail without any mutation:\n{tail}", file=sys.stderr)
            return 2
        results = []
        for i, m in enumerate(muts, 1):
            tests = existing_tests(root, m.tests)
            saved = {f for f, _, _ in m.edits}
            for f, old, new in m.edits:
                p = root / f
                p.write_text(p.read_text().replace(old, new, 1))
            fresh = needs_fresh_cache(root, m)
            if fresh:
                clean_kernel_caches(root)
                cache = Path(tempfile.mkdtemp(prefix="numba-", dir=tmp))
            else:
                cache = warm
            if tests:
                rc, sec, tail = pytest(root, tests, cache, a.timeout, whole)
            else:
                rc, sec, tail = 0, 0.0, "no test of this mutation exists in this suite"
            for f in saved:  # restore the clean file and its timestamp (the warm cache stays valid)
                shutil.copy2(ROOT / f, root / f)
            if fresh:
                shutil.rmtree(cache, ignore_errors=True)
            verdict = {0: "NOT CAUGHT", 1: "caught"}.get(rc, f"error (exit {rc})")
            results.append((m, verdict, sec, tail))
            fresh_note = "(fresh cache) " if fresh else ""
            print(f"[{i:2d}/{len(muts)}] {verdict:12s} {sec:6.0f} s {fresh_note}{m.name}: {m.why}", flush=True)
            if rc != 1:
                print("        " + tail.replace("\n", "\n        "), flush=True)
            elif a.verbose:
                failed = [ln for ln in tail.splitlines() if ln.startswith(("FAILED", "ERROR"))]
                print("        " + "\n        ".join(failed or tail.splitlines()[-1:]), flush=True)
        caught = sum(v == "caught" for _, v, _, _ in results)
        total = time.perf_counter() - t_start
        print(f"\n{caught} of {len(results)} mutations caught in {total:.0f} s "
              f"({os.cpu_count()} cores, load {os.getloadavg()[0]:.1f})")  # fmt: skip
        for m, v, _, _ in results:
            if v != "caught":
                print(f"  {v}: {m.name} ({', '.join(sorted({f for f, _, _ in m.edits}))})")
        return 0 if caught == len(results) else 1
    finally:
        if a.keep:
            print(f"copy kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
