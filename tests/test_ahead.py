"""Compiling ahead (sprag_atlas.plot.ahead, and its helper process .ahead_helper): the
helper of an atlas renders the figures to come at the quality test, the last first, and
never outlives the atlas."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from sprag_atlas.plot import ahead


def _gone(pid: int, within: float = 20.0) -> bool:
    """The process ``pid`` has ended (a zombie, not yet reaped by an init that does not
    reap, has ended too) within ``within`` seconds."""
    end = time.monotonic() + within
    while time.monotonic() < end:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.1)
    return False


def test_the_helper_takes_the_figures_after_the_first_the_last_first():
    # (the helper itself renders the nonlinear ones after the linear ones: main())
    assert ahead.helper_figures(["fig04", "fig05", "fig21"], "draft") == ["fig21", "fig05"]
    assert ahead.helper_figures(["fig04", "fig05"], "fine") == ["fig05"]
    assert ahead.helper_figures(["fig04"], "draft") == []  # nothing to do ahead of the atlas
    assert ahead.helper_figures(["fig04", "fig05"], "test") == []  # the atlas is as cheap as the helper


def test_the_helper_is_killed_and_its_folder_removed_when_the_block_ends():
    with ahead.compiling_ahead(["fig04", "fig05", "fig21"], "draft") as proc:
        assert proc is not None and proc.poll() is None
        folder = Path(proc.args[4])
        assert proc.args[5:] == ["fig21", "fig05"] and folder.is_dir()
    assert proc.returncode is not None and not folder.exists()


def test_the_helper_is_killed_when_the_atlas_fails():
    with pytest.raises(KeyboardInterrupt):
        with ahead.compiling_ahead(["fig04", "fig21"], "draft") as proc:
            raise KeyboardInterrupt  # Ctrl-C, or SIGTERM's Terminated, in the atlas
    assert proc.returncode is not None and not Path(proc.args[4]).exists()


def test_no_helper_where_the_cache_cannot_be_written(tmp_path, monkeypatch):
    # each process would compile into a private folder of its own: nothing shared
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("SPRAG_ATLAS_CACHE_DIR", str(blocker / "cache"))
    with ahead.compiling_ahead(["fig04", "fig21"], "draft") as proc:
        assert proc is None


def test_the_helper_renders_at_the_test_quality_and_skips_what_fails(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "sprag_atlas.plot.ahead_helper", str(os.getpid()), str(tmp_path),
                           "fig99", "fig14"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig14.png"]


def test_the_helper_ends_itself_when_the_atlas_dies_without_killing_it(tmp_path):
    # the atlas process SIGKILLed (no finally runs): the helper sees its parent gone
    code = textwrap.dedent(
        """
        import os, sys
        from sprag_atlas.plot.ahead import compiling_ahead
        proc = compiling_ahead(["fig04", "fig21", "fig20", "fig19"], "draft").__enter__()
        print(proc.pid, proc.args[4], flush=True)
        os._exit(0)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    pid, folder = out.stdout.split()
    assert _gone(int(pid), within=ahead.PARENT_POLL + 20.0)
    assert not Path(folder).exists()


def test_the_helper_stops_where_the_cache_already_holds_what_it_would_compile(tmp_path):
    # a warm cache (or the atlas ahead of it): the batched integrators and fig07 compile
    # nothing the second time, so the helper stops there and fig14 is not rendered (the
    # nonlinear figures come after the linear ones)
    def helper(folder):
        folder.mkdir()
        proc = subprocess.run([sys.executable, "-m", "sprag_atlas.plot.ahead_helper", str(os.getpid()), str(folder),
                               "fig14", "fig07"], capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr
        return sorted(p.name for p in folder.iterdir())

    helper(tmp_path / "first")  # compiles what a cold cache lacks
    assert ahead.IDLE_TASKS == 2 and helper(tmp_path / "again") == ["fig07.png"]
