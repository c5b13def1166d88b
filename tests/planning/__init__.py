"""Tests of weldgen.planning: seam frames, arc-length sampling, the table, the weld
trajectory (Step 1), the coordinator's plans (Steps 2-8) and their faults."""
