"""The clearance check: the cell's bodies, the part as a solid, and the distance between
every pair of bodies that must not touch along a plan (docs/clearance.md).

This layer sits between ``weldgen.planning`` (which uses it to move the track for
clearance) and ``weldgen.kernels``; it imports ``weldgen.cell``, ``weldgen.geometry`` and
``weldgen.errors``.
"""
