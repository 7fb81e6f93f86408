"""Plain words under ``modes`` tables: units on every column, the band cut, what the reduced basis lacks."""
from diskxval.workflows.cli import main
from diskxval.workflows.commands.modes import DEFAULT_BAND_HZ


def _modes(capsys, *extra):
    assert main(["modes", "--system", "disk", "--quiet", *extra]) == 0
    return capsys.readouterr().out


def test_default_band_is_stated_and_applied(capsys):
    out = _modes(capsys, "--count", "500")
    # the paper case sets compare.band_hz = 5000: no listed mode lies above it, and the cut is said once
    freqs = [float(line.split()[1]) for line in out.splitlines() if line[:3].strip().isdigit()]
    assert freqs and max(freqs) <= 5000.0
    assert "note: modes listed up to 5000 Hz (default band; --fmax to change)" in out


def test_default_band_without_a_case_band(capsys):
    # band 0 needs every size a number (the band sizes the "auto" bases: tests/test_auto_sizes.py)
    out = _modes(capsys, "--count", "500", "--set", "compare.band_hz=0", "--set", "reduced.diameters=8",
                 "--set", "reduced.radial=8")
    freqs = [float(line.split()[1]) for line in out.splitlines() if line[:3].strip().isdigit()]
    assert max(freqs) <= DEFAULT_BAND_HZ and f"up to {DEFAULT_BAND_HZ:g} Hz" in out


def test_explicit_fmax_is_not_called_default(capsys):
    out = _modes(capsys, "--fmax", "600")
    assert "note: modes listed up to 600 Hz\n" in out


def test_reduced_basis_limit_is_named(capsys):
    out = _modes(capsys, "--set", "reduced.diameters=3")
    assert "n > 3 are not represented (reduced.diameters)" in out


def test_every_column_has_a_unit(capsys):
    out = _modes(capsys)
    assert "f [Hz]" in out and "ratio [-]" in out and "kinetic-energy share [-]" in out


def test_converge_table_names_its_units(capsys, tmp_path):
    # the error estimate is in Hz, the error to the exact value relative: each header says which
    assert main(["converge", "--system", "disk", "--model", "reduced", "--quiet", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "est err [Hz]" in out and "rel err [-]" in out and "order [-]" in out


def test_compare_notes_use_the_models_names(capsys):
    # notes speak of "reduced"/"fem" modes, never of the internal sides a/b or "a#11"
    assert main(["compare", "--system", "disk", "--quiet", "--set", "fem.element=morley",
                 "--set", "fem.mesh_size=3e-3"]) == 0
    out = capsys.readouterr().out
    assert "basis rotated" not in out and "a#" not in out and "b#" not in out
    assert " a mode" not in out and " b mode" not in out
    assert "repeated pair combined to match reduced" in out
