"""``python -m rths_design`` runs the command line."""

from .cli import run

run()
