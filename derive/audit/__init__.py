"""The paper audit: every equation re-derived and judged, and the equation index.

:mod:`.report` renders ``REPORT.md`` and ``report.json`` from the rows of
:mod:`.equations` (by topic), the evidence of :mod:`.evidence`, the op counts of
:mod:`.ops` and the quoted print of :mod:`.paper_text`; :mod:`.index` renders
``EQUATIONS.md``. Imports :mod:`..derivations`, :mod:`..groups` and :mod:`..codegen`.
"""
