"""Fact bases: interned constants, relations as numpy arrays, and the relational kernel
the stages above share (binding tables, indexes, row keys)."""
