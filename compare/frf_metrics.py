"""How alike two sets of FRFs are (issue 24, part 3): FRAC per output and input, CSAC and CSF per frequency, and
the peaks paired with their frequency and amplitude differences.

With ``a``, ``b`` the two models' FRFs (``a`` the reduced one, ``b`` the reference):

* FRAC (frequency response assurance criterion; Heylen, Lammens & Sas, *Modal Analysis Theory and Testing*,
  1997), one per (output, input) over the frequencies: ``|sum a b*|^2 / (sum |a|^2 sum |b|^2)`` — 1 for FRFs of the
  same shape whatever their scale;
* CSAC and CSF (cross-signature assurance and scale factors; Dascotte & Strobbe, IMAC 1999), one per frequency
  over the outputs (a column of the FRF matrix: the deflection shape): ``CSAC = |a^H b|^2 / (a^H a b^H b)``, the
  shape's likeness, and ``CSF = 2 |a^H b| / (a^H a + b^H b)``, the amplitude's (1 when equal, falling with a scale
  difference, whatever the shape);
* peaks: the local maxima of ``|b|`` above a share of its largest, each paired with ``a``'s nearest peak within
  half the distance to ``b``'s neighbours: the frequency difference and the amplitude ratio.

Example
-------
>>> import numpy as np
>>> a = np.array([[1.0, 2.0 + 1j, 1.0]]); b = 2 * a          # one output, three frequencies; b twice a
>>> [round(float(x), 12) for x in (frac(a, b)[0], csac(a, b)[0], csf(a, b)[0])]   # same shape; amplitudes 1 : 2
[1.0, 1.0, 0.8]
"""
from __future__ import annotations

import numpy as np

PEAK_SHARE = 0.05   #: a local maximum above this share of the reference's largest |H| is a peak


def frac(a, b) -> np.ndarray:
    """FRAC over the last axis (frequency): shape ``a.shape[:-1]``; 1 = the same shape."""
    a, b = np.asarray(a), np.asarray(b)
    num = np.abs(np.sum(a * b.conj(), axis=-1)) ** 2
    den = np.sum(np.abs(a) ** 2, axis=-1) * np.sum(np.abs(b) ** 2, axis=-1)
    return np.where(den > 0, num / np.where(den > 0, den, 1), np.nan)


def csac(a, b) -> np.ndarray:
    """CSAC per frequency, over the first axis (outputs) of ``(n_out, n_freq)`` arrays."""
    a, b = np.asarray(a), np.asarray(b)
    num = np.abs(np.sum(a.conj() * b, axis=0)) ** 2
    den = np.sum(np.abs(a) ** 2, axis=0) * np.sum(np.abs(b) ** 2, axis=0)
    return np.where(den > 0, num / np.where(den > 0, den, 1), np.nan)


def csf(a, b) -> np.ndarray:
    """CSF per frequency, over the first axis (outputs) of ``(n_out, n_freq)`` arrays."""
    a, b = np.asarray(a), np.asarray(b)
    num = 2 * np.abs(np.sum(a.conj() * b, axis=0))
    den = np.sum(np.abs(a) ** 2, axis=0) + np.sum(np.abs(b) ** 2, axis=0)
    return np.where(den > 0, num / np.where(den > 0, den, 1), np.nan)


def peak_indices(h, share: float = PEAK_SHARE) -> np.ndarray:
    """Indices of the local maxima of ``|h|`` above ``share`` of its largest (ascending)."""
    m = np.abs(h)
    return np.flatnonzero((m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:]) & (m[1:-1] >= share * m.max())) + 1


def peak_frequency(f, h, k: int) -> float:
    """The frequency of the peak of ``|h|`` at grid index ``k``, refined by the parabola through ``log |h|`` at
    ``k - 1, k, k + 1`` (any spacing): near a lightly damped resonance ``log |H|`` is close to a parabola, so a grid
    of a few lines per half-power bandwidth places the peak to a small share of its spacing.

    Example
    -------
    >>> import numpy as np
    >>> f = np.linspace(90.0, 110.0, 21)                              # 1 Hz lines
    >>> h = 1 / (101.3**2 - f**2 + 2j * 0.02 * 101.3 * f)             # peak at 101.3 sqrt(1 - 2 zeta^2)
    >>> k = int(np.argmax(abs(h))); float(f[k]), abs(peak_frequency(f, h, k) - 101.259) < 0.03
    (101.0, True)
    """
    f = np.asarray(f, float)
    if k <= 0 or k >= len(f) - 1:
        return float(f[k])
    y = np.log(np.abs(np.asarray(h)[k - 1:k + 2]))
    x = f[k - 1:k + 2] - f[k]
    c2, c1, _ = np.polyfit(x, y, 2)
    if not c2 < 0:
        return float(f[k])
    return float(f[k] + np.clip(-c1 / (2 * c2), x[0], x[2]))


def peak_pairs(f, a, b) -> list:
    """The reference's peaks (``b``) paired with ``a``'s: ``[{"frequency_hz", "ref_frequency_hz",
    "frequency_error_pct", "amplitude_ratio"}]``; a reference peak without a partner has ``frequency_hz`` None.

    A partner is ``a``'s peak nearest in frequency, within half the distance to the reference's neighbouring peaks;
    the frequencies are refined between the grid lines (:func:`peak_frequency`).
    """
    f = np.asarray(f, float)
    kb, ka = peak_indices(b), peak_indices(a)
    out = []
    for j, k in enumerate(kb):
        lo = (f[k] - f[kb[j - 1]]) / 2 if j > 0 else np.inf
        hi = (f[kb[j + 1]] - f[k]) / 2 if j + 1 < len(kb) else np.inf
        cand = [i for i in ka if -lo <= f[i] - f[k] <= hi]
        fb = peak_frequency(f, b, k)
        row = {"ref_frequency_hz": fb, "frequency_hz": None, "frequency_error_pct": None, "amplitude_ratio": None}
        if cand:
            i = min(cand, key=lambda i: abs(f[i] - f[k]))
            fa = peak_frequency(f, a, i)
            row.update(frequency_hz=fa, frequency_error_pct=100 * (fa / fb - 1),
                       amplitude_ratio=float(abs(a[i]) / abs(b[k])))
        out.append(row)
    return out
