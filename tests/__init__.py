"""The test suite (a package, so that its modules and the benchmarks import the independent
references as ``tests.references``)."""
