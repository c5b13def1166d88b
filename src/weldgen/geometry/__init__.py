"""Basic geometry shared by the planners, the exports and the benchmarks (NumPy only).

:mod:`~weldgen.geometry.rigid` (elementary rotations, rigid inverse and product),
:mod:`~weldgen.geometry.dh` (the standard DH link and chain), :mod:`~weldgen.geometry.angles`
(wrapping and unwrapping), :mod:`~weldgen.geometry.masks` (runs of a boolean mask),
:mod:`~weldgen.geometry.opw_class` (the ortho-parallel spherical-wrist class check and its
parameters) and :mod:`~weldgen.geometry.arrays` (the ``FloatArray`` type of the signatures).
The lowest layer of the runtime: it imports nothing of weldgen.
"""
