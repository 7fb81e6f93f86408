"""The thickness study on a general baseplate (``shape = "outline"``): the thickness factor applied to the plate and
its regions, the modal files of the scaled plates, and the rigid limit the supports allow (docs/baseplates.md,
"Thickness study on a general plate").  The sweep itself is :mod:`diskxval.workflows.thickness_study`'s.
"""
from __future__ import annotations

import math

import numpy as np

from diskxval.case import Case, CaseError, case_from_dict
from diskxval.plate_geometry import plate_box
from diskxval.progress import SILENT, Progress

#: the thickness sweep's "rigid" plate: foot stiffness this many times the rotor's support stiffness

RIGID_RATIO = 1000.0
#: below this ratio at the thickest allowed plate the rigid-base limit is reported, not checked
RIGID_RATIO_MIN = 100.0
#: the thinnest plate of the sweep relative to the case's thickness
THIN_FACTOR = 0.75


def plan_points(lo: float, hi: float, h_case: float, n_reduced: int, n_fem: int) -> tuple:
    """The sweep's thicknesses: ``n_reduced`` log-spaced from ``lo`` to ``hi``, the one nearest ``h_case`` moved
    onto it, and the FE's subset (ends, the case, between: the same values, so each FE point pairs with a
    reduced solve)."""
    hs = np.geomspace(lo, hi, n_reduced)
    k_case = 1 + int(np.argmin(np.abs(np.log(hs[1:-1] / h_case))))
    hs[k_case] = h_case
    pick = sorted(set(np.round(np.linspace(0, n_reduced - 1, n_fem - 1)).astype(int).tolist()) | {k_case})
    return [float(h) for h in hs], [float(hs[k]) for k in pick]


# a general plate: one factor on every thickness ---------------------------------------------------------
def thickness_unscalable(case: Case) -> str:
    """Why the thickness study cannot scale this plate's thickness ("" when it can).

    A mesh file's ``thickness`` cell field gives every triangle its ``h`` in place of the plate's, and it lives
    in the file, which a case override cannot scale (writing a scaled copy of the user's mesh would rewrite its
    groups in another format); scaling the plate's ``h`` alone would then change nothing but the regions.
    """
    p = case.baseplate
    if p.shape == "mesh":
        from diskxval.meshes.mesh_file import read_mesh_file
        if read_mesh_file(p.mesh).thickness is not None:
            return (f"baseplate.mesh = {p.mesh!r}: its 'thickness' cell field sets the plate's thickness and lives "
                    "in the file; the thickness study scales baseplate.h and the regions' h only")
    return ""


def thickness_scaled(case: Case, factor: float) -> Case:
    """The case with the plate's ``h`` and every region's ``h`` (that sets one) times ``factor``.

    A rectangle has one thickness: the result is ``baseplate.h = factor h``.  A general plate's regions of
    another material keep their unset ``h`` (the plate's own, so it scales too).  A ``reduced.plate_file`` the
    case gives describes its own plate only (its fingerprint refuses any other), so it is dropped and the
    reduced model's modal baseplate is written from the FE for each thickness
    (:func:`diskxval.compare.models.fe_modal_baseplate`, one file per plate).

    Example
    -------
    >>> from diskxval import load_case
    >>> c = thickness_scaled(load_case("hdd35-cast"), 2.0)
    >>> c.baseplate.h, [r.h for r in c.baseplate.regions]
    (0.005, [0.01])
    """
    p = case.baseplate
    if factor == 1.0:
        return case if p.shape == "rectangle" or not case.reduced.plate_file else _without_plate_file(case)
    if p.shape == "rectangle":
        return case.with_overrides([f"baseplate.h={factor * p.h!r}"])
    data = case.to_dict()
    plate = data["baseplate"]
    plate["h"] = factor * p.h
    plate["regions"] = [dict(r, h=factor * r["h"]) if "h" in r else r for r in plate.get("regions", [])]
    data["reduced"]["plate_file"] = ""
    return case_from_dict(data, source=case.name)


def _without_plate_file(case: Case) -> Case:
    data = case.to_dict()
    data["reduced"]["plate_file"] = ""
    return case_from_dict(data, source=case.name)


def _thickest(plate) -> float:
    """The largest thickness anywhere on the plate [m]: its own ``h`` or a region's."""
    return max([plate.h] + [r.h for r in plate.regions if not math.isnan(r.h)])


