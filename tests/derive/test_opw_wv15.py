"""The WV15 (derive/derivations/arm.py) comes out as the special case of the OPW class."""

from __future__ import annotations

import math

from weldgen_derive.derivations import opw_wv15


def test_wv15_reduction_residuals():
    """The OPW chain with the WV15's joint map is the WV15's chain; H^2, rho^2, cos theta5
    (four branches), C and sin theta3 = 1/2 at H = C are symbolic identities (exactly 0),
    sin theta3 taken from the OPW elbow solution itself;
    theta1..theta6 of all eight branches agree to 1e-12 rad."""
    n = 20
    res = opw_wv15.wv15_reduction_residuals(n=n)
    compared = res.pop("branches compared (numeric)")
    symbolic = {k: v for k, v in res.items() if "numeric" not in k}
    numeric = {k: v for k, v in res.items() if "numeric" in k}
    assert len(symbolic) == 11 and len(numeric) == 6
    assert "0_T_6 (OPW chain, WV15 map) - 0_T_6 (WV15)" in symbolic
    assert compared >= 0.9 * 8 * n  # the numeric rows judge (nearly) every branch
    assert all(v == 0.0 for v in symbolic.values()), symbolic
    assert all(not math.isnan(v) and v <= 1e-12 for v in numeric.values()), numeric
