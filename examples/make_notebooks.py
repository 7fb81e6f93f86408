"""Write the example notebooks (outputs stripped): ``python examples/make_notebooks.py``.

The notebooks are the source users open; this script keeps their cells in one reviewable place, and
tests/test_notebooks.py runs every notebook (nbclient) so none of them can rot.
"""
from __future__ import annotations

from pathlib import Path

import nbformat

HERE = Path(__file__).parent

QUICK_START = [
    ("md", "# diskxval quick start: the paper's drive\n\nThe spinning disk on a spindle on a flexible baseplate "
           "from the paper, in both models: the cheap reduced (assumed-mode) model and the independent FE model. "
           "Every call below is a `diskxval` command (`dx.modes` is `diskxval modes`, ...) and returns a result "
           "that renders here, saves the command's files and gives its `--json`."),
    ("code", "import diskxval as dx\nmodes = dx.modes(\"paper\", \"full\", \"reduced\", speed_rpm=5400.0)\nmodes"),
    ("code", "modes.to_dataframe().head(8)"),
    ("md", "## Can I trust the reduced model? Compare it with the FE model\n\nModes are paired by MAC; the error "
           "is (reduced − FE)/FE, coloured against validate's tolerance."),
    ("code", "cmp = dx.compare(\"paper\", \"full\", overrides=[\"fem.mesh_size=4e-3\"])\ncmp"),
    ("code", "worst = max(abs(p[\"error_pct\"]) for p in cmp.pairs() if p[\"error_pct\"] is not None)\n"
             "print(f\"largest |reduced - FE| / FE over the paired modes: {worst:.3f} %\")\nassert worst < 1.0"),
    ("md", "## Campbell diagram\n\nBranches tracked by MAC over speed, critical speeds, stability."),
    ("code", "cb = dx.campbell(\"paper\", \"full\", \"reduced\", speeds=\"0:10000:41\")\ncb"),
    ("md", "## One mode shape, reduced and FE side by side"),
    ("code", "import tempfile, pathlib\nfrom IPython.display import Image\n"
             "from diskxval.workflows.images import render_pair\n"
             "c = cmp.comparison\np = c.pairs[0]\nout = pathlib.Path(tempfile.mkdtemp())\n"
             "png = render_pair(c.modes_a, p.a_index, c.aligned_b(p), 0, out / \"pair.png\")\nImage(filename=str(png))"),
]

OWN_DRIVE = [
    ("md", "# Your own drive from a TOML file\n\nStart from `diskxval case --case paper > mydrive.toml`, edit it, "
           "load it. Here: the embedded `hdd35` drive written out and changed."),
    ("code", "import pathlib, tempfile\nimport diskxval as dx\nfrom diskxval import load_case\n"
             "folder = pathlib.Path(tempfile.mkdtemp())\n"
             "text = load_case(\"hdd35\").to_toml().replace('name = \"hdd35\"', 'name = \"mydrive\"')\n"
             "(folder / \"mydrive.toml\").write_text(text)\n"
             "case = load_case(folder / \"mydrive.toml\", [\"fem.mesh_size=6e-3\"])\ncase.name, case.disk.b"),
    ("code", "dx.modes(case, \"disk\", \"reduced\")"),
    ("md", "## Convergence over mode count and mesh\n\nThe reduced model over its radial functions, the FE over "
           "its mesh; each rung's error and the fitted order."),
    ("code", "conv = dx.converge(case, \"disk\", \"both\", modes=4)\nconv"),
    ("code", "conv.plot()"),
    ("md", "## The validation report\n\nOne of validate's steps here, the four systems at rest in both models (the "
           "full report, every step: `dx.validate(case)`)."),
    ("code", "rep = dx.validate(case, folder / \"report\", steps=[\"at_rest\"])\nrep"),
    ("code", "print(rep.summary()[:600])\nassert (folder / \"report\" / \"index.html\").is_file()"),
]

SWEEP_FIT = [
    ("md", "# A design sweep and its trust map, then a fit to measured frequencies\n\nThe sweep runs both models "
           "over the design space (Dask for many points); the trust map says where the reduced model's error stays "
           "under a tolerance. Then the model's parameters are fitted to a modal test."),
    ("code", "import pathlib, tempfile\nimport diskxval as dx\nfolder = pathlib.Path(tempfile.mkdtemp())\n"
             "sw = dx.sweep(\"paper\", \"disk\", [\"disk.h=log:0.4e-3:1.2e-3:4\"], fe=\"all\", workers=0, "
             "modes=4, out=folder / \"sweep\", overrides=[\"fem.mesh_size=6e-3\"])\nsw"),
    ("code", "sw.plot()"),
    ("md", "## Fit to a measured modal test\n\nThe committed synthetic test (UFF 55) of the full drive: the disk's "
           "Young's modulus fitted to its frequencies."),
    ("code", "from diskxval.measured import SYNTHETIC\n"
             "fit = dx.fit(\"paper\", \"full\", params=\"disk.E\", to=str(SYNTHETIC), fe_check=False)\nfit"),
    ("code", "print(fit.summary()[:800])"),
]


def notebook(cells) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(src) if kind == "md" else nbformat.v4.new_code_cell(src)
                for kind, src in cells]
    for k, cell in enumerate(nb.cells):
        cell["id"] = f"cell-{k:02d}"   # fixed ids: the same script writes the same bytes
    nb.metadata = {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
                   "language_info": {"name": "python"}}
    return nb


NOTEBOOKS = {"01_quick_start.ipynb": QUICK_START, "02_your_own_drive.ipynb": OWN_DRIVE,
             "03_sweep_and_fit.ipynb": SWEEP_FIT}


def main() -> None:
    for name, cells in NOTEBOOKS.items():
        nbformat.write(notebook(cells), str(HERE / name))
        print(f"wrote {HERE / name}")


if __name__ == "__main__":
    main()
