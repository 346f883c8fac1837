"""The README's design session, run as written (issue 12, "Done when").

The commands are read from the README's section "A design session" (every line of its
```bash blocks), run in order in one folder through the package's CLI, and what the README
says they show is checked: a map in theta with overlays, the verdict "no stable region,
unstable by negative damping", the stable theta interval at beta = +0.2, sigma = 0.3 as
numbers, a CSV, growth rates in 1/s and frequencies in Hz from a dimensional design, and a
simulation that finds the cycle without a hand-set --t-end.
"""

from __future__ import annotations

import csv
import re
import shlex
from pathlib import Path

import pytest
import xarray as xr
from typer.testing import CliRunner

from sprag_atlas.cli import app

README = Path(__file__).resolve().parents[1] / "README.md"


def session_commands() -> list[list[str]]:
    text = README.read_text(encoding="utf-8")
    section = text.split("## A design session", 1)[1].split("\n## ", 1)[0]
    commands = []
    for block in re.findall(r"```bash\n(.*?)```", section, re.S):
        for line in block.splitlines():
            line = line.split(" #", 1)[0].strip()
            if line:
                commands.append(shlex.split(line))
    return commands


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    folder = tmp_path_factory.mktemp("design")
    runner, outputs = CliRunner(), []
    for argv in session_commands():
        assert argv[0] == "sprag-atlas"
        args = [a if not a.endswith((".nc", ".png", ".csv")) else str(folder / a) for a in argv[1:]]
        result = runner.invoke(app, args)
        assert result.exit_code == 0, (argv, result.stderr, result.stdout)
        outputs.append((argv, result.stdout))
    return folder, outputs


def _stdout(outputs, *words):
    return next(out for argv, out in outputs if all(w in argv for w in words))


def test_the_session_has_what_the_issue_asks_for():
    verbs = [argv[1] for argv in session_commands()]
    assert {"sweep", "info", "plot", "export", "design", "simulate"} <= set(verbs)


def test_the_map_is_in_theta_with_overlays(session):
    folder, _ = session
    with xr.open_dataset(folder / "design.nc") as ds:
        assert ds.regime.dims[0] == "theta" and "stability" in ds
    assert (folder / "design.png").stat().st_size > 10_000


def test_the_verdict_is_no_stable_region_by_negative_damping(session):
    _, outputs = session
    info = _stdout(outputs, "info", "design.nc")
    verdict = next(line for line in info.splitlines() if line.startswith("verdict"))
    assert "no stable region, unstable by negative damping" in verdict


def test_the_stable_theta_interval_is_given_as_numbers(session):
    _, outputs = session
    info = _stdout(outputs, "--intervals")
    assert re.search(r"10 \(grid end\) \.\. 90 \(then marginal\)", info)


def test_the_csv_names_regimes_and_verdicts_and_carries_units(session):
    folder, _ = session
    with open(folder / "b02.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert header[0] == "theta [degree]" and "regime" in header and "stability" in header
    body = rows[1:]
    assert len(body) == 161
    assert {r[header.index("stability")] for r in body} >= {"stable", "damping_destabilised"}


def test_a_dimensional_design_gives_growth_rates_in_1_per_s_and_frequencies_in_hz(session):
    folder, _ = session
    with xr.open_dataset(folder / "pad.nc") as ds:
        assert ds.growth_rate_per_s.attrs["units"] == "s-1"
        assert ds.frequency_hz.attrs["units"] == "Hz"
        assert float(ds.frequency_hz.max()) > 1.0
    assert (folder / "pad.png").stat().st_size > 10_000


def test_the_simulation_finds_the_cycle_without_a_hand_set_t_end(session):
    folder, outputs = session
    argv = next(a for a, _ in outputs if a[1] == "simulate")
    assert "--t-end" not in argv
    with xr.open_dataset(folder / "s.nc", decode_times=False) as ds:
        assert ds.attrs["period"] == pytest.approx(5.49, abs=0.01)
    assert (folder / "s.png").stat().st_size > 10_000
