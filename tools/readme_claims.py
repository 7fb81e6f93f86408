"""The README's numbers, regenerated from a validate run's ``results.json`` (issue 22 item 9).

The README's table "The paper's numbers and ours" and the claims marked ``<!-- claim:NAME -->...<!-- /claim -->``
are written by this script from ``reports/examples/paper/results.json`` (``diskxval validate --out
reports/examples/paper``), so a number in the README is one a run produced, over the band that run checked.
``tests/test_readme_claims.py`` fails when the README and the committed results disagree.

Usage::

    python tools/readme_claims.py            # rewrite README.md from reports/examples/paper/results.json
    python tools/readme_claims.py --check    # exit 1 if README.md differs (what the test does)
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "reports" / "examples" / "paper" / "results.json"
README = ROOT / "README.md"
TABLE_BEGIN, TABLE_END = "<!-- table:paper (tools/readme_claims.py) -->", "<!-- /table -->"
CLAIM = re.compile(r"<!-- claim:(?P<name>[a-z0-9_]+) -->(?P<value>.*?)<!-- /claim -->")
SYSTEM_ORDER = ("disk", "base", "rotor", "full")
HEAD = ("| Table | system | mode | paper Analytical | paper FEM | paper Exp. | `paper` reduced | `paper` FE | exact "
        "| `paper-fit` reduced |\n|---|---|---|---|---|---|---|---|---|---|")


def _values(xs, fmt: str) -> str:
    """Distinct values in order, formatted (a repeated pair is one number; a split pair two)."""
    out = []
    for x in xs:
        if x is None:
            continue
        t = format(x, fmt)
        if t not in out:
            out.append(t)
    return ", ".join(out) if out else "–"


def _table_name(t: str) -> str:
    return f"{t[0]}({t[1:]})" if len(t) > 1 and t[1:].isalpha() else t


def table(results: dict) -> str:
    """The README's reference table: one row per reference row, in table order, from the at-rest comparisons."""
    res = results["results"]
    fit = {}
    for r in res.get("paper_reading", {}).get("rows", []):
        fit.setdefault((r["table"], r["system"], r["label"]), []).append(r["ours_hz"])
    rows = {}
    for system in SYSTEM_ORDER:
        for t in res["at_rest"][system]["comparison"]["table"]:
            if t.get("ref_row") is None:
                continue
            key = (t["ref_row"], system)
            rows.setdefault(key, dict(system=system, table=t["paper_table"], label=t["paper_label"], rows=[]))
            rows[key]["rows"].append(t)
    lines = [HEAD]
    for (_, system), r in sorted(rows.items()):
        first = r["rows"][0]
        paper = [_values([first.get(k)], "g") for k in ("analytical", "fem", "experiment")]
        if len({x.get("analytical") for x in r["rows"]}) > 1:   # a split pair read against two published values
            paper[0] = _values([x.get("analytical") for x in r["rows"]], "g")
        lines.append(" | ".join(["", _table_name(r["table"]), system, r["label"], *paper,
                                 _values([x.get("f_a") for x in r["rows"]], ".2f"),
                                 _values([x.get("f_b") for x in r["rows"]], ".2f"),
                                 _values([x.get("exact") for x in r["rows"]], ".2f"),
                                 _values(fit.get((r["table"], system, r["label"]), []), ".1f"), ""]).strip())
    return "\n".join(lines)


def claims(results: dict) -> dict:
    """Named numbers the README's text quotes, each from the run."""
    ar = results["results"]["at_rest"]
    disk = ar["disk"]
    exact_red = max(abs(x) for x in disk["exact_error_pct_reduced"]) / 100
    exact_fe = max(abs(x) for x in disk["exact_error_pct_fem"]) / 100
    passed = sum(c["passed"] for c in results["checks"])
    return {
        "band_hz": f"{ar['full']['band_hz']:g} Hz",
        "disk_band_hz": f"{ar['disk']['band_hz']:g} Hz",
        "full_max_error_pct": f"{ar['full']['max_abs_error_pct']:.2g} %",
        "full_pairs": str(len([p for p in ar["full"]["comparison"]["pairs"]
                               if max(p["freq_a"], p["freq_b"]) <= ar["full"]["band_hz"]])),
        "disk_exact_reduced": f"{exact_red:.1e}",
        "disk_exact_fem": f"{exact_fe:.1e}",
        "checks": f"{passed}/{len(results['checks'])}",
    }


def render(readme: str, results: dict) -> str:
    """``readme`` with its table and claims regenerated from ``results``."""
    i, j = readme.index(TABLE_BEGIN), readme.index(TABLE_END)
    out = readme[:i + len(TABLE_BEGIN)] + "\n" + table(results) + "\n" + readme[j:]
    values = claims(results)

    def fill(m):
        name = m.group("name")
        if name not in values:
            raise KeyError(f"README claim {name!r}: unknown; known: {', '.join(values)}")
        return f"<!-- claim:{name} -->{values[name]}<!-- /claim -->"
    return CLAIM.sub(fill, out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="exit 1 if README.md differs from the regenerated text")
    args = p.parse_args(argv)
    results = json.loads(RESULTS.read_text())
    text = README.read_text()
    new = render(text, results)
    if args.check:
        if new != text:
            print("README.md differs from reports/examples/paper/results.json: run python tools/readme_claims.py",
                  file=sys.stderr)
            return 1
        return 0
    if new != text:
        README.write_text(new)
        print("README.md rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
