"""Analyses of LIGGGHTS dumps (MDAnalysis ``AnalysisBase`` shape, SI units).

* :class:`tools.analysis.base.DumpAnalysis` -- the base (``_prepare``, ``_single_frame``,
  ``_conclude``, ``run(start, stop, step)``, ``results``)
* :mod:`tools.analysis.packing` -- :class:`Porosity`, :class:`CoordinationNumber`, regions
  and measurement spheres
"""
from .base import DumpAnalysis, as_atom_dump
from .packing import (BoxRegion, CylinderRegion, MeasurementSphere, Porosity, CoordinationNumber,
                      cap_volume, lens_volume, sphere_volume)

__all__ = ["DumpAnalysis", "as_atom_dump", "BoxRegion", "CylinderRegion", "MeasurementSphere",
           "Porosity", "CoordinationNumber", "cap_volume", "lens_volume", "sphere_volume"]
