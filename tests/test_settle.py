"""Issue 12, part 6: simulations that run until they settle, --t-end the maximum."""

import json

import pytest
from typer.testing import CliRunner

from sprag_atlas.cli import app
from sprag_atlas.commands.simulate import run_simulation
from sprag_atlas.scenes import SimulationScene
from sprag_atlas.simulate import integrate, settle
from sprag_atlas.store import open_series

# the designer's run of issue 12: "no limit cycle detected" at the old default t_end = 300,
# while --t-end 1500 found the cycle, period 5.49 s (m = 1 kg, k2 = 1 N/m: tau = t)
DESIGN = ["--model", "2d", "--mu0", "0.5", "--gamma", "2", "--sigma", "1.5", "--theta", "120", "--beta=-0.2"]


def _run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_run_lengths_double_up_to_the_maximum():
    assert settle.run_lengths(300.0, 3000.0) == [300.0, 600.0, 1200.0, 2400.0, 3000.0]
    assert settle.run_lengths(300.0, 150.0) == [150.0]
    assert settle.run_lengths(300.0, 600.0) == [300.0, 600.0]
    assert settle.DEFAULT_MAX_T_END == 10 * integrate.DEFAULT_T_END


def test_the_designers_run_finds_its_cycle_without_a_hand_set_t_end(tmp_path):
    # Done when: "a simulation that finds the cycle without a hand-set --t-end"
    res = _run("simulate", *DESIGN, "--json", "-o", tmp_path / "s.nc")
    assert res.exit_code == 0, res.output
    report = json.loads(res.stdout)
    assert report["limit_cycle"]["period"] == pytest.approx(5.49, abs=0.01)
    assert report["settling"]["state"] == "stick_slip" and report["settling"]["settled"]
    assert integrate.DEFAULT_T_END < report["settling"]["t_end"] <= settle.DEFAULT_MAX_T_END
    with open_series(tmp_path / "s.nc") as ds:  # and the file says so
        assert ds.attrs["settling"] == "stick_slip" and "period" in ds.attrs


def test_an_unsettled_run_says_so_and_its_suggestion_settles(tmp_path):
    res = _run("simulate", *DESIGN, "--t-end", 100, "-o", tmp_path / "a.nc")
    assert res.exit_code == 0, res.output
    warning = [line for line in res.stderr.splitlines() if line.startswith("warning:")]
    assert len(warning) == 1 and "not settled by t = 100 tau: the cycle is still converging" in warning[0]
    suggested = float(warning[0].rsplit("--t-end ", 1)[1])
    assert 300 < suggested < 1500
    with open_series(tmp_path / "a.nc") as ds:
        assert ds.attrs["settling"] == "unsettled" and ds.attrs["suggested_t_end"] == suggested
    res = _run("simulate", *DESIGN, "--t-end", suggested, "--no-settle", "--json", "-o", tmp_path / "b.nc")
    assert json.loads(res.stdout)["limit_cycle"]["period"] == pytest.approx(5.4875, abs=1e-3)


def test_steady_sliding_and_loss_of_contact_settle_at_once():
    real, result = run_simulation(SimulationScene(), {"eps": 0.5, "beta": 0.3}, {}, {}, settle=True)
    assert result.settling.state == "steady_sliding" and not result.settling.extended
    assert result.stop_time == pytest.approx(integrate.DEFAULT_T_END * real.time_scale)
    assert settle.deviation(result) <= settle.SETTLED_DEVIATION
    real, result = run_simulation(SimulationScene(), {"eps": 0.5, "beta": -0.1}, {}, {}, settle=True)
    assert result.settling.state == integrate.STATUS_LOSS_OF_CONTACT


def test_a_slow_decay_is_extended_and_its_suggestion_is_enough():
    point = {"eps": 0.5, "beta": 0.01}  # Re(lambda) = -0.0076 /tau: 1e-2 -> 1e-6 takes ~1200 tau
    _, short = run_simulation(SimulationScene(), point, {}, {"t_end": 500.0}, settle=True)
    assert short.settling.reason.startswith("still decaying to steady sliding")
    _, enough = run_simulation(SimulationScene(), point, {}, {"t_end": short.settling.suggested_t_end}, settle=False)
    assert settle.settling(enough).state == "steady_sliding"


