"""Wall time of ``diskxval validate`` on the paper case, step by step, against issue 25's targets.

Targets (a quiet 2-core machine): <= 45 s with ``--jobs 1`` and <= 30 s with ``--jobs 2``; before issue 25 the
paper case took 59-65 s and 41 s (with fewer steps: no frf, no animations). The measured tables, with the old tree
run on the same machine: docs/validate.md, Benchmark.

Run: ``python benchmarks/bench_validate.py [--jobs N] [--case NAME] [--steps A,B]``; prints one row per step: wall
seconds and, with ``--jobs 1``, the CPU seconds of the thread that ran the step (what a step costs, less sensitive
to the machine's other load and to the step on the other lane; the threads a step starts -- software GL's
renderers, the PNG writer, solve threads on a machine with more cores -- are not counted there, but in the CPU
of all processes below).

Compare trees installed the same way (session 16 ran both as wheels, as ``pip install .`` installs them; an
editable tree imported validate's modules within 0.1 s of CPU of the same tree's wheel).
"""
import argparse
import os
import platform
import resource
import tempfile
import time
from pathlib import Path

from diskxval.workflows.process_setup import configure_process
from diskxval.workflows import validate
from diskxval.workflows.validate import run_validate
from diskxval.case import load_case


def machine() -> str:
    """CPU model, logical cores and load average: a timing means nothing without the machine it ran on."""
    model = platform.processor() or platform.machine()
    try:
        model = next(line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                     if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = " ".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    return f"{model}, {os.cpu_count()} logical cores, Python {platform.python_version()}, load average {load}"


def count_step_cpu(cpu: dict) -> None:
    """Wrap each validate step to add the CPU seconds of the thread running it to ``cpu``: on a loaded machine
    the wall time of a step mostly measures the other jobs (and the step on the other lane), its CPU time what
    the step costs."""
    for name, step in list(validate.STEPS.items()):
        def timed(*args, _step=step, _name=name, **kwargs):
            t0 = time.thread_time()
            try:
                return _step(*args, **kwargs)
            finally:
                cpu[_name] = cpu.get(_name, 0.0) + time.thread_time() - t0
        validate.STEPS[name] = timed


def main():
    configure_process()  # an application's process settings, as the CLI's (glibc thresholds, MKL's layer)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="paper")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--steps", default=None, help="comma-separated steps (default: every step that applies)")
    args = ap.parse_args()
    steps = args.steps.split(",") if args.steps else None
    case = load_case(args.case)
    cpu: dict = {}
    if args.jobs == 1:  # every step runs in this process (steps of --jobs 2's second group run in another)
        count_step_cpu(cpu)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        report = run_validate(case, Path(tmp) / case.name, jobs=args.jobs, steps=steps)
        wall = time.perf_counter() - t0
    print(f"machine: {machine()}")
    print(f"diskxval validate --case {args.case} --jobs {args.jobs}"
          + (f" --steps {args.steps}" if args.steps else "") + f": {'PASS' if report.passed else 'FAIL'}, "
          f"{sum(c.passed for c in report.checks)}/{len(report.checks)} checks")
    print(f"{'step':<14} {'seconds':>9} {'CPU s':>9}")
    for step, secs in report.timings.items():
        if step != "total":
            print(f"{step:<14} {secs:>9.1f} {cpu[step] if step in cpu else float('nan'):>9.1f}")
    print(f"{'sum of steps':<14} {sum(v for k, v in report.timings.items() if k != 'total'):>9.1f}")
    target, before = {1: (45, "59-65"), 2: (30, "41")}.get(args.jobs, (None, "-"))
    print(f"{'wall':<14} {wall:>9.1f}   (target <= {target} s with --jobs {args.jobs}; before issue 25: {before} s)")
    cpu = sum(getattr(resource.getrusage(who), f) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
              for f in ("ru_utime", "ru_stime"))
    print(f"{'CPU (all procs)':<14} {cpu:>9.1f}   (less sensitive to other load than wall time)")
    for c in report.checks:
        if not c.passed:
            print(f"FAIL {c.name}: {c.value:.4g} > {c.tolerance:.4g} {c.unit}")


if __name__ == "__main__":
    main()
