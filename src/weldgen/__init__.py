"""weldgen: coordinated motion of a welding positioner and a track-mounted arm.

Implements S. Ahmad and S. Luo, "Coordinated Motion Control of Multiple Robotic
Devices for Welding and Redundancy Coordination through Constrained Optimization
in Cartesian Space". The closed forms are derived by SymPy in ``derive/`` and
emitted as C and NumPy kernels into ``generated/``; this package runs them.
See docs/conventions.md for frames, units and the DH form.
"""

__version__ = "0.1.0"
__all__ = ["__version__"]
