"""Datalog over fact bases: safety, stratification, plans, semi-naive evaluation,
arithmetic, queries, and predicates defined in Prolog."""
