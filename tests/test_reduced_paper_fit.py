"""paper-fit reproduces the paper's Analytical column (Tables 3(a) and 4) within 0.6 % (measured 0.41 %)."""
import numpy as np
import pytest

from diskxval import reduced
from diskxval import load_case

# measured worst 0.41 % (the (0,1) pair, 426.8 vs 425 Hz), all others <= 0.21 %; the paper prints 3
# digits and its own model details are unknown, so 0.6 % (the brief's 1 % would hide a 0.5 % slip)
TOL = 0.006


@pytest.fixture(scope="module")
def fit():
    case = load_case("paper-fit")
    return case, {s: reduced.build(case, s).solve(0.0) for s in ("disk", "rotor", "full")}


def _rows(case, table):
    return [r for r in case.reference["rows"] if r["table"] == table and "analytical" in r]


@pytest.mark.parametrize("table", ["3a", "4"])
def test_analytical_column(fit, table):
    case, modes = fit
    rows = _rows(case, table)
    assert rows
    for row in rows:
        m = modes[row["system"]]
        refs = row["analytical"] if isinstance(row["analytical"], list) else [row["analytical"]]
        used = set()
        for ref in refs:
            # nearest mode with the row's nodal-diameter count (labels from the observed field)
            cand = [i for i in range(len(m)) if m.labels[i].n == row["n"] and i not in used]
            i = min(cand, key=lambda k: abs(m.frequency_hz[k] - ref))
            used.add(i)
            assert m.frequency_hz[i] == pytest.approx(ref, rel=TOL), (row["label"], row["system"])


def test_paper_fit_settings(fit):
    # the reading: one radial function per n, CCCC plate by its (1,1), (2,1) products, point foot
    case, modes = fit
    assert case.reduced.radial == 1 and case.reduced.plate_modes == 2 and case.joint.foot == 0.0
    model = reduced.build(case, "base")
    assert model.assembly.plate.pairs == [(0, 0), (1, 0)]
    assert modes["full"].info["ndof"] == 7 + 5 + 2


def test_axial_and_backward_rocking_exchange_with_speed():
    # Fig. 4: off-centre foot on the flexible plate -- at rest the lowest mode is the axial
    # (in-phase) one; as the speed rises the backward rocking branch falls through it, the two mix
    # (veering, both carry axial energy) and exchange character: at 3000 rpm the lowest is rocking.
    # Shares are ratios of kinetic energies; 0.1 vs 0.02 separates "carries axial" from "does not".
    from diskxval.reduced.energy import kinetic_shares
    case = load_case("paper-fit")
    model = reduced.build(case, "full")

    def lowest_two(rpm):
        lam, V = model.eigen(rpm)
        e = kinetic_shares(model.assembly, case, V)
        e = e / e.sum(1, keepdims=True)
        o = np.argsort(lam.imag)[:2]
        return e[o, 2]  # axial share of the two lowest modes

    a0, a1, a3 = lowest_two(0.0), lowest_two(1000.0), lowest_two(3000.0)
    assert a0[0] > 0.1 and a0[1] < 0.05          # rest: axial lowest
    assert min(a1) > 0.02                          # mixing near the crossing
    assert a3[0] < 0.02 and a3[1] > 0.1            # exchanged
