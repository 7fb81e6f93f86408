"""Mutation check: small physics errors planted in either model must make the suite fail.

Not a test module (pytest collects ``test_*.py`` only); run it by hand or in CI::

    python3 tests/mutation_check.py            # all mutants, a table at the end
    python3 tests/mutation_check.py R-Ip F-kz  # some of them

Each mutant runs in its own Python process: the planted error is applied at run time by
monkeypatching one model (``reduced/`` or ``fem/``, never both, never the tests or the
exact references), then the tests that should notice are run with ``pytest -x``.  A
mutant is *killed* when pytest reports a failure (exit code 1); it *survives* when they
all pass.  Before the mutants, the same test selections run unmutated and must pass,
so a kill means the planted error, not a broken suite.  The script exits 0 only if
the baseline passes and every mutant is killed.  Measured output: docs/testing.md.

Kinds of mutation:

* **case** - the model is built from a perturbed copy of the case (material constant,
  hub inertia, bearing stiffness, foot position) while the test's own references use
  the true case;
* **code** - a term is scaled inside the model: the spin speed the model uses, the disk's
  Coriolis (gyroscopic) matrix, its membrane prestress stiffness.
"""
from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


# -- the mutations (each applied in the child process) --------------------------------------------------
def _case_mutant(model: str, overrides):
    """Build ``model`` from ``case.with_overrides(overrides(case))``; the caller's case is untouched."""
    def apply():
        import importlib
        pkg, mod = importlib.import_module("diskxval." + model), importlib.import_module(f"diskxval.{model}.model")
        orig = mod.build

        def build(case, system, *args, **kw):
            return orig(case.with_overrides(overrides(case)), system, *args, **kw)
        mod.build = pkg.build = build  # compare.models and the tests call <model>.build at run time
    return apply


def _reduced_speed():
    import diskxval.reduced.model as mod
    mod._rpm = lambda s: 1.02 * float(s)  # every omega the reduced model forms is 2 % high


def _reduced_disk_blocks(change):
    def apply():
        import diskxval.reduced.assemble as asm
        orig = asm.build_disk
        asm.build_disk = lambda *a, **k: change(orig(*a, **k))
    return apply


def _fem_speed():
    import diskxval.fem.eigen
    from diskxval import fem
    import diskxval.fem.model
    from diskxval import fem
    orig_m, orig_r = fem.model.FEModel.matrices, fem.eigen.RestBasis.solve
    fem.model.FEModel.matrices = lambda self, speed_rpm=0.0: orig_m(self, 1.02 * speed_rpm)
    fem.eigen.RestBasis.solve = lambda self, omega, k, damped=True: orig_r(self, 1.02 * omega, k, damped)


def _fem_disk_property(name: str, factor: float):
    def apply():
        import diskxval.fem.disk
        from diskxval import fem
        import diskxval.fem.model
        from diskxval import fem
        base = fem.disk.DiskPart
        prop = getattr(base, name)
        mutant = type("MutantDiskPart", (base,), {name: property(lambda self: factor * prop.fget(self))})
        fem.model.DiskPart = mutant
    return apply


def _scaled(field: str, factor: float):
    section, key = field.split(".")
    return lambda case: [f"{field}={getattr(getattr(case, section), key) * factor!r}"]


def _shifted(field: str, delta: float):
    section, key = field.split(".")
    return lambda case: [f"{field}={getattr(getattr(case, section), key) + delta!r}"]


