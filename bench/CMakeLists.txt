# Benchmarks (filled by the bench work).
