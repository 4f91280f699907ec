"""The systems of the book, each built from its Pfaffian constraints and checked against them.

* :func:`unicycle` - seed eq. (2.16)-(2.17)
* :func:`kinematic_car` - rear-wheel drive car, seed eq. (2.18)-(2.19)
* :func:`auv` - the underwater vehicle of seed Chapter 3, eq. (3.6)-(3.12)
"""

from .auv import auv, euler_rate_matrix, rotation_matrix, skew, vee
from .wheeled import kinematic_car, unicycle

__all__ = ["auv", "euler_rate_matrix", "kinematic_car", "rotation_matrix", "skew", "unicycle", "vee"]
