"""The paper's models: pure functions of numpy arrays."""
