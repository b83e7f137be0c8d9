"""Learning tasks from files and tables: task directories, bias files, background files,
FOIL 6 files, databases."""
