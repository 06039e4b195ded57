"""geodmp_drake: robot grinding skills learned from demonstrations (AL-DMP, Geo-DMP, force RBF on one shared
phase) and simulated in Drake.

The learning core (this package's top-level modules and :mod:`geodmp_drake.primitives`) needs only numpy and
scipy; Drake is imported by :mod:`geodmp_drake.systems`, :mod:`geodmp_drake.station` and the diagram builder.
"""
from .demonstration import Demonstration, read_csv, write_csv
from .resampling import resample_by_length
from .skill import GrindingSkill, SkillConfig, SkillRollout
from .smoothing import smooth
from .time_skill import TimeDmpSkill

__all__ = ["Demonstration", "GrindingSkill", "TimeDmpSkill", "SkillConfig", "SkillRollout", "read_csv", "write_csv",
           "smooth", "resample_by_length"]
__version__ = "0.1.0"
