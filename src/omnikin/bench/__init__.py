"""Performance benchmarks of omnikin against robotpy-wpimath and a paper-literal baseline
(:mod:`omnikin.bench.suite`); ``omnikin bench`` runs them."""
