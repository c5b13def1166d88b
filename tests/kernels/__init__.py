"""Tests of weldgen.kernels: loading the kernel library, its calls (batch, ``out=``, one
pose), the generated arm and table groups, and the per-cell kernel cache."""
