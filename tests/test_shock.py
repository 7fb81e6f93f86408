"""Half-sine shock (issue 24): the pulse's SDOF response and SRS against closed forms, the modal superposition
against Newmark, truncation, the two models against each other, spinning, and the command's exit codes.

Closed forms (undamped SDOF ``z'' + w^2 z = -a(t)``, ``z`` relative): a half-sine ``A sin(Omega t)`` of duration
``T = pi / Omega`` gives ``z = -A [sin(Omega t) - (Omega / w) sin(w t)] / (w^2 - Omega^2)`` during the pulse and
free vibration after it, of absolute-acceleration amplitude ``2 A rho |cos(pi rho / 2)| / |rho^2 - 1|``
(``rho = w / Omega = 2 f_n T``, the residual spectrum); a ramp ``a = c t`` gives ``z = -c (t / w^2 - sin(w t) /
w^3)``, so a triangle pulse (three ramps) is piecewise linear and the first-order hold is exact for it.
"""
import json

import numpy as np
import pytest

from diskxval import load_case, reduced
from diskxval.receptance import Damping, modal_decomposition, parse_station, station_rows
from diskxval.reduced.base_motion import influence_load
from diskxval.shock import G, half_sine, modal_time_response, newmark, shock_response, shock_response_spectrum
from diskxval.threads import single_threaded_blas

W = 2 * np.pi * 800.0          #: the SDOF's natural frequency [rad/s]
T = 1e-3                       #: pulse duration [s]


def decompose(M, C, G_, K, damping=Damping()):
    """:func:`modal_decomposition` on one BLAS thread: threaded, its dense eigen-solution of a few hundred DOFs took
    11 s instead of 0.13 s on the shared 2-core machine (measured)."""
    with single_threaded_blas():
        return modal_decomposition(M, C, G_, K, damping)


def sdof():
    M, Z, K = np.eye(1), np.zeros((1, 1)), np.array([[W * W]])
    return decompose(M, Z, Z, K)


def half_sine_z(t, w=W, A=1.0):
    """Closed-form relative displacement of the undamped SDOF under ``A sin(pi t / T)`` (module docstring)."""
    Om = np.pi / T
    c = -A / (w * w - Om * Om)
    z = c * (np.sin(Om * t) - Om / w * np.sin(w * t))
    zT, vT = c * (-Om / w * np.sin(w * T)), c * (Om * np.cos(Om * T) - Om * np.cos(w * T))
    s = t - T
    return np.where(t <= T, z, zT * np.cos(w * s) + vT / w * np.sin(w * s))


def test_sdof_first_order_hold_is_exact_for_a_triangle_pulse():
    # a triangle pulse is piecewise linear: the modal FOH integration is exact at any step (round-off, 1e-12)
    lam, X, Y = sdof()
    A, tau = 3.0, 0.4e-3
    ramp = lambda t: -(np.maximum(t, 0) / W**2 - np.sin(W * np.maximum(t, 0)) / W**3)
    for dt in (1e-4 / 3, 2e-5):                      # both steps put the pulse's corners on samples
        t = np.arange(0.0, 0.01 + dt / 2, dt)
        a = np.interp(t, [0.0, tau, 2 * tau], [0.0, A, 0.0], right=0.0)
        z = (A / tau) * (ramp(t) - 2 * ramp(t - tau) + ramp(t - 2 * tau))
        r = modal_time_response(lam, X, Y, np.ones(1), np.eye(1), t, a)
        assert np.abs(r.y[0] - z).max() < 1e-12 * np.abs(z).max()


def test_sdof_half_sine_against_the_closed_form():
    # the sine is sampled and held linear: second order in dt, 8.2e-5 at T/100 and 2.1e-5 at T/200 measured
    lam, X, Y = sdof()
    err = []
    for n in (100, 200):
        t = np.arange(0.0, 0.01 + T / n / 2, T / n)
        r = modal_time_response(lam, X, Y, np.ones(1), np.eye(1), t, half_sine(t, 1.0 / G, T))
        z = half_sine_z(t)
        err.append(np.abs(r.y[0] - z).max() / np.abs(z).max())
    assert err[1] < 3e-5 and 3.5 < err[0] / err[1] < 4.5


