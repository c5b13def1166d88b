"""Tests of benchmarks/: the pseudoinverse baseline and a smoke run of the comparison."""
