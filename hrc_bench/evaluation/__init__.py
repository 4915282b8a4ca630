"""The evaluation engine: fixed episode manifest, runner (local pool / Ray), result records, leaderboard.

See docs/EVALUATION.md. Entry points: ``evaluate(EvalConfig(...))``, ``build_manifest(...)``,
``check_agent(...)``, ``leaderboard.render(folder)``.
"""
from hrc_bench.evaluation.check_agent import check_agent  # noqa: F401
from hrc_bench.evaluation.manifest import EpisodeSpec, build_manifest, manifest_digest  # noqa: F401
from hrc_bench.evaluation.runner import EvalConfig, EvalResult, evaluate  # noqa: F401