def maximax_undamped(rho: float) -> float:
    """Closed-form maximax absolute-acceleration SRS / A of a half-sine, undamped: the larger of the primary
    peak (the closed-form z during the pulse, on 200001 points) and the residual amplitude."""
    w = rho * np.pi / T
    t = np.linspace(0.0, T, 200001)
    primary = w * w * np.abs(half_sine_z(t, w)).max()
    residual = 2 * rho * abs(np.cos(np.pi * rho / 2)) / abs(rho**2 - 1)
    return max(primary, residual)


def test_srs_against_the_closed_form_half_sine_spectrum():
    t = np.linspace(0.0, 0.02, 20001)
    a = half_sine(t, 300.0, T)
    rho = np.array([0.2, 0.5, 1.3, 1.6, 2.0, 3.0, 5.0])
    srs = shock_response_spectrum(t, a, rho / (2 * T), q=np.inf) / (300.0 * G)
    exact = np.array([maximax_undamped(r) for r in rho])
    # 32 samples per cycle bound a sampled peak's error by 1 - cos(pi / 32) = 4.8e-3; 3.6e-6 measured
    assert np.abs(srs / exact - 1).max() < 5e-3
    # the known curve: the undamped half-sine SRS peaks at 1.768 A near f_n T = 0.8 (rho = 1.6)
    assert abs(exact[3] - 1.768) < 1e-3 and abs(srs[3] - 1.768) < 5e-3
    # below rho = 1 the residual (after the pulse) is the maximax: the filter's zero padding must catch it
    assert abs(srs[0] - 0.3963) < 2e-3


def test_damped_srs_against_a_direct_integration():
    # Q = 10: the Smallwood filter vs an adaptive Runge-Kutta (DOP853, rtol 1e-11) of the same oscillator; the
    # input sampled at T/100 and held linear costs ~(pi/100)^2/8 = 1.2e-4 of the peak (2.9e-4 worst measured)
    from scipy.integrate import solve_ivp
    t = np.arange(0.0, 0.02, 1e-5)
    for fn in (400.0, 2000.0):
        wn, z = 2 * np.pi * fn, 0.05
        rhs = lambda s, y: [y[1], -2 * z * wn * y[1] - wn * wn * y[0] - half_sine(s, 1.0, T)]
        tt = np.linspace(0.0, 0.02 + 1.5 / fn, 100001)
        sol = solve_ivp(rhs, (0.0, tt[-1]), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-14, t_eval=tt,
                        max_step=T / 50)
        ref = np.abs(2 * z * wn * sol.y[1] + wn * wn * sol.y[0]).max()
        srs = shock_response_spectrum(t, half_sine(t, 1.0, T), [fn], q=10.0)[0]
        assert abs(srs / ref - 1) < 1e-3, fn


@pytest.fixture(scope="module")
def paper_full():
    """The paper drive's reduced full model at rest: matrices, inertial load, three output rows."""
    m = reduced.build(load_case("paper"), "full")
    B = station_rows(m.observer, [parse_station(s) for s in ("disk:0.0207,0", "base:0.06,0.045", "hub:z")], m.ndof)
    return m, m.matrices(0.0), influence_load(m), B


def test_modal_superposition_equals_newmark(paper_full):
    # every mode by exact FOH vs average-acceleration Newmark (Rayleigh damping, both on the same matrices):
    # Newmark's period error (w h)^2 / 12 makes the difference second order in dt -- 2.5e-4 at 4 us and 6.3e-5
    # at 2 us measured at the disk (ratio 4.0): a wrong load, sign or factor would not shrink with dt
    m, (M, C, Gm, K), L, B = paper_full
    d = Damping(alpha=20.0, beta=2e-7)
    lam, X, Y = decompose(M, C, Gm, K, d)
    err = []
    for dt in (4e-6, 2e-6):
        t = np.arange(0.0, 0.01 + dt / 2, dt)
        r = modal_time_response(lam, X, Y, L, B, t, half_sine(t, 300.0, T))
        q = newmark(M, C + Gm + d.alpha * M + d.beta * K, K, lambda s: -L * half_sine(s, 300.0, T), t)
        err.append(np.abs(B @ q - r.y).max(axis=1) / np.abs(r.y).max(axis=1))
    assert err[1][0] < 1e-4 and err[1][1] < 1e-3
    assert np.all((3.5 < err[0] / err[1]) & (err[0] / err[1] < 4.5))


