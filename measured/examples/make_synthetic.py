"""Make ``synthetic.uff`` (+ its geometry ``synthetic.toml``): a synthetic modal test of the paper drive.

The "test" is the project's own export of the FE model of a *perturbed* paper case (disk E 2.5 -> 2.6 GPa,
square foot 10 -> 12 mm), system ``full`` at rest, at the 24 disk and 12 plate points of
:func:`measured.planning.default_points`, lowest 14 modes, then made to look measured:

* 3 % noise on the shapes (normal, sigma = 3 % of each mode's RMS reading),
* 0.5 % noise on the frequencies (normal, sigma = 0.5 %), damping ratios 0.5 .. 1.5 %,
* one mode left out: FE mode 6 of the perturbed case (the (1,0) axial mode near 590 Hz),
* written in millimetres in a test frame with its origin at the shaft foot and x along the case's y
  (rotated 90 deg about z), so the geometry TOML's transform is exercised.

Run from the repository root::

    python3 measured/examples/make_synthetic.py
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from diskxval.compare.models import build_model          # noqa: E402
from diskxval import load_case                  # noqa: E402
from diskxval.measured.data import MeasuredData           # noqa: E402
from diskxval.measured.geometry import rotation_from_angles  # noqa: E402
from diskxval.measured.planning import default_points, model_data  # noqa: E402
from diskxval.measured.uff import write_uff               # noqa: E402

PERTURB = ["disk.E=2.6e9", "joint.foot=12e-3"]
N_MODES = 14
LEFT_OUT = 6              #: FE mode number (1-based) not in the test
SEED = 12
SHAPE_NOISE, FREQ_NOISE = 0.03, 0.005
ROTATION_DEG = (0.0, 0.0, 90.0)


def make(out_dir: Path = Path(__file__).parent) -> Path:
    """Write ``synthetic.uff`` and ``synthetic.toml`` into ``out_dir``; return the UFF path."""
    case = load_case("paper", PERTURB)
    modes = build_model(case, "full", "fem").solve(0.0).select(np.arange(N_MODES))
    ids, xyz = default_points(case, "full")
    data, _ = model_data(modes, case, ids, xyz)
    shapes = data.shapes
    assert np.abs(shapes.imag).max() < 1e-9 * np.abs(shapes).max()   # undamped at rest: real modes
    shapes = shapes.real
    rng = np.random.default_rng(SEED)
    rms = np.sqrt(np.mean(shapes**2, axis=0))
    shapes = shapes + SHAPE_NOISE * rms * rng.standard_normal(shapes.shape)
    freq = data.frequency_hz * (1 + FREQ_NOISE * rng.standard_normal(N_MODES))
    damping = 0.005 + 0.01 * rng.random(N_MODES)
    keep = np.flatnonzero(data.mode_ids != LEFT_OUT)
    R = rotation_from_angles(ROTATION_DEG)
    t = np.array([case.joint.xi, case.joint.zeta, 0.0])
    test_xyz = (data.coords - t) @ R                    # test = R^T (model - t)
    test = MeasuredData("synthetic", data.node_ids, test_xyz, data.dof_node, data.dof_dir @ R, shapes[:, keep],
                        freq[keep], damping[keep], data.mode_ids[keep])
    out = write_uff(Path(out_dir) / "synthetic.uff", test, units="mm",
                    header={"model_name": "synthetic test of a perturbed paper drive",
                            "description": "FE full, E 2.6 GPa, foot 12 mm; 3 % shape, 0.5 % freq noise"})
    (Path(out_dir) / "synthetic.toml").write_text(
        "# geometry of synthetic.uff: test frame origin at the shaft foot, x_test along the case's y\n"
        "# model = R test + t (metres)\n[transform]\n"
        f"rotation_deg = [{ROTATION_DEG[0]:g}, {ROTATION_DEG[1]:g}, {ROTATION_DEG[2]:g}]\n"
        f"translation = [{case.joint.xi!r}, {case.joint.zeta!r}, 0.0]\n")
    return out


if __name__ == "__main__":
    print(f"wrote {make()}")
