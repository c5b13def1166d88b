"""Symbolic derivations of weldgen (build time; SymPy).

Each module derives one concept of the paper (Ahmad & Luo) and returns SymPy
expressions; :mod:`weldgen_derive.build` turns them into kernels and writes ``generated/``.
Run ``python -m weldgen_derive`` (or ``make derive``) from the project root.

This folder is installed as the package ``weldgen_derive`` so that per-cell kernels
(the user's seam) can be derived at run time; it therefore uses relative imports only.
"""
