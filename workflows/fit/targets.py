"""What a fit matches: a measured test, the FE model of the case, or a printed paper column.

Each target set lists target frequencies and pairs them with a model's :class:`diskxval.Modes`
(:meth:`TargetSet.match`), the pairing redone for every parameter vector:

* ``test`` (a UFF/CSV file through :func:`measured.source.load_test`): the case's MAC pairing on the
  test's own DOFs (:func:`compare.run.compare_modes`, ``a`` = test, ``b`` = model);
* ``fem``: the FE modes of the case at its start values, paired on the standard grid (``a`` = model,
  ``b`` = FE);
* ``paper:<column>`` (``analytical``, ``fem``, ``experiment``): the case's ``reference.rows`` of the
  system -- no shapes, so the project's one reference-matching rule
  :func:`compare.tables.match_reference` (same ``(n, s)`` or ``plate_mn`` label, within
  ``compare.freq_tol``, one-to-one) decides which model mode a printed value belongs to.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.compare.models import build_model
>>> case = load_case("paper-fit")
>>> t = load_targets("paper:analytical", case, "disk")
>>> [round(f) for f in t.frequency_hz]
[425, 425, 443, 543, 543, 993, 993]
>>> m = t.match(build_model(case, "disk", "reduced").solve(0.0))
>>> sum(j is not None for j, _ in m)
7
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.compare.observe import make_grid
from diskxval.compare.tables import REF_COLUMNS, match_reference, reference_source
from diskxval.case import Case
from diskxval.errors import CaseError

PAPER_PREFIX = "paper:"


@dataclass
class TargetSet:
    """Target frequencies [Hz] with labels, and how to pair them with a model's modes.

    Attributes
    ----------
    kind : str
        ``"test"``, ``"fem"`` or ``"paper:<column>"``.
    labels : list of str
    frequency_hz : ndarray
    speed_rpm : float
        Speed the model is solved at (the test's; 0 for paper and FE targets).
    has_shapes : bool
        Whether pairs carry a MAC (``1 - MAC`` terms possible).
    source : str
        File, ``fem``, or ``<reference source> <column>``.
    """
    kind: str
    labels: list
    frequency_hz: np.ndarray
    speed_rpm: float
    has_shapes: bool
    source: str
    case: Case = field(repr=False)
    system: str = ""
    _data: object = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.frequency_hz)

    def match(self, modes) -> list:
        """``(model mode index or None, MAC or None)`` for every target, paired afresh with ``modes``."""
        out = [(None, None)] * len(self)
        if self.kind == "test":
            from diskxval.compare.run import compare_modes
            test = self._data
            cmp = compare_modes(test.modes, modes, self.case, grid=test.grid)
            for p in cmp.pairs:
                out[p.a_index] = (p.b_index, p.mac)
        elif self.kind == "fem":
            from diskxval.compare.run import compare_modes
            cmp = compare_modes(modes, self._data, self.case)
            for p in cmp.pairs:
                out[p.b_index] = (p.a_index, p.mac)
        else:
            column, slot_ids = self._data
            rows = [{"f_a": float(modes.frequency_hz[i]), "f_b": None, "lab_a": modes.mode_dict(i), "lab_b": None}
                    for i in range(len(modes))]
            matched = match_reference(rows, self.case.reference, self.system, self.case.compare.freq_tol, self.case)
            for k, i in enumerate(slot_ids):
                out[k] = (matched[i][1], None)
        return out


class RecordedObserver:
    """An observer that keeps the maps it has given; pickled, it is those maps only.

    A FE observer holds its whole model (about 200 MB pickled for the paper disk); the FE targets
    are only ever observed on the case's standard grid, whose maps are a few hundred kB.  A Dask
    worker of a multi-start fit gets the recorded maps; asked at other points there, it refuses.

    Example
    -------
    >>> import numpy as np
    >>> class Line:
    ...     ndof = 2
    ...     def disk(self, r, theta): return np.vstack([r, theta]).T
    >>> obs = RecordedObserver(Line())
    >>> obs.disk(np.array([0.01]), np.array([0.5])).tolist()
    [[0.01, 0.5]]
    >>> import pickle
    >>> copy = pickle.loads(pickle.dumps(obs))
    >>> copy.disk(np.array([0.01]), np.array([0.5])).tolist()
    [[0.01, 0.5]]
    """

    def __init__(self, observer):
        self._observer, self.ndof, self._maps = observer, observer.ndof, {}

    def __getstate__(self):
        return dict(self.__dict__, _observer=None)

    def _map(self, name, *points):
        key = (name,) + tuple(np.asarray(a, float).tobytes() for a in points)
        if key not in self._maps:
            if self._observer is None:
                raise ValueError(f"fem targets: {name} map asked at points it was not recorded at (not the "
                                 "standard grid)")
            self._maps[key] = getattr(self._observer, name)(*points)
        return self._maps[key]

    def disk(self, r, theta):
        return self._map("disk", r, theta)

    def base(self, x, y):
        return self._map("base", x, y)

    def spindle(self):
        return self._map("spindle")


def load_targets(spec: str, case: Case, system: str, geometry=None, progress=None) -> TargetSet:
    """The target set ``spec`` names: a test file path, ``fem``, or ``paper:<column>``.

    Parameters
    ----------
    spec : str
        ``--to`` value.
    case : Case
        The case at its start values (the FE targets are solved for it; the test is mapped onto it).
    system : str
    geometry : str or Path, optional
        Test geometry TOML (default ``<stem>.toml`` beside the test).
    progress : diskxval.progress.Progress, optional

    Returns
    -------
    TargetSet

    Raises
    ------
    CaseError
        Unknown column, no reference rows of the system, missing or bad test file.
    """
    case.check_system(system)
    if spec.startswith(PAPER_PREFIX):
        return _paper(spec[len(PAPER_PREFIX):], case, system)
    if spec == "fem":
        from diskxval.compare.models import build_model
        from diskxval.progress import SILENT
        fe = build_model(case, system, "fem", progress or SILENT).solve(0.0)
        fe = dataclasses.replace(fe, observer=RecordedObserver(fe.observer))
        make_grid(case, system).observe(fe)       # the grid match() pairs on: recorded, so the targets pickle small
        labels = [lab.text for lab in fe.labels]
        return TargetSet("fem", labels, np.array(fe.frequency_hz, float), 0.0, True, "fem", case, system, fe)
    path = Path(spec)
    if not path.is_file():
        raise CaseError(f"--to {spec!r}: expected a test file (.uff/.unv/.csv), fem, or paper:COLUMN with "
                        f"COLUMN one of {', '.join(REF_COLUMNS)}")
    from diskxval.measured.source import load_test
    test = load_test(path, case, system, geometry)
    try:
        case.omega(test.modes.speed_rpm)
    except CaseError as exc:
        raise CaseError(f"{test.geometry.source}: speed_rpm: {exc}") from None
    labels = [f"test mode {m} ({lab.text})" for m, lab in zip(test.modes.info["mode_ids"], test.modes.labels)]
    return TargetSet("test", labels, np.array(test.modes.frequency_hz, float), float(test.modes.speed_rpm), True,
                     str(path), case, system, test)


def _paper(column: str, case: Case, system: str) -> TargetSet:
    from diskxval.compare.tables import reference_slots
    if column not in REF_COLUMNS:
        raise CaseError(f"--to paper:{column}: unknown column; expected one of {', '.join(REF_COLUMNS)}")
    if case.reference_dropped:  # a fit to published values starts from another drive on purpose: use them
        case = dataclasses.replace(case, reference=case.reference_other_drive)
    slots = reference_slots(case.reference, system, case)
    ids = [i for i, s in enumerate(slots) if s["values"][column] is not None]
    if not ids:
        raise CaseError(f"--to paper:{column}: case {case.name!r} has no reference value of system {system!r} "
                        f"in column {column} (for the case's conditions)")
    f = np.array([slots[i]["values"][column] for i in ids], float)
    labels = [f"{slots[i]['table']} {slots[i]['label']}".strip() for i in ids]
    src = f"{reference_source(case.reference)} {column}"
    return TargetSet(f"paper:{column}", labels, f, 0.0, False, src, case, system, (column, ids))
