"""A baseplate from a user's mesh file (``[baseplate] shape = "mesh"``): the reader lives in the core package,
:mod:`diskxval.plate_mesh_file` (the case's checks need it), and the foot-patch quadrature in
:mod:`diskxval.foot_patch`; their names are importable from here too.

Example
-------
>>> callable(read_plate_mesh) and callable(read_mesh_file) and callable(patch_quadrature)
True
"""
from diskxval.foot_patch import patch_quadrature  # noqa: F401
from diskxval.plate_mesh_file import (Group, MeshFile, PlateMesh, check_plate_mesh, mesh_digest,  # noqa: F401
                                      read_mesh_file, read_plate_mesh)
