"""Example cell files, shipped with weldgen (``weldgen plan`` without a cell runs
``skewed_pipe.toml``). See docs/examples.md for what each shows."""
