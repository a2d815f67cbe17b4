# Benchmarks live apart from tests; see docs/performance.md.
