"""Every file format of the toolbox, read and written here (docs/interfaces.md).

No other package reads or writes files; they take and return objects. Reading
is strict: a bad file is a :class:`~rths_design.exceptions.FileFormatError`
naming the file, the key and the reason. Writing is atomic.

System files, section 1 (``rths_design.io.systems``, ``.systems_write``)
-----------------------------------------------------------------------
load_system                 plant or target of a .toml/.json/.mat file, as python-control objects
read_system_file, SystemFile   everything the file holds, effects included
read_plant_file             a file that must hold a plant or a physical model
parse_system_document       validate an already-parsed document
save_system                 write a plant, physical model and/or target, with [effects] (atomic)
system_document             the document save_system writes
SYSTEM_SUFFIXES             the file types of system files

Controllers, section 2 (``rths_design.io.controller``)
------------------------------------------------------
load_controller             discrete StateSpace of a controller file
read_controller, ControllerFile   with kind, fs and the design record
save_controller             write .json (or .mat), atomically
CONTROLLER_FORMAT, CONTROLLER_VERSION   the format tag and version written
LAB_VARIABLES               a lab's own .mat controller: the variables read (A, B, C, D, Ts)
save_simulink               the variables of a Simulink Discrete State-Space block (.mat)

Controllers in C, section 2b (``rths_design.io.ccode``)
--------------------------------------------------------
write_c, CExport            C99 header and source of a linear controller, in a robust realization
read_c                      the controller of such a pair (parsed, never compiled)
harness_source              a C test driver: binary doubles in, the commands out

Records, section 3 (``rths_design.io.records``)
-----------------------------------------------
read_record, write_record   records (text, .mat v4-v7.3, .tdms) as :class:`~rths_design.records.Record`
RecordMap, read_record_map  a lab's channel names, units, scale factors and rate; its TOML file
describe                    one line of what a record held (rows, rate and its source, channels)
write_frame                 a table of time histories (a simulation) as CSV
MIN_ROWS, MAX_RECORD_BYTES  the shortest record accepted; the largest file
LENGTH_UNITS, FORCE_UNITS   the units a channel may be in (to inch and pound-force)
TIME_UNITS                  the time units (to seconds)

Partitions, uncertainty sets, ground motions (``.partitions``, ``.uncertainty``, ``.ground_motion``)
----------------------------------------------------------------------------------------------------
read_partition, MAX_SWEEP_POINTS   partition files (section 6a); the longest sweep
read_uncertainty            uncertainty files (section 7a): the robust design's plant set
read_ground_motion          el-centro, a PEER .AT2 or a t, a_g CSV, by name or suffix
el_centro, read_at2, read_ground_csv   the readers it picks from

Expressions (``rths_design.io.expression``)
-------------------------------------------
parse_rational, ExpressionError   rational expression in s -> (num, den); never eval

Output files (``rths_design.io``)
---------------------------------
write_json, atomic_write    JSON (finite numbers only); any text or bytes, written atomically
check_writable              refuse an output that cannot be written, before any work
check_outputs               the same for a command's outputs, and two naming one file or an input
set_stdout                  where an output named ``-`` goes (the CLI's standard output)
"""

from .._lazy import lazy_names

#: Public name -> the module of ``rths_design.io`` that defines it (imported on first access,
#: PEP 562), so a command that reads a system file does not import the ground-motion reader's
#: simulator, nor a record reader its HDF5 library.
_HOME = {
    **dict.fromkeys(("atomic_write", "check_outputs", "check_writable", "set_stdout", "write_json"), "_files"),
    **dict.fromkeys(("CExport", "harness_source", "read_c", "write_c"), "ccode"),
    **dict.fromkeys(("CONTROLLER_FORMAT", "CONTROLLER_VERSION", "LAB_VARIABLES", "ControllerFile",
                     "load_controller", "read_controller", "save_controller", "save_simulink"), "controller"),
    **dict.fromkeys(("ExpressionError", "parse_rational"), "expression"),
    **dict.fromkeys(("el_centro", "read_at2", "read_ground_csv", "read_ground_motion"), "ground_motion"),
    **dict.fromkeys(("MAX_SWEEP_POINTS", "read_partition"), "partitions"),
    **dict.fromkeys(("FORCE_UNITS", "LENGTH_UNITS", "MAX_RECORD_BYTES", "MIN_ROWS", "TIME_UNITS", "RecordMap",
                     "describe", "read_record", "read_record_map", "write_frame", "write_record"), "records"),
    **dict.fromkeys(("SYSTEM_SUFFIXES", "SystemFile", "load_system", "parse_system_document", "read_plant_file",
                     "read_system_file"), "systems"),
    **dict.fromkeys(("save_system", "system_document"), "systems_write"),
    "read_uncertainty": "uncertainty",
}

__all__ = ["load_system", "read_system_file", "SystemFile", "read_plant_file", "parse_system_document",
           "save_system", "system_document", "SYSTEM_SUFFIXES", "load_controller", "read_controller",
           "ControllerFile", "save_controller", "CONTROLLER_FORMAT", "CONTROLLER_VERSION", "LAB_VARIABLES",
           "save_simulink", "write_c", "CExport", "read_c", "harness_source", "read_record",
           "write_record", "write_frame", "MIN_ROWS", "RecordMap", "read_record_map", "describe",
           "MAX_RECORD_BYTES", "LENGTH_UNITS", "FORCE_UNITS", "TIME_UNITS", "read_partition", "MAX_SWEEP_POINTS", "read_uncertainty",
           "read_ground_motion", "el_centro", "read_at2", "read_ground_csv", "parse_rational", "ExpressionError",
           "write_json", "atomic_write", "check_writable", "check_outputs", "set_stdout"]


__getattr__, __dir__ = lazy_names(__name__, _HOME)
