"""The tasks the learner was developed and tuned on: their results are shown, marked, and
left out of every count of targets met.

- trains1, zendo1, iggp-rps-next-score (Popper's examples) and qs44 (FOIL 6's
  sample files): since 2026-12-18;
- zendo2: since 2026-12-25, when the beam search's test for duplicate clauses was
  changed after reading which clause zendo2 needs; zendo3 and noisy-zendo2-10 (Popper's
  example directories) too, on which the beam's number of variants was chosen.
"""

DEVELOPMENT_TASKS = frozenset({
    "trains1", "zendo1", "iggp-rps-next-score", "qs44", "zendo2", "zendo3", "noisy-zendo2-10",
})


def marked(name: str) -> str:
    """`name` (the task's folder or file stem), with " (dev.)" when tuned on."""
    return name + (" (dev.)" if name in DEVELOPMENT_TASKS else "")
