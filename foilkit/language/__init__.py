"""Text to terms: the frozen value objects of the logic language, the grammar, the
parser and its fast paths for facts and plain rules."""
