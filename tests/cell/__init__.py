"""Tests of weldgen.cell: the cell-file loader, its expression parser, fuzzing of both."""
