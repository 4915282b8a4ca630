"""Conformance checks that ship with the package, so plugin authors run the same checks as the project."""
from hrc_bench.evaluation.check_agent import check_agent  # noqa: F401
