"""The planner: the paper's algorithm from a cell to the motion of every axis.

Step 1 (:mod:`~weldgen.planning.weld_trajectory`): the seam frames
(:mod:`~weldgen.planning.seam`), sampled at equal arc length
(:mod:`~weldgen.planning.arc_length`), made down-hand by the table
(:mod:`~weldgen.planning.table`), with the torch (:mod:`~weldgen.planning.torch_frame`).
Steps 2-8 (:mod:`~weldgen.planning.coordinator`): the track position
(:mod:`~weldgen.planning.track`) and the arm joints (:mod:`~weldgen.planning.arm`).
Imports the kernels, the cell, the geometry and the errors; never the file outputs.
"""
