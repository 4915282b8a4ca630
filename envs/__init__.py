"""hrc-bench's built-in scenario content: the nine S11…S33 specs (SPEC.md §6).

Importable as ``hrc_bench_envs``; each spec is registered through the ``hrc_bench.scenarios``
entry-point group in ``setup.cfg``, the same way a third-party scenario package registers its own.
"""
