"""Mesh generators and the stored meshes (meshio formats).

* :mod:`meshes.annulus` -- the disk annulus, boundary nodes on the circles, graded rings;
* :mod:`meshes.rectangle` -- the baseplate with the foot patch resolved;
* :mod:`meshes.check` -- read/write any meshio triangle mesh, with one-line errors;
* :mod:`meshes.outline` -- gmsh meshes of a general baseplate (``shape = "outline"``);
* :mod:`meshes.mesh_file` -- a baseplate from a user's mesh file and its named groups (``shape = "mesh"``);
* :mod:`meshes.ladder` -- the paper case's refinement ladder under ``meshes/ladder/``.

Example
-------
>>> from diskxval.meshes.annulus import standard_annulus
>>> p, t = standard_annulus(5.5e-3, 23e-3, 3e-3)
>>> p.shape[0]
2
"""