def test_peak_converges_with_fmax(paper_full):
    # the baseplate point's peak (during the pulse: the static residual matters) against every mode: 7.1e-2,
    # 1.1e-3, 6.4e-4, 1.4e-4 measured at 1, 2, 5, 10 kHz with the residual; without it 7.2e-3 at 5 kHz
    from diskxval.shock import select_modes
    m, (M, C, Gm, K), L, B = paper_full
    lam, X, Y = decompose(M, C, Gm, K, Damping(zeta=0.01))
    t = np.arange(0.0, 0.003, 2e-6)
    a = half_sine(t, 300.0, T)
    run = lambda keep, stiffness=K: modal_time_response(lam, X, Y, L, B, t, a, keep, stiffness)
    ref = run(None).peak
    err = [abs(run(select_modes(lam, f)).peak[1] / ref[1] - 1) for f in (1000.0, 2000.0, 5000.0, 10000.0)]
    assert err[0] > err[1] > err[2] > err[3] and err[3] < 5e-4
    bare = run(select_modes(lam, 5000.0), None).peak[1]
    assert abs(bare / ref[1] - 1) > 5 * err[2]
    # a stated number of modes is the same truncation: the 33 modes below 5 kHz
    r = run(select_modes(lam, n_modes=33))
    assert r.frequency_hz.size == 33 and abs(r.peak[1] / ref[1] - 1) == pytest.approx(err[2], rel=1e-9)


@pytest.fixture(scope="module")
def both_models():
    """Reduced and FE (6 mm) half-sine responses of the paper drive, full system, at rest and at 5400 rpm."""
    from diskxval.compare.models import build_model
    from diskxval.compare.shock import shock
    case = load_case("paper", ["fem.mesh_size=6e-3"])
    outs = ["disk:0.0207,0", "base:0.06,0.045", "hub:z"]
    out = {}
    for name in ("reduced", "fem"):
        built = build_model(case, "full", name, speeds_rpm=[5400.0])
        out[name] = {rpm: shock(case, "full", name, rpm, outs, 300.0, T, 8e-3, 1e-5, Damping(zeta=0.01), 5000.0,
                                built=built) for rpm in (0.0, 5400.0)}
    return out


def test_reduced_vs_fem_peaks_on_the_paper_drive(both_models):
    # measured at rest: disk 5.1e-4, baseplate 1.9e-5, hub 5.9e-6 (the FE's 6 mm mesh; frequencies 1e-4 apart);
    # "a few %" asked, 1e-2 stated: the models' shock physics (load, participation, damping) must agree
    r, f = both_models["reduced"][0.0], both_models["fem"][0.0]
    peaks = np.array(r.attrs["peak_m"]) / np.array(f.attrs["peak_m"]) - 1
    assert np.abs(peaks).max() < 1e-2
    assert r.attrs["top_modes"][0][0]["frequency_hz"] == pytest.approx(f.attrs["top_modes"][0][0]["frequency_hz"],
                                                                      rel=1e-3)   # the same mode carries the peak
    assert np.abs(r.values - f.values).max() < 2e-2 * np.abs(f.values).max()      # the whole history: 4.8e-3


