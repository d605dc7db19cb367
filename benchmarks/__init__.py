"""Benchmarks behind the README's figures; run each as a module from the project root, e.g.
``python -m benchmarks.bench_solve``."""
