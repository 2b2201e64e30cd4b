# Google Benchmark suite; sources are added here as they land.
