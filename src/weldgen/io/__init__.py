"""Files of ``weldgen plan``: the atomic writer and deferred signals
(:mod:`~weldgen.io.atomic`), the trajectory and report (:mod:`~weldgen.io.plan_files`),
the figures (:mod:`~weldgen.io.figures`) and the command itself
(:mod:`~weldgen.io.plan_command`). Imports the planner below it.
"""
