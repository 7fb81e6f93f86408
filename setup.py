"""Package discovery for the one ``diskxval.*`` namespace.

The repository keeps the user's top-level layout (``reduced/``, ``fem/``, ``compare/``, ``meshes/``, ...), and
every folder installs under ``diskxval.``: ``fem/`` is ``diskxval.fem``, ``workflows/sweep/`` is
``diskxval.workflows.sweep``.  No bare ``fem`` or ``compare`` is installed (they would collide with unrelated
distributions of those names).  The sub-packages are found, not listed, so a new folder with an
``__init__.py`` is packaged without editing this file; ``tests/test_packaging.py`` checks the wheel.
Everything else is in ``pyproject.toml``.
"""
from setuptools import find_packages, setup

#: the top-level folders that install under ``diskxval.`` (``diskxval/`` itself is the namespace's root)
SUBPACKAGE_ROOTS = ("reduced", "fem", "compare", "meshes", "workflows", "measured")

package_dir = {"diskxval": "diskxval", **{f"diskxval.{root}": root for root in SUBPACKAGE_ROOTS}}
packages = ["diskxval", *(f"diskxval.{p}" for p in find_packages("diskxval"))]
for root in SUBPACKAGE_ROOTS:
    packages += [f"diskxval.{root}", *(f"diskxval.{root}.{p}" for p in find_packages(root))]

setup(package_dir=package_dir, packages=packages)
