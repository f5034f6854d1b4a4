"""Reports: figures and pages people look at."""