def _support_points(plate, sup) -> np.ndarray:
    """(n, 2) points [m] a support holds: a point's location (a mesh group's nodes), samples of a curve."""
    if plate.shape == "mesh" and isinstance(sup.at if sup.kind == "point" else sup.on, str) and \
            (sup.at if sup.kind == "point" else sup.on).startswith("group:"):
        from diskxval.meshes.mesh_file import read_mesh_file
        mf = read_mesh_file(plate.mesh)
        g = mf.groups[(sup.at if sup.kind == "point" else sup.on).partition(":")[2]]
        return mf.p[:, np.unique(np.concatenate([g.lines.ravel(), g.nodes]).astype(int))].T
    if sup.kind == "point":
        return np.array([sup.at], float)
    what, _, k = sup.on.partition(":")
    if sup.on == "outline":
        return np.array(plate.outline.samples(), float)
    if what == "hole":
        return np.array(plate.holes[int(k)].samples(), float)
    pts = plate.outline.points            # edge:K, a straight edge: its two ends
    return np.array([pts[int(k)], pts[(int(k) + 1) % len(pts)]], float)


def support_limit(case: Case) -> dict:
    """What the supports let the foot's stiffness become however thick the plate is.

    The plate's rigid-body motions ``w = a + b x + c y`` are held by its rigid supports alone when a clamped
    curve is among them (it fixes ``w`` and both slopes) or the points that rigid points and simply supported
    curves hold are not all on one line.  Then a thick plate tends to a rigid base.  Otherwise the plate rests
    (partly) on springs: however thick, it is a rigid body on them, and since stiffening the plate can only
    stiffen the foot, the rigid plate on the springs bounds the foot's stiffness from above —
    ``K = sum kz v v^T + ktheta diag(0, 1, 1)`` with ``v = (1, x - xi, y - zeta)`` per spring, restricted to the
    motions the rigid supports leave free, and inverted for the foot's compliance.

    Returns
    -------
    dict
        ``holds`` (bool), ``why`` (words), ``springs`` (count), ``bound``: ``axial`` [N/m], ``tilt`` [N m/rad]
        (``inf`` when ``holds``; 0 for a direction nothing holds), ``bound_ratio`` (the softer ratio to the
        rotor's ``kz``, ``k_theta``).
    """
    p, j, r = case.baseplate, case.joint, case.rotor
    x0, y0, x1, y1 = plate_box(p)
    size = max(x1 - x0, y1 - y0)
    rigid, springs, K, clamped = [], 0, np.zeros((3, 3)), []
    for sup in p.supports:
        pts = _support_points(p, sup)
        if sup.kind == "clamped":
            clamped.append(sup.on)
            continue
        if sup.kind == "point":
            kz = 0.0 if math.isnan(sup.kz) else sup.kz
            kt = 0.0 if math.isnan(sup.ktheta) else sup.ktheta
            for x, y in pts:
                v = np.array([1.0, x - j.xi, y - j.zeta])
                K += kz * np.outer(v, v) + kt * np.diag([0.0, 1.0, 1.0])
            springs += len(pts) if kz or kt else 0
            if not math.isnan(sup.kz):
                continue        # w on a spring; a rigid point (kz unset) holds w whatever its ktheta
        rigid.append(pts)
    V = (np.column_stack([np.ones(sum(len(q) for q in rigid)), (np.vstack(rigid) - (j.xi, j.zeta)) / size])
         if rigid else np.zeros((0, 3)))
    sv = np.linalg.svd(V, compute_uv=False) if len(V) else np.zeros(0)
    rank = int(np.sum(sv > 1e-9 * sv.max())) if len(sv) else 0
    if clamped or rank == 3:
        why = f"a clamped curve ({clamped[0]}) holds it" if clamped else "its rigid supports are not all on one line"
        return {"holds": True, "why": why, "springs": springs,
                "bound": {"axial": math.inf, "tilt": math.inf}, "bound_ratio": math.inf}
    # the motions the rigid supports leave free (the null space of their rows), in (w, w_x, w_y) at the foot
    _, _, vt = np.linalg.svd(np.vstack([V * (1, size, size), np.zeros((3, 3))]))
    P = vt[rank:].T
    Kr = P.T @ K @ P
    ev = np.linalg.eigvalsh(Kr)
    if ev.min() <= 1e-12 * max(ev.max(), 1e-300):
        bound = {"axial": 0.0, "tilt": 0.0}     # a motion nothing holds: the foot has no stiffness in it
    else:
        G = P @ np.linalg.solve(Kr, P.T)
        bound = {"axial": float(1 / G[0, 0]) if G[0, 0] > 0 else math.inf,
                 "tilt": 1 / float(np.linalg.eigvalsh(G[1:, 1:]).max())}
    why = (f"{springs} of its supports are springs" + (f", and its {len(rigid)} rigid support(s) lie on one line"
                                                       if rigid else ", and no support is rigid"))
    return {"holds": False, "why": why, "springs": springs, "bound": bound,
            "bound_ratio": float(min(bound["axial"] / r.kz, bound["tilt"] / r.k_theta))}


