"""The example cell of CONTRACT.md (the paper's Section V set-up), as TOML text."""

from __future__ import annotations

from typing import Final

__all__ = ["EXAMPLE_TOML"]

EXAMPLE_TOML: Final = """\
[robot]                      # the arm; default: the Cybotech WV15 of the paper (Table 1)
model = "wv15"               # a built-in model, or give dh below instead
# dh = [[alpha_deg, a, d, offset_deg], ... 6 rows]
tool = { xyz = [0, 0, 300], rpy_deg = [0, 0, 0] }   # flange (frame 6) -> torch tip
# joint_limits_deg = [[lo, hi], ... 6 rows]          # optional

[track]                      # linear track carrying the arm base frame B
origin = { xyz = [0, 0, 0], rpy_deg = [0, 0, 0] }   # pose of B in O when d = 0
axis = [0, 1, 0]             # unit vector in O along which B translates (d = 0 at origin)
limits = [-2000, 2000]       # [d_min, d_max], mm

[table]                      # part positioner; default: the pitch-roll table of Section V
base = { xyz = [1500, 0, 0], rpy_deg = [0, 0, 0] }  # Torg in O
# dh = [[alpha_deg, a, d, offset_deg], ...]          # default: the Section V table
# fixed = { 1 = 0.0 }                                # joints held fixed (1-based), value in deg
part = { xyz = [0, 0, 0], rpy_deg = [0, 0, 0] }     # part frame in the table-top frame Tbl

[part]
surface = "r - (z - 1000)**2/100**2 - 100"  # surf(r, alpha, z) = 0, cylindrical, part frame

[seam]                       # the weld contour, parametric in lam (eq. 9)
r = "(lam - 1000)**2/100**2 + 100"
alpha = "2*pi/2000*lam"
z = "lam"
lam = [0, 2000]

[torch]
beta1_deg = 15               # tilt from the surface normal (Sph transform, Fig. 5)
beta2_deg = 0                # rotation about the normal
stickout = 15                # tip-to-weld-point distance, mm

[process]
speed = 10                   # weld speed ds/dt along the seam, mm/s
spacing = 2                  # arc length between samples, mm
weave = { amplitude = 0, wavelength = 10 }   # eq. 12; amplitude 0 = no weave

[constraints]
delta1 = 100                 # shoulder: keep sqrt(px^2 + py^2) >= delta1, mm
delta5 = 0.98                # wrist: keep |cos q5| <= delta5
theta5 = true                # enforce the wrist constraint (false reproduces the paper's Fig. 10)
"""
"""The cell file shown in CONTRACT.md; every value in it equals the default."""
