"""Wall time of ``diskxval validate`` on the paper case, step by step (target: under 3 minutes).

Run: ``python benchmarks/bench_validate.py [--jobs N] [--case NAME]``; prints one row per step.
"""
import argparse
import tempfile
import time
from pathlib import Path

from workflows.validate import run_validate
from diskxval.case import load_case


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="paper")
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args()
    case = load_case(args.case)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        report = run_validate(case, Path(tmp) / case.name, jobs=args.jobs)
        wall = time.perf_counter() - t0
    print(f"diskxval validate --case {args.case} --jobs {args.jobs}: {'PASS' if report.passed else 'FAIL'}, "
          f"{sum(c.passed for c in report.checks)}/{len(report.checks)} checks")
    print(f"{'step':<14} {'seconds':>9}")
    for step, secs in report.timings.items():
        if step != "total":
            print(f"{step:<14} {secs:>9.1f}")
    print(f"{'sum of steps':<14} {sum(v for k, v in report.timings.items() if k != 'total'):>9.1f}")
    print(f"{'wall':<14} {wall:>9.1f}   (target 180 s)")


if __name__ == "__main__":
    main()
