"""``rths-design diagnose --model MODEL --data DATA.csv ...``: name the effect the model misses, fix it."""

from __future__ import annotations

import numpy as np

from ..diagnose import Measured, diagnose
from ..exceptions import InputError
from ..io import read_plant_file, save_system
from ..plants import Model
from ..plotting import diagnosis_figure, figure_format
from ..validation import check_plant_rate
from ._common import add_record_arguments, finish, read_records
from ._workers import add_parallel_arguments, command_executor

#: Fewest rows a diagnosis takes: halves of 64 samples to fit and to hold out.
MIN_ROWS = 128


def add_arguments(p) -> None:
    p.add_argument("--model", required=True, metavar="MODEL", help="plant or physical model file (SISO)")
    p.add_argument("--data", nargs="+", required=True, metavar="DATA.csv",
                   help="records t, x_c, x_m (ideally white noise at two or more amplitudes)")
    p.add_argument("--noise-rms", type=float, metavar="IN",
                   help="sensor noise of x_m (default: [effects] sensor_noise of MODEL, or estimated)")
    p.add_argument("--json", metavar="OUT.json")
    p.add_argument("--plot", metavar="FIG.png", help="measured vs model before and after, time and FRF")
    p.add_argument("--out", metavar="MODEL_OUT.toml", help="the model with the effects found ([effects])")
    add_parallel_arguments(p, "the candidates' fits")
    add_record_arguments(p)


def run(args) -> int:
    f = read_plant_file(args.model, "to diagnose")
    G = f.system
    if G.ninputs != 1 or G.noutputs != 1:
        raise InputError(f"{args.model}: the diagnosis is SISO (one actuator); the plant is "
                         f"{G.noutputs}x{G.ninputs}")
    effects = dict(f.effects or {})
    noise = args.noise_rms
    if noise is not None and not (np.isfinite(noise) and noise > 0):
        raise InputError(f"--noise-rms must be a positive number, got {noise}")
    if noise is None and "sensor_noise" in effects:
        noise = effects["sensor_noise"][0]
    effects.pop("sensor_noise", None)
    model = Model(G, f.actuator, effects, noise)
    read = read_records(args, args.data, MIN_ROWS)
    for r in read:                  # a rate in the wrong unit (module validation: "far")
        check_plant_rate(r.fs, model.linear_plant(), _rate_name(r), record=True, source="the model")
    records = [Measured.from_record(r) for r in read]
    if len({round(r.fs, 6) for r in records}) != 1:
        raise InputError("the records must share one sample rate")
    with command_executor(args) as pool:
        d = diagnose(model, records, progress=True, executor=pool)
    figure = None
    if args.plot:
        figure_format(args.plot)
        figure = diagnosis_figure(model, d, records)
    lines = d.report_lines(records)
    lines[0] = f"{args.model}: {lines[0]}"
    if args.out:
        save_system(args.out, f.actuator if f.actuator is not None else f.plant, target=f.target,
                    description=f.description, source=f.source, units=f.units, effects=d.effects_table(),
                    header=f"{args.model} with the effects found by rths-design diagnose")
        lines.append(f"  wrote {args.out}")
    record = {"model": str(args.model), "data": list(args.data), **d.as_dict()}
    return finish(lines, [(figure, args.plot)], args.json, record)


def _rate_name(record) -> str:
    """How a record's rate is named in a message: the record, and ``--fs`` or the column it came from.

    Parameters
    ----------
    record : Record
        As :func:`~rths_design.io.read_record` returns it (its ``meta["rate"]`` says where the rate came from).

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.records import Record
    >>> t = np.arange(4) / 1024
    >>> _rate_name(Record("r.csv", t, {"x_c": t, "x_m": t}, meta={"rate": "declared (--fs)"}))
    'r.csv: --fs'
    >>> _rate_name(Record("r.csv", t, {"x_c": t, "x_m": t}, meta={"rate": "time column (least squares)"}))
    'r.csv: its time column'
    """
    how = (record.meta or {}).get("rate", "")
    where = "--fs" if how.startswith("declared") else "its time column" if how.startswith("time") else how
    return f"{record.path}: {where}" if where else str(record.path)
