"""Reduced assumed-mode model of the spinning disk / spindle / baseplate (paper section 2).

``reduced.build(case, system)`` returns a :class:`~reduced.model.ReducedModel` with
``matrices(speed_rpm)``, ``solve(speed_rpm)`` and ``campbell(speeds_rpm)``.
Modules, one idea each: ``polynomials`` (Jacobi, Gauss), ``disk_basis`` (R_n(r)),
``membrane`` (sigma_r, sigma_theta), ``disk`` (disk energies), ``beam_functions`` and
``baseplate`` (beam plate basis), ``plate`` (``build_plate``, picks the basis), ``plate_ritz`` and ``c1_space`` (Legendre plate
basis with static foot shapes, ``reduced.plate_basis``), ``spindle``, ``joint``, ``assemble``, ``solve``,
``energy``, ``observer``, ``sizing`` (the ``"auto"`` sizes from the band), ``model``.  Never imports ``fem`` or ``compare``.
"""
from .model import ReducedModel, build
from .sizing import Sizes, choose_sizes

__all__ = ["ReducedModel", "Sizes", "build", "choose_sizes"]
