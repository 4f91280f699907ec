"""The systems of the book, each built from its Pfaffian constraints and checked against them.

* :func:`unicycle` - seed eq. (2.16)-(2.17)
* :func:`kinematic_car` - rear-wheel drive car, seed eq. (2.18)-(2.19)
* :func:`car_with_trailer` - the car pulling one trailer (three rolling constraints); :func:`trailer_position`
* :func:`auv` - the underwater vehicle of seed Chapter 3, eq. (3.6)-(3.12)
"""

from .auv import auv, euler_rate_matrix, rotation_matrix, skew, vee
from .trailer import car_with_trailer, trailer_position
from .wheeled import kinematic_car, unicycle

__all__ = [
    "auv",
    "car_with_trailer",
    "euler_rate_matrix",
    "kinematic_car",
    "rotation_matrix",
    "skew",
    "trailer_position",
    "unicycle",
    "vee",
]
