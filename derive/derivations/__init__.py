"""The paper's closed forms, one concept per module, as SymPy expressions.

:mod:`.dh` (the DH link and chain, elementary rotations), :mod:`.arm` (forward and
inverse kinematics of the seven-axis arm, singularity measures), :mod:`.table` (the
positioner's down-hand IK and forward chain), :mod:`.track` (the track position),
:mod:`.seam` (seam, surface and weld frame), :mod:`.torch_frame` (the ``Sph`` torch
transform); :mod:`.verify` holds the numeric helpers their checks share.
Imports only :mod:`sympy`, :mod:`numpy`, :mod:`scipy` and each other.
"""
