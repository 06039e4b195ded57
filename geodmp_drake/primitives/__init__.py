"""Movement primitives: the method's (AL-DMP, Geo-DMP, force RBF) and the paper's baselines (Quat-DMP, Riemannian DMP)."""
from .al_dmp import AlDmp
from .dmp import DmpGains
from .force_rbf import ForceRbf
from .geo_dmp import GeoDmp
from .quat_dmp import QuatDmp
from .riemannian_dmp import RiemannianDmp

__all__ = ["AlDmp", "GeoDmp", "ForceRbf", "QuatDmp", "RiemannianDmp", "DmpGains"]
