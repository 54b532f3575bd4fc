"""``analyze --workers 2`` and ``--scheduler local:2`` print what the serial run prints.

The regression: with ``--workers 2`` the process pool's pickle could not send the controller (a
python-control 0.10 ``StateSpace`` holds two lambdas), so ``analyze`` stopped with "internal
error: AttributeError: Can't pickle local object 'StateSpace.__init__.<locals>.<lambda>'", or,
in about four runs of ten, hung with no output: the pool's ``shutdown(cancel_futures=True)``
after the error waited forever (cpython issue 116685). Now a state-space system crosses to a
worker as its matrices (:mod:`rths_design.parallel`), and the pool is shut down without it.

The commands run in this process (:func:`cli_in_process.run_main`), in a scratch directory that
sees the bundled ``examples/``. The comparison is of the whole standard output, character for
character. The fast test sweeps Table 7.1 over 1-5 Hz by both analyses (the sampled sweep ships
the controller, the E_SS sweep ships the plant and the controller again); the slow ones run the
README's ``analyze`` example and the two-floor partition of seed Table 8.3 as written.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from cli_in_process import run_main
from needs import import_or_fail

import_or_fail("distributed", "pip install '.[test]'")

#: Table 7.1 swept over 1-5 Hz (docs/interfaces.md section 6a), two partitions shown.
SHORT_SWEEP = """\
[partition]
family = "table_7_1"
sweep = {start = 1.0, stop = 5.0, step = 1.0}
show = [1.0, 5.0]
"""

PARALLEL = (["--workers", "2"], ["--scheduler", "local:2"])


@pytest.fixture(scope="module")
def scratch(tmp_path_factory, examples) -> Path:
    d = tmp_path_factory.mktemp("analyze_workers")
    (d / "examples").symlink_to(examples)
    (d / "short_sweep.toml").write_text(SHORT_SWEEP)
    return d


def _design(scratch: Path, argv: list) -> None:
    out = argv[argv.index("--out") + 1]
    if not (scratch / out).exists():
        rc, _, err = run_main(["design", *argv], scratch)
        assert rc == 0, err


def _same_on_workers(scratch: Path, argv: list) -> str:
    """The serial run's standard output, after checking that each parallel run prints it and
    writes the same JSON record (every number, E_SS along the sweep included, which is not
    printed)."""
    argv = argv + ["--json", "analysis.json"]
    rc, serial, err = run_main(argv, scratch)
    assert rc == 0, err
    assert "limit over" in serial
    record = (scratch / "analysis.json").read_text()
    for extra in PARALLEL:
        (scratch / "analysis.json").unlink()
        rc, out, err = run_main(argv + extra, scratch)
        assert rc == 0, f"{' '.join(extra)}: {err}"
        assert out == serial, f"{' '.join(extra)} printed other lines"
        assert (scratch / "analysis.json").read_text() == record, f"{' '.join(extra)} wrote other numbers"
    return serial


def test_analyze_on_workers_prints_the_serial_lines(scratch):
    """The inverse compensator of the README (eq. (1.7), alpha = 15; a one-state StateSpace once
    read) over a short sweep, both analyses: stable over it by both (seed: to 8 Hz)."""
    _design(scratch, ["examples/frame_eq6_17.toml", "--method", "inverse", "--alpha", "15", "--out", "inverse.json"])
    out = _same_on_workers(scratch, ["analyze", "examples/frame_eq6_17.toml", "--controller", "inverse.json",
                                     "--partition", "short_sweep.toml"])
    assert "continuous limit over reference frequency (Hz): stable over the whole sweep (1 to 5)" in out
    assert "E_SS" in out


@pytest.mark.slow          # about 40 s serial, 100 s in all
def test_the_readme_analyze_example_prints_the_serial_lines_on_workers(scratch):
    """README.md's ``analyze`` of ``k.json`` (its ``design`` example) over
    examples/partition_table7_1.toml, without its figure (drawn after the sweeps, here)."""
    _design(scratch, ["examples/frame_eq6_17.toml", "--out", "k.json"])
    out = _same_on_workers(scratch, ["analyze", "examples/frame_eq6_17.toml", "--controller", "k.json",
                                     "--partition", "examples/partition_table7_1.toml"])
    assert "sampled limit over reference frequency (Hz): stable to 19.836, unstable from 19.844" in out


@pytest.mark.slow          # about 50 s serial, 100 s in all
def test_the_two_floor_partition_prints_the_serial_lines_on_workers(scratch):
    """The two-floor plant of eq. (8.4) with the README's decoupled design (target eq. (8.5)) over
    the Table 8.3 configurations and the floor-mass sweep of examples/partition_two_floor.toml."""
    _design(scratch, ["examples/two_floor_eq8_4.toml", "--target", "examples/target_eq8_5.toml", "--out",
                      "k2.json"])
    out = _same_on_workers(scratch, ["analyze", "examples/two_floor_eq8_4.toml", "--controller", "k2.json",
                                     "--partition", "examples/partition_two_floor.toml"])
    assert "8000 / 8000 kg" in out and "sampled limit over mass per floor (kg)" in out
