"""Diagnosis: find where a model and measured records disagree, name the missing effect, fix it.

Effects (``rths_design.diagnose.effects``)
------------------------------------------
EFFECTS, Effect, Model, predict     the candidate library and the augmented model's x_m

The workflow (``rths_design.diagnose.workflow``)
------------------------------------------------
diagnose, Diagnosis, Measured       compare, localize, name (held-out evidence), fix, repeat
localize, gap_percent
"""

from .effects import EFFECTS, Effect, Model, predict
from .workflow import Candidate, Diagnosis, Measured, diagnose, gap_percent, localize

__all__ = ["EFFECTS", "Effect", "Model", "predict", "diagnose", "Diagnosis", "Measured", "Candidate",
           "localize", "gap_percent"]
