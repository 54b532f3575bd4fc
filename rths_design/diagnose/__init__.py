"""Diagnosis: find where a model and measured records disagree, name the missing effect, fix it.

The effect registry (names, parameters, bounds) is :data:`rths_design.plants.EFFECTS`.

Effect forms (``rths_design.diagnose.effects``)
-----------------------------------------------
Model, predict                      a plant with effects, and its predicted x_m for a command

The workflow (``rths_design.diagnose.workflow``)
------------------------------------------------
diagnose                            compare, localize, name (held-out evidence), fix, repeat
localize, gap_percent               where the gap lives; NRMS gap of x_m

Records and results (``rths_design.diagnose.results``)
------------------------------------------------------
Measured, Candidate, Diagnosis      one record; one candidate effect's fit and evidence; the result
"""

from .effects import Model, predict
from .results import Candidate, Diagnosis, Measured
from .workflow import diagnose, gap_percent, localize

__all__ = ["Model", "predict", "diagnose", "Diagnosis", "Measured", "Candidate", "localize", "gap_percent"]
