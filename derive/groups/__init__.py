"""Kernel groups: the specs of the emitted kernels, built from :mod:`..derivations`.

Each module with ``ORDER`` is one group of ``generated/`` (:mod:`.arm`, :mod:`.table`,
:mod:`.track`; see :mod:`weldgen_derive.build`); :mod:`.cell` is the per-cell seam
group the runtime derives for each cell. Imports :mod:`..derivations` and
:mod:`..codegen`.
"""
