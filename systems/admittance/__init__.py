"""The admittance loop of the thesis "Dexterous Manipulation with a Robotic Hand", Fig. 7: the
joint torque error drives an admittance θc = τ_err / (k + b s) whose output shifts the PD
loop's reference, θref := θref − θc.  ``AdmittanceParameters`` and the pure-numpy step are in
``law``; ``AdmittanceLoop`` is the LeafSystem."""

from .law import AdmittanceParameters, admittance_update, pd_torque
from .system import AdmittanceLoop

__all__ = ["AdmittanceParameters", "admittance_update", "pd_torque", "AdmittanceLoop"]
