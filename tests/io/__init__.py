"""Tests of weldgen.io through the command line: user errors, interrupted runs, the
errors page."""
