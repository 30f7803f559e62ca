# Benchmark programs: one executable per benchmark, each compares against its peer in one run.
