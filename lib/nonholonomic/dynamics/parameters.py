"""The torpedo's data: geometry, fluid, hydrodynamic coefficients, fins, propeller and current.

The numbers are those of the torpedo-shaped vehicle based on the REMUS 100 platform in Fossen's
*Handbook of Marine Craft Hydrodynamics and Motion Control* (2nd ed., Wiley 2021, Sec. 8.4.2) and in his
public Python Vehicle Simulator (``vehicles/torpedo.py``, ``lib/actuator.py``); the propeller
coefficients are his linear fits of the Wageningen B-series (Allen, Vorus and Prestero, OCEANS 2000).
Everything here is data; the formulas that use it live in the neighbouring modules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["FIN_NAMES", "Fin", "Propeller", "TorpedoParameters", "hoerner_cross_flow_coefficient"]

#: The fins in the reference simulator's control order.
FIN_NAMES = ("top rudder", "bottom rudder", "starboard stern plane", "port stern plane")

# Hoerner's 2-D cross-flow drag coefficient of a section of beam B and draft T, as a function of B / (2 T)
# (digitized curve, Hoerner 1965; the table of Fossen's MSS toolbox).
_HOERNER_B_OVER_2T = (
    0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336,
    0.9880, 1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031,
)  # fmt: skip
_HOERNER_CD = (
    1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796,
    0.8284, 0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593,
)  # fmt: skip


def hoerner_cross_flow_coefficient(beam: float, draft: float) -> float:
    """Hoerner's 2-D cross-flow drag coefficient, interpolated in ``beam / (2 draft)``.

    Outside the digitized range the end values are used.

    Parameters
    ----------
    beam : float
        Width B of the section (m).
    draft : float
        Draft T of the section (m), positive.

    Examples
    --------
    >>> round(hoerner_cross_flow_coefficient(0.19, 0.19), 4)   # a circular section
    1.1977
    """
    return float(np.interp(beam / (2.0 * draft), _HOERNER_B_OVER_2T, _HOERNER_CD))


@dataclass(frozen=True)
class Fin:
    """One tail fin: a lifting surface at ``(x, c cos a, c sin a)`` whose lift is normal to its plane.

    ``angle`` (rad) places the fin around the body's x axis, measured from +y towards +z (0: the
    fin on +y, pi/2: on +z (the bottom)); the lift of a positive deflection ``delta`` is
    ``f = 1/2 rho S C_L delta U_plane^2`` along ``(0, sin a, -cos a)``.

    Parameters
    ----------
    name : str
        Used in labels (see :data:`FIN_NAMES`).
    area : float
        Planform area S_fin (m^2).
    lift_coefficient : float
        C_L per radian of deflection.
    x : float
        Longitudinal position of the centre of pressure (m), negative aft.
    radius : float
        Distance of the centre of pressure from the x axis (m).
    angle : float
        Placement around the x axis (rad), from +y towards +z.

    Examples
    --------
    >>> fin = TorpedoParameters().fins[0]
    >>> fin.name, fin.x, fin.radius
    ('top rudder', -0.8, 0.1)
    >>> fin.position.round(6).tolist(), fin.direction.round(6).tolist()   # at 270 deg: on top, lift to -y
    ([-0.8, -0.0, -0.1], [0.0, -1.0, 0.0])
    """

    name: str
    area: float  #: S_fin (m^2)
    lift_coefficient: float  #: C_L per radian of deflection
    x: float  #: longitudinal position of the centre of pressure (m), negative aft
    radius: float  #: distance of the centre of pressure from the x axis (m)
    angle: float  #: placement around the x axis (rad)

    @property
    def position(self) -> np.ndarray:
        """Centre of pressure in body axes (m)."""
        return np.array([self.x, self.radius * math.cos(self.angle), self.radius * math.sin(self.angle)])

    @property
    def direction(self) -> np.ndarray:
        """Unit direction of the lift of a positive deflection, in body axes."""
        return np.array([0.0, math.sin(self.angle), -math.cos(self.angle)])


@dataclass(frozen=True)
class Propeller:
    """A single-screw propeller: thrust and roll moment from linearized K_T(J_a), K_Q(J_a).

    Parameters
    ----------
    diameter : float, optional
        D (m), 5.5 inches.
    thrust_deduction : float, optional
        t: the body feels ``(1 - t)`` times the thrust.
    wake_factor : float, optional
        The advance speed is ``V_a = wake_factor * U``.
    kt_0, kq_0 : float, optional
        K_T and K_Q at ``J_a = 0``.
    kt_max, kq_max : float, optional
        K_T and K_Q at ``J_a = ja_max``.
    ja_max : float, optional
        The advance number at 2.5 m/s and 1525 rpm.
    roll_scale : float, optional
        Factor of the propeller's roll moment (the reference takes 1/10 to match trials).
    n_max : float, optional
        rpm limit.
    time_constant : float, optional
        T_n (s) of the first-order lag of the rpm.

    Examples
    --------
    >>> pr = Propeller()
    >>> pr.diameter, pr.n_max, pr.time_constant
    (0.14, 1525.0, 0.1)
    >>> Propeller(n_max=1200.0) == TorpedoParameters().propeller
    False
    >>> TorpedoParameters().propeller.n_max
    1525.0
    """

    diameter: float = 0.14  #: D (m), 5.5 inches
    thrust_deduction: float = 0.1  #: t
    wake_factor: float = 0.944  #: V_a = wake_factor * U
    kt_0: float = 0.4566  #: K_T at J_a = 0
    kq_0: float = 0.0700  #: K_Q at J_a = 0
    kt_max: float = 0.1798  #: K_T at J_a = ja_max
    kq_max: float = 0.0312  #: K_Q at J_a = ja_max
    ja_max: float = 0.6632  #: advance number at 2.5 m/s and 1525 rpm
    roll_scale: float = 0.1  #: the reference scales the propeller's roll moment by 1/10 to match trials
    n_max: float = 1525.0  #: rpm limit
    time_constant: float = 0.1  #: T_n (s)


def _default_fins(half_length: float) -> tuple[Fin, ...]:
    # the reference's placement: port plane at 0 deg, bottom rudder at 90, starboard plane at 180,
    # top rudder at 270 (degrees around x from +y towards +z), 0.1 m from the axis, at the tail
    s_fin, cl_rudder, cl_plane, c = 0.00665, 0.5, 0.7, 0.1
    d = math.pi / 180.0
    return (
        Fin(FIN_NAMES[0], s_fin, cl_rudder, -half_length, c, 270 * d),
        Fin(FIN_NAMES[1], s_fin, cl_rudder, -half_length, c, 90 * d),
        Fin(FIN_NAMES[2], s_fin, cl_plane, -half_length, c, 180 * d),
        Fin(FIN_NAMES[3], s_fin, cl_plane, -half_length, c, 0.0),
    )


@dataclass(frozen=True)
class TorpedoParameters:
    """Every number of the torpedo model (SI units, angles in radians).

    Derived quantities (mass, inertia, areas) are properties, so a changed length or diameter
    changes them consistently.  Use :func:`dataclasses.replace` (or :meth:`with_current`) for variants.

    Parameters
    ----------
    length : float, optional
        L (m).
    diameter : float, optional
        Cylinder diameter D (m).
    rho : float, optional
        Water density (kg/m^3).
    gravity : float, optional
        g (m/s^2).
    r_bg : tuple of 3 float, optional
        Centre of gravity from the CO (m).
    r_bb : tuple of 3 float, optional
        Centre of buoyancy from the CO (m).
    buoyancy_ratio : float, optional
        B / W (1: neutrally buoyant).
    drag_coefficient : float, optional
        C_d of the hull on its frontal area (Allen et al. 2000).
    roll_added_inertia_ratio : float, optional
        ``A_44 = ratio * I_x``.
    t_surge : float, optional
        Linear surge damping time constant (s).
    t_sway : float, optional
        Linear sway (and heave) damping time constant (s).
    zeta_roll : float, optional
        Relative damping in roll.
    zeta_pitch : float, optional
        Relative damping in pitch.
    t_yaw : float, optional
        Linear yaw damping time constant (s).
    linear_damping_decay : float, optional
        Surge and sway linear damping scale with ``exp(-decay * U_r)``.
    oswald_efficiency : float, optional
        e in the induced drag ``C_L^2 / (pi e AR)``.
    cross_flow_strips : int, optional
        Strips of the cross-flow drag integral.
    munk_terms : bool, optional
        Keep the added-mass Coriolis terms the reference drops (see :mod:`~.coriolis`).
    fin_time_constant : float, optional
        T_delta (s) of the fins' first-order lag.
    fin_limit : float, optional
        ``|delta| <= fin_limit`` (rad), 15 degrees.
    fins : tuple of Fin, optional
        The four tail fins, in the order of :data:`FIN_NAMES`.
    propeller : Propeller, optional
        The propeller.
    current_speed : float, optional
        V_c (m/s), horizontal, constant in the NED frame.
    current_direction : float, optional
        beta_c (rad), the direction the current flows to, from north.

    Examples
    --------
    >>> p = TorpedoParameters()
    >>> round(p.mass, 2), round(p.length, 2), round(p.diameter, 2)
    (31.04, 1.6, 0.19)
    >>> from dataclasses import replace
    >>> round(replace(p, length=2.0).mass, 2)    # derived quantities follow the geometry
    38.8
    """

    length: float = 1.6  #: L (m)
    diameter: float = 0.19  #: cylinder diameter (m)
    rho: float = 1026.0  #: water density (kg/m^3)
    gravity: float = 9.81  #: (m/s^2)
    r_bg: tuple[float, float, float] = (0.0, 0.0, 0.02)  #: centre of gravity from the CO (m)
    r_bb: tuple[float, float, float] = (0.0, 0.0, 0.0)  #: centre of buoyancy from the CO (m)
    buoyancy_ratio: float = 1.0  #: B / W (neutrally buoyant)
    drag_coefficient: float = 0.42  #: C_d of the hull on its frontal area (Allen et al. 2000)
    roll_added_inertia_ratio: float = 0.3  #: A_44 = ratio * I_x
    t_surge: float = 20.0  #: linear surge damping time constant (s)
    t_sway: float = 20.0  #: linear sway (and heave) damping time constant (s)
    zeta_roll: float = 0.3  #: relative damping in roll
    zeta_pitch: float = 0.8  #: relative damping in pitch
    t_yaw: float = 1.0  #: linear yaw damping time constant (s)
    linear_damping_decay: float = 3.0  #: surge and sway linear damping scale with exp(-decay * U_r)
    oswald_efficiency: float = 0.7  #: e in the induced drag C_L^2 / (pi e AR)
    cross_flow_strips: int = 20  #: strips of the cross-flow drag integral
    munk_terms: bool = False  #: keep the added-mass Coriolis terms the reference drops (see coriolis)
    fin_time_constant: float = 0.1  #: T_delta (s)
    fin_limit: float = 15.0 * math.pi / 180.0  #: |delta| <= fin_limit (rad)
    fins: tuple[Fin, ...] = field(default_factory=lambda: _default_fins(0.8))
    propeller: Propeller = field(default_factory=Propeller)
    current_speed: float = 0.0  #: V_c (m/s), horizontal, constant in the NED frame
    current_direction: float = 0.0  #: beta_c (rad), the direction the current flows to, from north

    # ------------------------------------------------------------------ derived
    @property
    def semi_axes(self) -> tuple[float, float]:
        """Semi-axes ``(a, b)`` of the prolate spheroid of the hull (m)."""
        return self.length / 2.0, self.diameter / 2.0

    @property
    def mass(self) -> float:
        """Mass of the neutrally buoyant spheroid, ``4/3 pi rho a b^2`` (kg)."""
        a, b = self.semi_axes
        return 4.0 / 3.0 * math.pi * self.rho * a * b * b

    @property
    def inertia(self) -> tuple[float, float, float]:
        """Principal moments of inertia of a solid spheroid about its CG (kg m^2)."""
        a, b = self.semi_axes
        m = self.mass
        iy = m * (a * a + b * b) / 5.0
        return 2.0 / 5.0 * m * b * b, iy, iy

    @property
    def weight(self) -> float:
        """W = m g (N)."""
        return self.mass * self.gravity

    @property
    def buoyancy(self) -> float:
        """B (N)."""
        return self.buoyancy_ratio * self.weight

    @property
    def wetted_reference_area(self) -> float:
        """S = 0.7 L D, the reference area of the hull's lift and drag (m^2)."""
        return 0.7 * self.length * self.diameter

    @property
    def zero_lift_drag_coefficient(self) -> float:
        """C_D0 = C_d (pi b^2) / S: the hull's drag coefficient moved to the reference area S."""
        b = self.diameter / 2.0
        return self.drag_coefficient * math.pi * b * b / self.wetted_reference_area

    @property
    def aspect_ratio(self) -> float:
        """AR = D^2 / S of the hull seen as a wing of span D."""
        return self.diameter**2 / self.wetted_reference_area

    @property
    def lift_slope(self) -> float:
        """C_L_alpha = pi AR / (1 + sqrt(1 + (AR/2)^2)) (per radian)."""
        ar = self.aspect_ratio
        return math.pi * ar / (1.0 + math.sqrt(1.0 + (ar / 2.0) ** 2))

    @property
    def cross_flow_coefficient(self) -> float:
        """Hoerner's 2-D coefficient of the circular section."""
        return hoerner_cross_flow_coefficient(self.diameter, self.diameter)

    def with_current(self, speed: float, direction: float = 0.0) -> TorpedoParameters:
        """The same vehicle in a current of ``speed`` m/s flowing towards ``direction`` rad.

        Parameters
        ----------
        speed : float
            Current speed V_c (m/s).
        direction : float, optional
            Direction beta_c (rad) the current flows to, from north (default 0: northwards).

        Returns
        -------
        TorpedoParameters
            A copy; this one is unchanged (frozen).

        Examples
        --------
        >>> import math
        >>> p = TorpedoParameters().with_current(0.5, math.pi / 2)   # 0.5 m/s towards east
        >>> p.current_speed, p.current_direction, TorpedoParameters().current_speed
        (0.5, 1.5707963267948966, 0.0)
        """
        return replace(self, current_speed=float(speed), current_direction=float(direction))
