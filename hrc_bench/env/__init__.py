"""The two env APIs over one simulation core."""
from hrc_bench.env.config import EnvConfig

__all__ = ["EnvConfig"]