def modal_foot_stiffness(case: Case, progress: Progress = SILENT) -> dict:
    """Static stiffness of a general plate under the foot, from the FE's modal baseplate file of this plate.

    The file's ``static_flexibility`` is the exact static compliance ``G = L K^-1 L^T`` of the FE plate with its
    supports (springs included), so no modal truncation enters: axial ``1 / G_ww``, tilt the inverse of the
    larger eigenvalue of the slopes' block (the softer axis in any direction).  The file is the one the reduced
    model reads for this plate (:func:`diskxval.compare.models.fe_modal_baseplate`): no extra FE solve.

    Returns
    -------
    dict
        ``axial`` [N/m], ``tilt`` [N m/rad].
    """
    import xarray as xr
    from diskxval.compare.models import fe_modal_baseplate
    path = fe_modal_baseplate(case, "base", progress).reduced.plate_file
    with xr.open_dataset(path, engine="scipy") as ds:
        G = np.asarray(ds["static_flexibility"].values, float)
    return {"axial": float(1 / G[0, 0]), "tilt": 1 / float(np.linalg.eigvalsh(G[1:, 1:]).max())}


def general_thickness_plan(case: Case, n_reduced: int, n_fem: int, progress: Progress) -> dict:
    """:func:`thickness_plan` of a general plate: factors on every thickness, the plate's own ``h`` listed.

    The top factor: with rigid supports that hold the plate (:func:`support_limit`), the one that makes the foot
    ``RIGID_RATIO`` times stiffer than the rotor's supports by the ``s^3`` law (exact when no support is a
    spring: stiffness ~ h^3 everywhere), capped where the thickest part reaches 95 % of the thin-plate limit
    ``min(box sides) / 5`` (:func:`diskxval.plate_geometry.plate_box`, in place of ``min(La, Lb)``);
    without such supports, the cap (no thickness makes the base rigid; the sweep shows where it levels off).
    Either way the ratio at the top is measured from that plate's own modal file, which the sweep needs anyway.

    Returns
    -------
    dict
        The rectangle's keys, and ``general`` (True), ``factor_rigid`` (the top factor), ``factors_reduced``,
        ``factors_fem``, ``h_thickest`` (the thickest part at the case's thickness), ``stiffness_rigid`` (measured at
        the top), ``supports`` (:func:`support_limit`), ``ratio_law`` (what ``s^3`` would have predicted).
    """
    why = thickness_unscalable(case)
    if why:
        raise CaseError(why)
    p, r = case.baseplate, case.rotor
    at = thickness_cases(case, (), progress)
    k = modal_foot_stiffness(at(p.h), progress)
    ratio_case = min(k["axial"] / r.kz, k["tilt"] / r.k_theta)
    x0, y0, x1, y1 = plate_box(p)
    limit = min(x1 - x0, y1 - y0) / 5
    thickest = _thickest(p)
    cap = 0.95 * limit / thickest
    sup = support_limit(case)
    s_target = (RIGID_RATIO / ratio_case) ** (1 / 3) if sup["holds"] else math.inf
    s_rigid = max(min(s_target, cap), 1.0)
    hs, fe = plan_points(THIN_FACTOR * p.h, s_rigid * p.h, p.h, n_reduced, n_fem)
    s_rigid = hs[-1] / p.h    # the factor of the thickest plate as solved (the sweep's own value)
    k_rigid = modal_foot_stiffness(at(hs[-1]), progress)
    return {"reduced": hs, "fem": fe, "h_case": p.h, "h_rigid": hs[-1],
            "ratio_case": ratio_case, "ratio": min(k_rigid["axial"] / r.kz, k_rigid["tilt"] / r.k_theta),
            "ratio_law": ratio_case * s_rigid ** 3, "capped": s_target > cap, "limit": limit,
            "stiffness_case": k, "stiffness_rigid": k_rigid, "target_ratio": RIGID_RATIO,
            "general": True, "factor_rigid": s_rigid, "factors_reduced": [h / p.h for h in hs],
            "factors_fem": [h / p.h for h in fe], "h_thickest": thickest, "supports": sup}


