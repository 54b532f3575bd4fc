"""The fuzz campaign of the command line's paths and parallel runs (seeded; the cases are generated at
collection time by numpy's ``default_rng`` with fixed seeds, so a run's cases are always the same).

(a) Every command that takes ``--workers`` / ``--scheduler`` (``analyze``, ``diagnose``, ``pdc``,
    ``design --optimize``) prints the same standard output, character for character, serially and with
    ``--workers 2`` (docs/interfaces.md section 4: "the numbers are the same, bit for bit").
(b) Every command with two or more output flags, given two outputs that name one file (the same
    spelling, through ``./`` or ``..``, an absolute path, a symbolic link to the file or to its
    directory, ``design``'s default ``--out``), and every command given an output that names one of
    its inputs, exits 2 with one line on standard error and leaves the directory exactly as it was
    (no file written, changed or left behind) (:func:`rths_design.io.check_outputs`).

The default run holds the quick cases (about a minute); ``-m slow`` runs the larger campaign.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from cli_in_process import run_main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


# -- inputs, made once --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """A directory of small valid inputs: a plant, a physical model, a verified H-infinity controller
    of the plant, a short partition sweep, an uncertainty set and two white-noise records of the
    model with a hidden delay (``excite``, 1 s each)."""
    from rths_design.io import load_system, save_controller
    from rths_design.synthesis import loopshape

    d = tmp_path_factory.mktemp("inputs")
    shutil.copy(EXAMPLES / "frame_eq6_17.toml", d / "plant.toml")
    shutil.copy(EXAMPLES / "actuator_table4_1.toml", d / "model.toml")
    shutil.copy(EXAMPLES / "uncertainty_kp_table7_2.toml", d / "set.toml")
    design = loopshape(load_system(d / "plant.toml"))                   # the seed's design, eq. (6.17) plant
    save_controller(d / "k.json", design.discrete, kind="hinf-loopshaping", fs=design.fs)
    (d / "part.toml").write_text('[partition]\nfamily = "table_7_1"\n'
                                 'sweep = {start = 2.0, stop = 24.0, step = 2.0}\nshow = [5.0]\n')
    for name, rms, seed in (("rec.csv", "0.05", "1"), ("rec2.csv", "0.15", "2")):   # two amplitudes
        rc, _, err = run_main(["excite", str(EXAMPLES / "actuator_hidden_delay.toml"), "--out", name, "--rms", rms,
                               "--duration", "1", "--seed", seed], d)
        assert rc == 0, err
    return d


# -- (a) serial and --workers 2 print the same ------------------------------------------------------

def _parallel_cases(seed: int, n: int) -> list:
    """``(id, argv)`` of ``n`` runs of the commands that take ``--workers``, drawn from ``seed``: in
    turn ``pdc``, ``analyze``, ``diagnose``, ``design --optimize``."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        which = ("pdc", "analyze", "diagnose", "optimize")[i % 4]
        if which == "pdc":
            params = ("Kp", "tau_v", "beta_e", "Kp,tau_v", "m,k")[rng.integers(5)]
            argv = ["pdc", "model.toml", "--param", params, "--steps", str(rng.integers(2, 5)),
                    "--samples", str(rng.integers(10, 80)), "--seed", str(rng.integers(0, 1000)),
                    "--max-bound", f"{rng.uniform(0.3, 1.5):.3f}"]
        elif which == "analyze":
            method = ("sampled", "both", "continuous")[(i // 4) % 3]
            argv = ["analyze", "plant.toml", "--controller", "k.json", "--partition", "part.toml",
                    "--method", method, "--integrator", ("cr", "newmark")[rng.integers(2)]]
            if method == "sampled":
                argv += ["--delay", str(rng.integers(0, 3))]
        elif which == "diagnose":
            argv = ["diagnose", "--model", ("model.toml", "plant.toml")[(i // 4) % 2], "--data",
                    *(["rec.csv"] if i < 4 or rng.integers(2) else ["rec.csv", "rec2.csv"])]
        else:
            argv = ["design", "plant.toml", "--optimize", "--partition", "part.toml", "--budget", "8",
                    "--seed", str(rng.integers(0, 100)), "--no-time-check", "--out", "opt.json",
                    "--structure", ("2dof", "1dof")[(i // 4) % 2]]
        out.append((f"{seed}-{i}-{which}", argv))
    return out


def _same_serial_and_parallel(inputs, tmp_path, argv):
    for name in os.listdir(inputs):
        shutil.copy(inputs / name, tmp_path / name)
    rc1, out1, err1 = run_main(argv, tmp_path)
    rc2, out2, err2 = run_main(argv + ["--workers", "2"], tmp_path)
    assert rc1 == 0, err1
    assert rc2 == 0, err2
    assert out1 == out2


QUICK_PARALLEL, SLOW_PARALLEL = _parallel_cases(1, 4), _parallel_cases(2, 16)


@pytest.mark.parametrize("argv", [a for _, a in QUICK_PARALLEL], ids=[i for i, _ in QUICK_PARALLEL])
def test_workers_print_the_serial_numbers(inputs, tmp_path, argv):
    _same_serial_and_parallel(inputs, tmp_path, argv)


@pytest.mark.slow
@pytest.mark.parametrize("argv", [a for _, a in SLOW_PARALLEL], ids=[i for i, _ in SLOW_PARALLEL])
def test_workers_print_the_serial_numbers_more(inputs, tmp_path, argv):
    _same_serial_and_parallel(inputs, tmp_path, argv)


# -- (b) two outputs naming one file, an output naming an input -------------------------------------

#: Command -> (the arguments that make a valid run, its input files, its output flags with a suffix each
#: accepts). ``export --c`` writes ``DIR/NAME.h`` and ``DIR/NAME.c``: its outputs are spelled that way.
COMMANDS = {
    "design": (["design", "plant.toml", "--method", "none"], ["plant.toml"],
               {"--out": ".json", "--json": ".json", "--plot": ".png"}),
    "design-optimize": (["design", "plant.toml", "--optimize", "--partition", "part.toml", "--budget", "8",
                         "--uncertainty", "set.toml"], ["plant.toml", "part.toml", "set.toml"],
                        {"--out": ".json", "--json": ".json", "--plot": ".png", "--pareto": ".png",
                         "--knob-plot": ".png"}),
    "identify": (["identify", "rec.csv", "--poles", "2"], ["rec.csv"], {"--out": ".toml", "--plot": ".png"}),
    "pdc": (["pdc", "model.toml", "--param", "Kp", "--steps", "2", "--samples", "10"], ["model.toml"],
            {"--json": ".json", "--plot": ".png"}),
    "analyze": (["analyze", "plant.toml", "--controller", "k.json", "--partition", "part.toml"],
                ["plant.toml", "k.json", "part.toml"], {"--json": ".json", "--plot": ".png"}),
    "simulate": (["simulate", "plant.toml", "--controller", "k.json", "--partition", "part.toml"],
                 ["plant.toml", "k.json", "part.toml"], {"--csv": ".csv", "--json": ".json", "--plot": ".png"}),
    "diagnose": (["diagnose", "--model", "model.toml", "--data", "rec.csv"], ["model.toml", "rec.csv"],
                 {"--json": ".json", "--plot": ".png", "--out": ".toml"}),
    "export": (["export", "k.json", "--name", "ctl"], ["k.json"], {"--c": "", "--simulink": ".mat"}),
    # one output each: only the output-is-an-input cases
    "info": (["info", "plant.toml"], ["plant.toml"], {"--json": ".json"}),
    "convert": (["convert", "plant.toml"], ["plant.toml"], {"OUT": ".json"}),
    "excite": (["excite", "model.toml", "--duration", "1"], ["model.toml"], {"--out": ".csv"}),
}

#: Ways of spelling ``name`` in the working directory (``sub`` is a directory, ``here`` a link to ``.``).
SPELLINGS = ("plain", "dot", "dotdot", "absolute", "link", "dirlink")


def _spell(how: str, name: str, cwd: Path, case: int) -> str:
    if how == "plain":
        return name
    if how == "dot":
        return f"./{name}"
    if how == "dotdot":
        return f"sub/../{name}"
    if how == "absolute":
        return str(cwd / name)
    if how == "link":
        link = f"alias{case}_{name}"
        if not os.path.lexists(cwd / link):
            os.symlink(name, cwd / link)            # may dangle: the output does not exist yet
        return link
    return f"here/{name}"


def _argv(cmd: str, flag: str, path: str) -> list:
    """The arguments giving ``flag`` the output ``path``."""
    if flag == "OUT":
        return [path]
    if flag == "--c":                               # export's pair: DIR/ctl.h and DIR/ctl.c
        return ["--c", os.path.dirname(path) or "."]
    return [flag, path]


def _output_cases(seed: int, n: int) -> list:
    """``(id, case)`` of ``n`` cases drawn from ``seed``; a case is ``(command, kind, choices)``."""
    rng = np.random.default_rng(seed)
    pairs = [(c, "same") for c, (_, _, outs) in COMMANDS.items() if len(outs) > 1] + \
        [(c, "input") for c in COMMANDS]
    out = []
    for i in range(n):
        cmd, kind = pairs[i % len(pairs)]           # every command and kind in turn, the rest drawn
        args, ins, outs = COMMANDS[cmd]
        flags = list(outs)
        spell = [SPELLINGS[rng.integers(len(SPELLINGS))] for _ in range(2)]
        if kind == "same":
            a, b = (flags[j] for j in rng.choice(len(flags), 2, replace=False))
            exists = bool(rng.integers(2))          # an earlier file there, which must stay as it was
            default_out = cmd == "design" and a == "--out" and rng.integers(3) == 0
            out.append((f"{seed}-{i}-{cmd}-same-{a}-{b}-{spell[0]}-{spell[1]}{'-old' if exists else ''}"
                        f"{'-default' if default_out else ''}", (cmd, kind, (a, b, spell, exists, default_out))))
        else:
            flag = flags[rng.integers(len(flags))]
            victim = ins[rng.integers(len(ins))]
            if flag == "--c":                       # its pair names the input by the --name given
                flag = "--simulink" if "--simulink" in flags else flag
            out.append((f"{seed}-{i}-{cmd}-input-{flag}-{victim}-{spell[0]}", (cmd, kind, (flag, victim, spell))))
    return out


def _tree(d: Path) -> dict:
    """Every entry under ``d``: a link's target, a file's bytes, a directory."""
    snap = {}
    for root, dirs, files in os.walk(d):
        for name in dirs + files:
            p = Path(root) / name
            rel = str(p.relative_to(d))
            if p.is_symlink():
                snap[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                snap[rel] = ("dir",)
            else:
                snap[rel] = ("file", p.read_bytes(), p.stat().st_mode)
    return snap


def _run_output_case(inputs, tmp_path, case, number):
    cmd, kind, choice = case
    args, ins, outs = COMMANDS[cmd]
    for name in os.listdir(inputs):
        shutil.copy(inputs / name, tmp_path / name)
    (tmp_path / "sub").mkdir()
    os.symlink(".", tmp_path / "here")
    argv = list(args)
    if kind == "same":
        a, b, spell, exists, default_out = choice
        if cmd == "export":                         # --c DIR writes DIR/ctl.h; --simulink names it
            target = "ctl.h" if "--c" in (a, b) else "same.mat"
        elif default_out:                           # design's default --out: plant_controller.json
            target = "plant_controller.json"
        else:
            target = "same" + outs[a]
        if exists:
            (tmp_path / target).write_text("an earlier file\n")
        for j, flag in enumerate((a, b)):
            if default_out and flag == "--out":
                continue
            argv += _argv(cmd, flag, _spell(spell[j], target, tmp_path, number))
    else:
        flag, victim, spell = choice
        argv += _argv(cmd, flag, _spell(spell[0], victim, tmp_path, number))
    before = _tree(tmp_path)
    rc, out, err = run_main(argv, tmp_path)
    lines = err.splitlines()
    assert rc == 2, (argv, rc, err)
    assert len(lines) == 1 and "\r" not in err, (argv, err)
    assert "Traceback" not in err and "internal error" not in err
    reason = "is named by both" if kind == "same" else "is both the input"
    assert reason in lines[0], (argv, err)
    assert _tree(tmp_path) == before, argv          # nothing written, changed or left behind


QUICK_OUTPUTS = _output_cases(11, 38)
SLOW_OUTPUTS = _output_cases(12, 400)


@pytest.mark.parametrize("number", range(len(QUICK_OUTPUTS)), ids=[i for i, _ in QUICK_OUTPUTS])
def test_outputs_naming_one_file_are_refused_before_any_work(inputs, tmp_path, number):
    _run_output_case(inputs, tmp_path, QUICK_OUTPUTS[number][1], number)


@pytest.mark.slow
@pytest.mark.parametrize("number", range(len(SLOW_OUTPUTS)), ids=[i for i, _ in SLOW_OUTPUTS])
def test_outputs_naming_one_file_are_refused_before_any_work_more(inputs, tmp_path, number):
    _run_output_case(inputs, tmp_path, SLOW_OUTPUTS[number][1], number)


def test_the_campaign_covers_every_command_with_outputs():
    """Every command with two or more output flags has a collision case, every command an
    output-is-an-input case, and each spelling appears (the slow campaign's cases)."""
    cases = [c for _, c in SLOW_OUTPUTS]
    multi = {c for c, (_, _, outs) in COMMANDS.items() if len(outs) > 1}
    assert {c for c, kind, _ in cases if kind == "same"} == multi
    assert {c for c, kind, _ in cases if kind == "input"} == set(COMMANDS)
    assert {s for _, kind, ch in cases if kind == "same" for s in ch[2]} == set(SPELLINGS)
    assert json.dumps(sorted(multi)) == json.dumps(sorted(["analyze", "design", "design-optimize", "diagnose",
                                                            "export", "identify", "pdc", "simulate"]))
