"""The weldgen test suite: one package per layer of the runtime and of the derivation package.

``tests.support`` holds the shared test-side helpers; the other packages mirror
``src/weldgen/`` and ``derive/`` by topic.
"""
