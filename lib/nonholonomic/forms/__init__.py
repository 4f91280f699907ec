"""Normal forms of driftless systems: chained form and power form (seed §3.3, §4.5.2).

* :mod:`~nonholonomic.forms.chained` - :func:`chained_form`, the multi-chain single-generator
  chained form as a :class:`~nonholonomic.core.system.DriftlessSystem` (seed eq. (3.19), (3.24))
* :mod:`~nonholonomic.forms.auv_chained` - :func:`auv_chained`, the AUV's coordinate and input
  transformation to the chained form (2, 2, 1) (seed eq. (3.21)-(3.25)), with its inverses
  and domain of validity
* :mod:`~nonholonomic.forms.chained_transform` - :func:`chained_transform`, any two-input system to the
  chained form, with Murray's conditions checked and the failed one named (:class:`NotConvertibleError`)
* :mod:`~nonholonomic.forms.power` - :func:`power_form`, :func:`chained_to_power` (seed
  eq. (4.35)-(4.36)) and :func:`auv_power`, the composition AUV -> chained -> power

Examples
--------
>>> from nonholonomic import forms
>>> forms.chained_form((2, 2, 1)).state_names
('x1', 'x2', 'x3', 'x4', 'x5', 'x6')
"""

from .auv_chained import AUVChainedTransform, auv_chained
from .chained import ChainedSystem, ChainStructure, chain_structure, chained_form
from .chained_transform import ChainedTransform, NotConvertibleError, chained_transform
from .power import (
    AUVPowerTransform,
    ChainedToPower,
    PowerSystem,
    auv_power,
    chained_to_power,
    power_coefficients,
    power_form,
)

__all__ = [
    "AUVChainedTransform",
    "AUVPowerTransform",
    "ChainStructure",
    "ChainedSystem",
    "ChainedToPower",
    "ChainedTransform",
    "NotConvertibleError",
    "PowerSystem",
    "auv_chained",
    "auv_power",
    "chain_structure",
    "chained_form",
    "chained_to_power",
    "chained_transform",
    "power_coefficients",
    "power_form",
]
