"""``slip-bench rl-benchmark``: learners x seeds trained, evaluated against TMM, summarised with rliable."""
