# Google Benchmark binaries (see bench/README.md once they exist).
