"""Mode shapes to ``.vtu`` (ParaView, pyvista) with meshio, written atomically.

Each part present (disk, baseplate) becomes one triangle mesh in space
coordinates -- the disk centred at the foot ``(xi, zeta)`` -- with one real
point field per mode, ``mode_<k>_re``/``mode_<k>_im``: the absolute transverse
displacement at the nodes (through the model's Observer, not raw DOFs).

Example
-------
>>> import diskxval
>>> from diskxval import fem
>>> case = diskxval.load_case("paper", ["fem.mesh_size=3e-3"])
>>> modes = fem.build(case, "disk").solve(n_modes=2)
>>> import tempfile, os
>>> write_vtu(modes, os.path.join(tempfile.mkdtemp(), "disk_modes.vtu")).name
'disk_modes.vtu'
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from diskxval.io import atomic_path


def _model(modes):
    m = getattr(modes.observer, "_m", None)
    if m is None:
        raise ValueError("write_vtu: these modes do not come from the FE model (no mesh)")
    return m


def write_vtu(modes, path) -> Path:
    """Write FE mode shapes to a ``.vtu`` file.

    Parameters
    ----------
    modes : diskxval.Modes
        FE modes (``model="fem"``).
    path : str or Path
        Output file; the folder is created.

    Returns
    -------
    Path
        The written file.
    """
    import meshio
    model = _model(modes)
    case = model.case
    pts, cells, fields = [], [], {}
    offset = 0
    parts = []
    if model.disk is not None:
        mesh = model.disk.mesh
        r, th = np.hypot(*mesh.p), np.arctan2(mesh.p[1], mesh.p[0])
        xyz = np.column_stack([mesh.p[0] + case.joint.xi, mesh.p[1] + case.joint.zeta,
                               np.full(mesh.p.shape[1], case.joint.l)])
        parts.append((xyz, mesh.t, modes.disk_w(r, th), 0))
    if model.base is not None:
        mesh = model.base.mesh
        xyz = np.column_stack([mesh.p[0], mesh.p[1], np.zeros(mesh.p.shape[1])])
        parts.append((xyz, mesh.t, modes.base_w(mesh.p[0], mesh.p[1]), 1))
    values, part_id = [], []
    for xyz, t, w, pid in parts:
        pts.append(xyz)
        cells.append(t.T + offset)
        values.append(w)
        part_id.append(np.full(len(xyz), pid))
        offset += len(xyz)
    w = np.vstack(values)
    for k in range(len(modes)):
        fields[f"mode_{k}_re"] = w[:, k].real
        fields[f"mode_{k}_im"] = w[:, k].imag
    fields["part"] = np.concatenate(part_id).astype(float)  # 0 disk, 1 baseplate
    out = meshio.Mesh(np.vstack(pts), [("triangle", np.vstack(cells).astype(np.int64))], point_data=fields,
                      field_data={f"frequency_hz_{k}": np.array([f]) for k, f in enumerate(modes.frequency_hz)})
    with atomic_path(path) as tmp:
        meshio.write(str(tmp), out)
    return Path(path)
