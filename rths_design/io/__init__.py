"""File formats (docs/interfaces.md): system files, controllers, expressions.

System files (section 1)
------------------------
load_system            plant or target of a .toml/.json/.mat file, as python-control objects
read_system_file       everything the file holds (SystemFile)
parse_system_document  validate an already-parsed document
save_system            write a plant, physical model and/or target (atomic)
SystemFile             result of read_system_file

Controllers (section 2)
-----------------------
load_controller        discrete StateSpace of a controller file
read_controller        with kind, fs and the design record (ControllerFile)
save_controller        write .json (or .mat), atomically

Expressions
-----------
parse_rational         rational expression in s -> (num, den); never eval
ExpressionError
"""

from .controller import (ControllerFile, controller_signal_names, load_controller, read_controller,
                         save_controller)
from .expression import ExpressionError, parse_rational
from .systems import (SYSTEM_SUFFIXES, SystemFile, load_system, parse_system_document,
                      read_system_file, save_system, system_document)

__all__ = ["load_system", "read_system_file", "parse_system_document", "save_system",
           "system_document", "SystemFile", "SYSTEM_SUFFIXES", "load_controller", "read_controller",
           "save_controller", "ControllerFile", "controller_signal_names", "parse_rational",
           "ExpressionError"]
