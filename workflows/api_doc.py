"""docs/api.md, generated from the docstrings of :mod:`workflows.api` (so the page cannot drift from the code).

``python -m diskxval.workflows.api_doc`` rewrites docs/api.md in a checkout; tests/test_api.py checks that every
``dx`` command is there with its docstring's first line.

Example
-------
>>> text = markdown()
>>> "## dx.campbell(" in text and "Returns" in text
True
"""
from __future__ import annotations

import inspect
import sys
from pathlib import Path

INTRO = """# The Python API

`import diskxval as dx` gives every command of the `diskxval` command line as a function of the same name, with
the command's options as arguments (`--speed` is `speed_rpm`, `--set` is `overrides`, `--max-dofs` is
`max_dofs`) and the same defaults.  `case` is a `Case`, an embedded case's name (`"paper"`) or a TOML path.  A bad
value raises `diskxval.CaseError` with the command's one-line message.

Every function returns a frozen result:

| method | what |
|---|---|
| `to_dict()` / `to_json()` | the command's `--json` output (`to_json()` is its stdout, byte for byte) |
| `to_dataframe()` / `to_xarray()` | the tables (pandas) or the arrays (xarray) |
| `save(folder)` | the files the command writes, into `folder`; returns their paths |
| `plot()` | a matplotlib `Figure` (no pyplot: the caller's backend is untouched) |
| `summary()` | what the command prints without `--json` |
| `_repr_html_()` | the notebook view: paired modes with MAC and error, marked against validate's tolerance |

Nothing is written unless asked (`save`, or `out=` of `sweep` and `validate`, which write as they run), and no
progress is shown unless `progress=True`.  `import diskxval` itself stays light: the commands load on first use.

This page is generated from the docstrings: `python -m diskxval.workflows.api_doc`.
"""


def markdown() -> str:
    """The page: the introduction, then each command's signature and docstring."""
    from diskxval import COMMANDS
    from . import api
    parts = [INTRO]
    for name in COMMANDS:
        func = getattr(api, name)
        sig = str(inspect.signature(func))
        doc = inspect.cleandoc(func.__doc__ or "")
        parts.append(f"## dx.{name}{sig}\n\n```text\n{doc}\n```\n")
    return "\n".join(parts)


def write(path=None) -> Path:
    """Write :func:`markdown` to ``path`` (default: the checkout's docs/api.md)."""
    path = Path(path) if path is not None else Path(__file__).resolve().parents[1] / "docs" / "api.md"
    path.write_text(markdown())
    return path


if __name__ == "__main__":  # pragma: no cover
    print(f"wrote {write(sys.argv[1] if len(sys.argv) > 1 else None)}")