T = "tests/"
#: name, model, what is planted, how, tests that must notice (pytest arguments)
MUTANTS = [
    ("R-E", "reduced", "disk E x 1.02 (material)", _case_mutant("reduced", _scaled("disk.E", 1.02)),
     [T + "test_reduced_disk.py", "-k", "bessel"]),
    ("R-It", "reduced", "hub I_t x 1.05 (hub inertia)", _case_mutant("reduced", _scaled("rotor.It", 1.05)),
     [T + "test_reduced_rotor.py", "-k", "rigid"]),
    ("R-Ip", "reduced", "hub I_p x 1.05 (hub inertia)", _case_mutant("reduced", _scaled("rotor.Ip", 1.05)),
     [T + "test_reduced_rotor.py", "-k", "rigid"]),
    ("R-ktheta", "reduced", "bearing k_theta x 1.05", _case_mutant("reduced", _scaled("rotor.ktheta", 1.05)),
     [T + "test_reduced_rotor.py", "-k", "rigid"]),
    ("R-foot", "reduced", "foot position xi + 2 mm", _case_mutant("reduced", _shifted("joint.xi", 2e-3)),
     [T + "test_reduced_rotor.py", "-k", "pivot"]),
    ("R-speed", "reduced", "spin speed x 1.02", _reduced_speed,
     [T + "test_compare_paper.py", "-k", "campbell"]),
    ("R-coriolis", "reduced", "disk gyroscopic (Coriolis) matrix G1 x 1.05",
     _reduced_disk_blocks(lambda db: dataclasses.replace(db, G1=1.05 * db.G1)),
     [T + "test_compare_paper.py", "-k", "campbell"]),
    ("R-prestress", "reduced", "membrane prestress stiffness x 1.1",
     _reduced_disk_blocks(lambda db: dataclasses.replace(db, K2=db.K2 + 0.1 * db.K2_stress,
                                                         K2_stress=1.1 * db.K2_stress)),
     [T + "test_at_speed.py", "-k", "agree"]),
    ("F-E", "fem", "disk E x 1.02 (material)", _case_mutant("fem", _scaled("disk.E", 1.02)),
     [T + "test_compare_paper.py", "-k", "table3a"]),
    ("F-Ip", "fem", "hub I_p x 1.05 (hub inertia)", _case_mutant("fem", _scaled("rotor.Ip", 1.05)),
     [T + "test_fem_physics.py", "-k", "stiff_disk"]),
    ("F-kz", "fem", "bearing k_z x 1.05", _case_mutant("fem", _scaled("rotor.kz", 1.05)),
     [T + "test_fem_physics.py", "-k", "stiff_disk"]),
    ("F-foot", "fem", "foot position xi + 2 mm", _case_mutant("fem", _shifted("joint.xi", 2e-3)),
     [T + "test_fem_physics.py", "-k", "pivot"]),
    ("F-speed", "fem", "spin speed x 1.02", _fem_speed,
     [T + "test_fem_physics.py", "-k", "stiff_disk or eulerian"]),
    ("F-coriolis", "fem", "disk gyroscopic (Coriolis) matrix A x 1.05", _fem_disk_property("A", 1.05),
     [T + "test_fem_physics.py", "-k", "eulerian"]),
    ("F-prestress", "fem", "membrane prestress stiffness S x 1.1", _fem_disk_property("S", 1.1),
     [T + "test_at_speed.py", "-k", "agree"]),
]
BY_NAME = {m[0]: m for m in MUTANTS}
PYTEST = ["-x", "-q", "-p", "no:cacheprovider", "--no-header", "-rf"]


def _child(name: str) -> int:
    """In the child process: plant mutant ``name`` (or nothing for ``baseline``) and run its tests."""
    import pytest
    if name.startswith("baseline:"):
        args = BY_NAME[name.split(":", 1)[1]][4]
    else:
        _, _, _, apply, args = BY_NAME[name]
        apply()
    return pytest.main(PYTEST + list(args))


def _run(name: str) -> tuple:
    t0 = time.perf_counter()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests"), os.environ.get("PYTHONPATH", "")]))
    res = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", name], cwd=ROOT,
                         capture_output=True, text=True, env=env)
    failed = re.findall(r"^FAILED (\S+)", res.stdout, flags=re.M)
    return res.returncode, failed, time.perf_counter() - t0, res.stdout + res.stderr


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--child"]:
        return _child(argv[1])
    names = argv or [m[0] for m in MUTANTS]
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        print(f"unknown mutant(s) {', '.join(unknown)}: expected some of {', '.join(BY_NAME)}", file=sys.stderr)
        return 2
    selections = {tuple(BY_NAME[n][4]): n for n in names}
    print(f"baseline: {len(selections)} test selections, unmutated")
    baseline_ok = True
    for args, n in selections.items():
        code, failed, secs, out = _run(f"baseline:{n}")
        print(f"  {' '.join(args):<60} exit {code}  {secs:5.1f} s")
        if code != 0:
            baseline_ok = False
            print(out[-3000:])
    ok = baseline_ok
    rows = []
    for n in names:
        _, model, what, _, args = BY_NAME[n]
        code, failed, secs, out = _run(n)
        verdict = "killed" if code == 1 else ("SURVIVED" if code == 0 else f"ERROR (exit {code})")
        ok &= code == 1
        rows.append((n, model, what, " ".join(args).replace("tests/", ""), verdict,
                     failed[0].split("::")[-1] if failed else "-", secs))
        if code not in (0, 1):
            print(out[-3000:])
    w = [max(len(str(r[k])) for r in rows + [("mutant", "model", "planted error", "tests run", "verdict",
                                               "first failing test", 0)]) for k in range(6)]
    head = ("mutant", "model", "planted error", "tests run", "verdict", "first failing test")
    print("\n" + "  ".join(h.ljust(w[k]) for k, h in enumerate(head)) + "  time [s]")
    print("  ".join("-" * x for x in w) + "  --------")
    for r in rows:
        print("  ".join(str(r[k]).ljust(w[k]) for k in range(6)) + f"  {r[6]:8.1f}")
    killed = sum(r[4] == "killed" for r in rows)
    print(f"\n{killed} of {len(rows)} mutants killed; unmutated baseline {'passed' if baseline_ok else 'FAILED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
