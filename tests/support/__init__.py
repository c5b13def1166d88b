"""Shared test-side helpers, imported as ``from tests.support.<module> import ...``.

dh_reference   the tests' own DH kinematics and random rotations (plain NumPy, never
               imports weldgen)
plan_check     the plan judge: reads a plan folder and recomputes every CONTRACT row
               property from its cell.json with dh_reference, never with the runtime's
               kinematics
seam_geometry  the seam, surface and part pose of a cell from its own expressions and
               numbers (NumPy and SymPy ``lambdify``, never the runtime's kinematics)
cells          cell-file texts (the paper's spiral seam, the CONTRACT example) and the
               session's cache for per-cell kernels
plans          the planned example, a pytest plugin (tests/conftest.py loads it)
"""