def test_spinning_shock_runs_with_complex_modes(both_models):
    # 5400 rpm: gyroscopic splitting (a forward/backward pair where one mode was) and damped complex modes; the
    # peaks still agree (5.1e-4 measured) and each output's modal shares add up to its peak (1e-9: bookkeeping)
    r0, r = both_models["reduced"][0.0], both_models["reduced"][5400.0]
    f = both_models["fem"][5400.0]
    assert r.attrs["modes_used"] > r0.attrs["modes_used"] - 3       # pairs split, none lost
    freqs0 = {round(d["frequency_hz"], 1) for d in r0.attrs["top_modes"][0]}
    freqs = {round(d["frequency_hz"], 1) for d in r.attrs["top_modes"][0]}
    assert freqs != freqs0
    assert np.abs(np.array(r.attrs["peak_m"]) / np.array(f.attrs["peak_m"]) - 1).max() < 1e-2
    from diskxval.shock import select_modes
    m = reduced.build(load_case("paper"), "full", [5400.0])
    M, C, Gm, K = m.matrices(5400.0)
    lam, X, _ = decompose(M, C, Gm, K, Damping(zeta=0.01))
    keep = select_modes(lam, 5000.0)
    assert np.all(lam[keep].real < 0) and np.all(lam[keep].imag != 0)        # damped, oscillating
    # gyroscopic: the disk's n >= 2 modes are travelling waves, cos + i sin, whose real and imaginary parts are
    # orthogonal and equal (singular-value ratio 1, no phase makes them real); at rest no kept shape exceeds 0.46
    V = X[:, keep] / np.linalg.norm(X[:, keep], axis=0)
    s = np.linalg.svd(np.stack([V.real, V.imag], axis=2).transpose(1, 0, 2), compute_uv=False)   # (modes, 2)
    assert np.count_nonzero(s[:, 1] / s[:, 0] > 0.99) >= 4
    f = np.sort(np.abs(lam[keep].imag[lam[keep].imag > 0])) / (2 * np.pi)
    assert np.diff(f).min() > 1.0                        # no repeated pair left: every one split by the spin
    B = station_rows(m.observer, [parse_station("disk:0.0207,0")], m.ndof)
    t = np.arange(0.0, 0.005, 1e-5)
    res = shock_response(M, C, Gm, K, influence_load(m), B, t, half_sine(t, 300.0, T), Damping(zeta=0.01), 5000.0)
    assert abs(res.contribution[0].sum() + res.static[0] - res.peak[0]) < 1e-9 * abs(res.peak[0])


def _run(argv, tmp_path):
    from diskxval.workflows.cli import main
    return main(["shock", "--quiet", "--out", str(tmp_path / "o")] + argv)


def test_cli_writes_csv_png_json(tmp_path, capsys):
    argv = ["--system", "base", "--model", "both", "--output", "base:0.037,0.026", "--t-end", "5e-3",
            "--set", "fem.mesh_size=8e-3", "--json"]
    assert _run(argv, tmp_path) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["models"]) == {"reduced", "fem"} and data["units"] == "m"
    # the standard's 300 g, 1 ms: the input SRS (Q = 10) peaks near 1.65 x 300 g at f_n T ~ 0.8 (5 % tolerance)
    srs = np.array(data["srs"]["accel_m_s2"]) / G
    assert abs(srs.max() / 300.0 - 1.65) < 0.08
    assert abs(data["comparison"][0]["peak_difference_pct"]) < 1.0
    files = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert files == ["shock_base_both.csv", "shock_base_both.json", "shock_base_both.png"]
    import csv
    with open(tmp_path / "o" / "shock_base_both.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time_s", "input_accel_m_s2", "reduced base:0.037,0.026,z w", "fem base:0.037,0.026,z w"]
    assert len(rows) == 1 + len(data["time_s"]) and float(rows[-1][0]) == pytest.approx(5e-3)


@pytest.mark.parametrize("extra, words", [
    (["--amplitude", "0"], "amplitude"),
    (["--duration", "-1e-3"], "duration"),
    (["--dt", "1e-4"], "too coarse"),
    (["--output", "disk:0.02,0"], "has no disk"),
    (["--output", "plate:0.02,0"], "--output"),
    (["--damping", "none"], "nothing would damp"),
    (["--t-end", "1.0", "--dt", "1e-7"], "steps"),
    (["--set", "baseplate.edges=FFFF"], "no supports"),
])
def test_cli_bad_input_exit_2_nothing_written(extra, words, tmp_path, capsys):
    argv = ["--system", "base", "--model", "reduced"] + extra
    if "--output" not in extra:
        argv += ["--output", "base:0.037,0.026"]
    assert _run(argv, tmp_path) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("diskxval:")]   # not case notes
    assert len(err) == 1 and words in err[0] and "Traceback" not in err[0], err
    assert not (tmp_path / "o").exists()
