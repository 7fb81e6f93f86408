"""Base excitation as an FRF input (``support:z``): every support moves in z with a unit acceleration (issue 24)."""
import numpy as np
import pytest

from diskxval import CaseError, load_case
from diskxval.compare.frf import frf
from diskxval.receptance import Damping

OUT = (0.021, 0.017)                                            # a plate point off every symmetry line
FREQS = np.array([50.0, 400.0, 900.0, 1500.0, 2200.0, 3100.0, 4000.0])
ZETA = 0.01


def navier_base(plate, f, terms=401):
    """Exact relative receptance per unit support acceleration of the simply supported rectangle:
    ``-sum_(m, n odd) 16 / (pi^2 m n) sin(m pi x / a) sin(n pi y / b) / (w_mn^2 - w^2 + 2 i zeta w_mn w)``
    (the participation ``rho h int phi dA = rho h 4 a b / (pi^2 m n)`` over the modal mass ``rho h a b / 4``)."""
    a, b = plate.La, plate.Lb
    m, n = np.arange(1, terms + 1, 2)[:, None], np.arange(1, terms + 1, 2)[None, :]
    D = plate.E * plate.h**3 / (12 * (1 - plate.nu**2))
    wmn = np.pi**2 * ((m / a) ** 2 + (n / b) ** 2) * np.sqrt(D / (plate.rho * plate.h))
    num = -16 / (np.pi**2 * m * n) * np.sin(m * np.pi * OUT[0] / a) * np.sin(n * np.pi * OUT[1] / b)
    return np.array([np.sum(num / (wmn**2 - w**2 + 2j * ZETA * wmn * w)) for w in 2 * np.pi * np.asarray(f)])


@pytest.mark.parametrize("model, tol", [("fem", 5e-4), ("reduced", 2e-3)])
def test_plate_base_excitation_is_the_navier_series(model, tol):
    # the load -M r (each model's own influence_load) against the closed form: measured 2e-9 at 50 Hz to 7.8e-5 at
    # 4 kHz for the FE's modal route (its projection), 3.6e-4 at worst for the reduced model's Legendre basis (its
    # plate functions at 3 kHz); the tolerances are ~6x those, far below a sign or factor error (>= 1)
    case = load_case("paper", ["baseplate.edges=SSSS"])
    H = frf(case, "base", model, 0.0, ["support:z"], [f"base:{OUT[0]},{OUT[1]}"], FREQS, Damping(zeta=ZETA))
    err = np.abs(H.values[0, 0] / navier_base(case.baseplate, FREQS) - 1)
    assert H.attrs["units"] == "m/(m/s^2)" and H.attrs["response"] == "relative"
    assert np.max(err) < tol, err


@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_transmissibility_is_one_below_the_first_mode(model):
    # absolute accelerance of the full drive: far below its first mode (398 Hz) every point moves with the
    # supports, 1 + O((f / f1)^2) = 1 + 1.6e-4 at 5 Hz; a wrong sign of the load or the rigid term gives -1 or 0
    case = load_case("paper", ["fem.mesh_size=6e-3"])
    out = ["disk:0.0207,0", "base:0.03,0.02", "hub:z"]
    H = frf(case, "full", model, 0.0, ["support:z"], out, [5.0, 2000.0], Damping(zeta=ZETA), kind="accelerance",
            response="absolute")
    assert np.max(np.abs(H.values[:, 0, 0] - 1)) < 1e-3
    assert np.max(np.abs(H.values[:, 0, 1] - 1)) > 0.1           # and not trivially 1 at every frequency


def test_base_excitation_bad_input():
    case = load_case("paper")
    for kwargs, words in (({"inputs": ["support:z", "base:0.03,0.02"]}, "cannot share"),
                          ({"inputs": ["base:0.03,0.02"], "response": "absolute"}, "only for base excitation"),
                          ({"inputs": ["support:z"], "response": "absolute", "freqs_hz": [0.0, 10.0]}, "0 Hz"),
                          ({"inputs": ["support:z"], "outputs": ["support:z"]}, "an input")):
        args = {"inputs": ["support:z"], "outputs": ["base:0.03,0.02"], "freqs_hz": [10.0], **kwargs}
        with pytest.raises(CaseError, match=words):
            frf(case, "base", "reduced", 0.0, damping=Damping(zeta=ZETA), **args)
    with pytest.raises(CaseError, match="support:z"):
        frf(case, "base", "reduced", 0.0, ["support:x"], ["base:0.03,0.02"], [10.0])
