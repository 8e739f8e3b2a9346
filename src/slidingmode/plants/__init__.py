"""Plants sharing one interface: ``rhs(t, x, u, w)``, ``output(t, x, u)``, ``kernel()``.

Generic plant types only; the seeds' plants live in :mod:`slidingmode.systems`.
"""
from slidingmode.plants._base import (LTI_ZOH_LAYOUT, BlockPlantKernel, CallablePlant,
                                      DiscretePlant, DiscretePlantKernel, LTIPlant,
                                      NonlinearPlant, Plant, PlantKernel, affine_map)
from slidingmode.plants._iosys import plant_to_iosys
from slidingmode.plants._structures import (MDOFStructure, natural_frequencies,
                                            rayleigh_from_frequencies)

__all__ = ["Plant", "LTIPlant", "NonlinearPlant", "DiscretePlant", "CallablePlant",
           "PlantKernel", "DiscretePlantKernel", "BlockPlantKernel", "LTI_ZOH_LAYOUT",
           "MDOFStructure", "natural_frequencies", "rayleigh_from_frequencies",
           "plant_to_iosys", "affine_map"]
