# Benchmarks print JSON; they are built, never run by ctest.
