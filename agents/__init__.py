"""Reference agents of hrc-bench (importable as hrc_bench_agents)."""