def thickness_cases(case: Case, planned=(), progress: Progress = SILENT) -> callable:
    """``h -> case`` at the plate's own thickness ``h``: ``baseplate.h`` on a rectangle, the factor ``h / h_case`` on
    every thickness of a general plate (:func:`thickness_scaled`).

    A thickness within 1e-12 of a planned one (the tracker's ``h_0 exp(u)`` rounds) is taken as that one, so the
    reduced solve, the FE point and the plan's stiffness at one thickness share a plate, hence one modal file.
    A general plate without springs gets its modal file by exact scaling (:func:`_scaled_modal_file`), so the
    tracker's probes cost no FE solve; with springs each thickness is its own FE solve
    (:func:`diskxval.compare.models.fe_modal_baseplate`).
    """
    if case.baseplate.shape == "rectangle":
        return lambda h: case.with_overrides([f"baseplate.h={h!r}"])
    why = thickness_unscalable(case)
    if why:
        raise CaseError(why)
    planned = sorted(set(float(h) for h in planned) | {case.baseplate.h})
    scalable = not has_springs(case.baseplate)

    def at(h):
        near = min(planned, key=lambda q: abs(q - h))
        h = near if abs(near - h) <= 1e-12 * near else h
        c = thickness_scaled(case, 1.0 if h == case.baseplate.h else h / case.baseplate.h)
        if not scalable:
            return c
        return c.with_overrides(["reduced.plate=modal",
                                 f"reduced.plate_file={_scaled_modal_file(case, h / case.baseplate.h, progress)}"])
    return at


def has_springs(plate) -> bool:
    """Whether any support is a spring (``kz`` or ``ktheta``): then the plate's stiffness is not ~ ``h^3``."""
    return any(not (math.isnan(sp.kz) and math.isnan(sp.ktheta)) for sp in plate.supports if sp.kind == "point")


_SCALED_FILES: dict = {}   #: (scaled plate, joint, fem settings) -> path, in a folder of this process removed at exit
_SCALED_FOLDER: list = []  #: that folder, made on first use


def _scaled_modal_file(case: Case, factor: float, progress: Progress = SILENT) -> str:
    """The modal baseplate file of the plate with every thickness times ``factor``, scaled from the FE's file of
    the case's own plate: exact when no support is a spring.

    Kirchhoff bending stiffness is ``E h^3 / 12 (1 - nu^2)`` and mass ``rho h`` in every cell, and rigid supports
    are homogeneous conditions, so ``K(s) = s^3 K``, ``M(s) = s M``: the frequencies go as ``s``, the
    mass-normalised shapes (their foot averages and grid) as ``s^-1/2`` and the static flexibility as ``s^-3``
    (measured against a file written at ``s = 2.7``: within 1e-11 Morley, 1e-9 Argyris).  One FE solve then
    serves every thickness the tracker visits, its probes included (about 80 on hdd35-cast with rigid screws).
    """
    import atexit
    import shutil
    import tempfile
    import xarray as xr
    from diskxval.compare.models import fe_modal_baseplate
    from diskxval.io import atomic_path
    from diskxval.plate_geometry import plate_fingerprint
    scaled = thickness_scaled(case, factor).baseplate
    key = (scaled, case.joint, case.fem)
    if key not in _SCALED_FILES:
        source = fe_modal_baseplate(thickness_scaled(case, 1.0), "base", progress).reduced.plate_file
        with xr.open_dataset(source, engine="scipy") as ds:
            ds = ds.load()
        if not _SCALED_FOLDER:
            _SCALED_FOLDER.append(tempfile.mkdtemp(prefix="diskxval-thickness-"))
            atexit.register(shutil.rmtree, _SCALED_FOLDER[0], True)
        out = ds.copy()
        out["frequency_hz"] = ds["frequency_hz"] * factor
        out["foot_shape"] = ds["foot_shape"] / math.sqrt(factor)
        out["grid_w"] = ds["grid_w"] / math.sqrt(factor)
        out["static_flexibility"] = ds["static_flexibility"] / factor**3
        for name in ("frequency_hz", "foot_shape", "grid_w", "static_flexibility"):
            out[name].attrs = ds[name].attrs
        out.attrs = dict(ds.attrs, baseplate=plate_fingerprint(scaled),
                         source=f"{ds.attrs.get('source', '')}, every thickness x {factor:.6g} (exact scaling, no "
                                "springs)")
        path = f"{_SCALED_FOLDER[0]}/baseplate-{len(_SCALED_FILES)}.nc"
        with atomic_path(path) as tmp:
            out.to_netcdf(tmp, engine="scipy")
        _SCALED_FILES[key] = path
    return _SCALED_FILES[key]


