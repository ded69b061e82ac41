"""The paper's printed values, for comparison only."""
