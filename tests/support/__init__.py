"""Shared test-side helpers, imported as ``from tests.support.<module> import ...``.

dh_reference  the tests' own DH kinematics (plain NumPy, never imports weldgen)
plan_check    the plan judge: every CONTRACT row property recomputed from cell.json
              with dh_reference, never with the runtime's kinematics
seam_geometry the paper's spiral seam as a cell, and the seam, surface and part pose
              computed from the cell's own expressions
"""
