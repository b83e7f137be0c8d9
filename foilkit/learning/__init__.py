"""FOIL: a task as a problem, candidate literals and their gain, growing and pruning
clauses, the learned theory and its exports."""
