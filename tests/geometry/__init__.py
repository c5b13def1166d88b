"""Tests of weldgen.geometry: rigid transforms, DH links, angle wrapping, runs of a mask."""
