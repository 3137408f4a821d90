# garmentsketch-bench; filled in with the benchmarks.
