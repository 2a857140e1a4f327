"""Layer-free helpers shared by every package: the strict YAML config loader and atomic output writes."""
