"""``rths-design convert IN OUT``: a system file in another format, its [effects] kept."""

from __future__ import annotations

from ..io import read_system_file, save_system


def add_arguments(p) -> None:
    p.add_argument("source", metavar="IN")
    p.add_argument("dest", metavar="OUT")


def run(args) -> int:
    f = read_system_file(args.source)
    save_system(args.dest, f.actuator if f.actuator is not None else f.plant, target=f.target,
                description=f.description, source=f.source, units=f.units, effects=f.effects,
                input_delay=f.input_delay)
    print(f"wrote {args.dest}")
    return 0
