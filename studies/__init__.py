"""Study scripts that regenerate the seed's figures and tables into ``reports/``.

Run one with ``python -m studies NAME`` or all with ``python -m studies all``;
``--quick`` uses the reduced settings the test suite runs.

Available: see :data:`STUDIES`.
"""

from . import (
               ch4_actuator,
               ch4_uncertainty,
               ch6_hinf,
               ch6_tracking,
               ch7_prediction,
               ch7_simulation,
               ch8_mimo,
               ch9_mr_damper,
               default_design,
               diagnosis,
               robust_design,
               workflow,
)

#: name -> module with ``run(out_dir, quick=False) -> dict``
STUDIES = {"ch4_actuator": ch4_actuator, "ch4_uncertainty": ch4_uncertainty, "ch6_hinf": ch6_hinf,
           "ch6_tracking": ch6_tracking, "ch7_prediction": ch7_prediction, "ch7_simulation": ch7_simulation,
           "ch8_mimo": ch8_mimo, "ch9_mr_damper": ch9_mr_damper,
           "default_design": default_design, "diagnosis": diagnosis,
           "robust_design": robust_design, "workflow": workflow}
