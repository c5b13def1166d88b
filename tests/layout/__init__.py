"""Tests of weldgen.layout: the cell keys a search varies, candidate evaluation, the
search (in-process and on a Dask cluster)."""