def test_limits_end_the_extension_with_the_reason():
    # 300 tau takes ~305 steps; the next length (600) needs more than 400
    _, result = run_simulation(SimulationScene(), {"eps": 0.5, "beta": 0.01}, {}, {"max_steps": 400}, settle=True)
    assert result.stop_time == pytest.approx(300.0 * result.realisation.time_scale)
    assert not result.settling.settled and "a longer run is refused" in result.settling.reason


def test_no_settle_runs_exactly_t_end(tmp_path):
    res = _run("simulate", "--eps", 0.5, "--beta", 0.01, "--t-end", 50, "--no-settle", "--json", "-o",
               tmp_path / "c.nc")
    report = json.loads(res.stdout)
    assert report["settling"] is None and report["stop_time"] == pytest.approx(50.0)
    # a given --t-end is checked up front as the maximum
    res = _run("simulate", "--eps", 0.5, "--beta", 0.01, "--t-end", 1e12, "-o", tmp_path / "d.nc")
    assert res.exit_code == 2 and not (tmp_path / "d.nc").exists()


def test_the_closing_line_of_a_nonlinear_sweep():
    """The share unsettled, the t_end that settles those with a trend (the largest of
    their estimates times the 1.25 margin, 2 digits up), and how many show none."""
    import numpy as np

    from sprag_atlas import vocabulary as V
    from sprag_atlas.simulate.settle import UnsettledTally

    n = len(V.RESPONSE_FLAGS)
    u = V.RESPONSE_FLAGS.index("unsettled")
    tally = UnsettledTally.empty(n)
    tally.add(UnsettledTally.of_block(n, np.array([u, u, 1, 0]), np.array([400.0, np.nan, np.nan, np.nan])))
    tally.add(UnsettledTally.of_block(n, np.array([[u, 3]]), np.array([[1000.0, 5.0]])))
    assert tally.points == 6 and tally.counts[u] == 3
    line = tally.line(300.0, u)
    assert line.startswith("nonlinear runs: 50.0% of the points unsettled (3 of 6) at t_end = 300 tau")
    assert "--nonlinear t_end=1300 would settle the 2 whose" in line and "half of them by 880" in line
    assert "; 1 show no converging trend" in line
    done = UnsettledTally.of_block(n, np.array([0, 1]), np.array([np.nan, np.nan]))
    assert done.line(300.0, u) == "nonlinear runs: every one of the 2 points settled by t_end = 300 tau"


#: one point a response of the batched runs, 1-DOF and 2-DOF (tests/test_integrate.py,
#: tests/test_batch.py and tests/test_batch_2d.py name them)
SAME_PHYSICS = [
    (dict(model="1d", mu0=0.7, beta=0.3, sigma=0.3, eps=0.5), "steady_sliding"),
    (dict(model="1d", mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9), "stick_slip"),  # Case V
    (dict(model="1d", mu0=0.7, beta=-0.1, sigma=0.3, eps=0.5), "contact_lost"),
    (dict(model="1d", mu0=0.7, beta=-0.5, sigma=0.05, eps=0.0), "stuck"),  # the sprag under stiction
    (dict(model="2d", mu0=0.7, beta=0.5, sigma=0.3, eps=0.5, gamma=1.0), "steady_sliding"),
    (dict(model="2d", mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9, gamma=20.0, zeta_y=0.05), "stick_slip"),
    (dict(model="2d", mu0=0.7, beta=-0.3, sigma=0.3, eps=2.0, gamma=1.0), "contact_lost"),  # flutter to N = 0
    (dict(model="2d", mu0=0.7, beta=-0.5, sigma=0.05, eps=0.0, gamma=100.0, zeta_y=0.1), "stuck"),
]


@pytest.mark.parametrize("point,response", SAME_PHYSICS)
def test_a_run_says_what_the_sweep_says(point, response):
    # one vocabulary: simulate's status and settling are the response flag the batched runs
    # (a nonlinear sweep's `response`) give the same run; 2-DOF "stuck" was "completed" and
    # the words were loss_of_contact, limit_cycle and not_settled
    from sprag_atlas import vocabulary as V
    from sprag_atlas.simulate import realise
    from sprag_atlas.simulate.batch import BatchOptions, simulate_batch

    real = realise(**point)
    result, state = settle.simulate_until_settled(real, t_end=300.0)
    batch = simulate_batch([real], BatchOptions(t_end=300.0))
    assert state.state == V.RESPONSE_FLAGS[batch.response[0]] == response
    assert state.state in V.SETTLING_STATES and result.status in V.RUN_STATUSES
    assert result.status == (response if response in ("contact_lost", "stuck") else "completed")
