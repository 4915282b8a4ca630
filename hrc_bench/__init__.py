"""hrc-bench: a benchmark suite for human–humanoid collaborative transport."""
__version__ = "0.1.0"
