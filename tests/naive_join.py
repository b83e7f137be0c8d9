"""The join the kernel's index and joins are checked against: Python tuples, nested loops."""


def naive(rows, keys, out, probe):
    """(probe row, output values) of every match, probe rows in order, matches in row order."""
    return [
        (i, tuple(r[p] for p in out))
        for i, q in enumerate(probe)
        for r in rows
        if tuple(r[p] for p in keys) == q
    ]
