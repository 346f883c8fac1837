"""Output files (issue 10 §3, §6): what is refused, exclusive and atomic publication,
stale temporary files, a full disk, and every command's bad paths -- each failure one
line on stderr, exit 2, nothing left behind (no temporary file, no partial target, an
existing target untouched)."""

from __future__ import annotations

import errno
import os
import socket
import stat
import subprocess
import sys
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from conftest import REPO, listing
from sprag_atlas import outputs
from sprag_atlas.cli import app
from sprag_atlas.errors import InputError
from sprag_atlas.outputs import atomic_output, check_target, new_temp, publish, stale_temps

runner = CliRunner()

SMALL = ["--model", "1d", "--eps=-3:1:9", "--sigma", "0.1,0.3", "--beta=-1", "--no-progress"]


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def assert_one_line_error(r, field="output", code=2):
    assert r.exit_code == code, (r.exit_code, r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"error: {field}: "), lines[0]
    assert "Traceback" not in r.stderr
    return lines[0]


# ------------------------------------------------------------------ mounts (root only)
@contextmanager
def mounted_tmpfs(path: Path, options: str):
    """A tmpfs mounted at ``path`` for the block (the test is skipped where mounting is
    not permitted), unmounted afterwards."""
    path.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True)
    if r.returncode != 0:
        pytest.skip("cannot mount a tmpfs here (not root, or no permission)")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


@pytest.fixture
def full_dir(tmp_path):
    """A 200 KiB tmpfs filled to the last byte, with one existing file ``old.png``."""
    with mounted_tmpfs(tmp_path / "full", "size=200k") as d:
        (d / "old.png").write_bytes(b"old image")
        (d / "old.nc").write_bytes(b"old atlas")
        try:
            with open(d / "filler", "wb") as f:
                while True:
                    f.write(b"\0" * 4096)
                    f.flush()
        except OSError as exc:
            assert exc.errno == errno.ENOSPC
        yield d


@pytest.fixture
def read_only_dir(tmp_path):
    """A read-only tmpfs (root ignores permission bits, not a read-only mount)."""
    with mounted_tmpfs(tmp_path / "ro", "size=64k,ro") as d:
        yield d


# ------------------------------------------------------------------ non-regular targets
def _make(kind: str, path: Path, tmp_path: Path) -> None:
    if kind == "symlink":
        (tmp_path / "pointed.nc").write_bytes(b"pointed")
        path.symlink_to(tmp_path / "pointed.nc")
    elif kind == "dangling symlink":
        path.symlink_to(tmp_path / "nowhere.nc")
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(path))
        s.close()
    elif kind == "directory":
        path.mkdir()
    elif kind == "device":
        try:
            os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # a /dev/null of our own
        except PermissionError:
            pytest.skip("mknod not permitted")


KINDS = ["symlink", "dangling symlink", "fifo", "socket", "directory", "device"]


def _kind_of(path: Path) -> int:
    return stat.S_IFMT(os.lstat(path).st_mode)


@pytest.mark.parametrize("overwrite", [False, True])
@pytest.mark.parametrize("kind", KINDS)
def test_check_target_refuses_what_is_not_a_regular_file(tmp_path, kind, overwrite):
    target = tmp_path / "out.nc"
    _make(kind, target, tmp_path)
    with pytest.raises(InputError) as info:
        check_target(target, overwrite)
    assert info.value.field == "output"


@pytest.mark.parametrize("kind", KINDS)
def test_sweep_never_replaces_a_non_regular_target(tmp_path, kind):
    target = tmp_path / "out.nc"
    _make(kind, target, tmp_path)
    before = sorted(listing(tmp_path)), _kind_of(target)
    for flags in ([], ["--overwrite"]):
        r = invoke("sweep", *SMALL, "-o", target, *flags)
        assert_one_line_error(r)
        assert (sorted(listing(tmp_path)), _kind_of(target)) == before
    if kind == "symlink":
        assert (tmp_path / "pointed.nc").read_bytes() == b"pointed"
    if kind == "dangling symlink":
        assert not (tmp_path / "nowhere.nc").exists()


def test_plot_and_figure_never_replace_a_device(tmp_path, atlas):
    dev = tmp_path / "null.png"
    _make("device", dev, tmp_path)
    assert_one_line_error(invoke("plot", atlas, "-o", dev))
    assert_one_line_error(invoke("figure", "fig07", "--quality", "test", "-o", dev))
    assert stat.S_ISCHR(os.lstat(dev).st_mode)


# ------------------------------------------------------------------ the input file
@pytest.fixture
def atlas(tmp_path):
    import sprag_atlas

    path = tmp_path / "atlas.nc"
    sprag_atlas.sweep(model="1d", eps="-3:1:9", sigma="0.1,0.3", beta=-1.0, output=path).close()
    return path


def test_sweep_refuses_to_write_over_its_scene(tmp_path):
    scene = tmp_path / "scene.toml"
    text = (REPO / "sweeps" / "example_1d.toml").read_text()
    scene.write_text(text)
    os.link(scene, tmp_path / "hard.nc")
    (tmp_path / "sub").mkdir()
    for out in (scene, tmp_path / "hard.nc", tmp_path / "sub" / ".." / "scene.toml"):
        r = invoke("sweep", scene, "--eps=0:1:3", "-o", out, "--overwrite", "--no-progress")
        line = assert_one_line_error(r)
        assert "input" in line
    assert scene.read_text() == text
    assert listing(tmp_path) == ["hard.nc", "scene.toml", "sub"]


def test_plot_refuses_its_input_as_output(tmp_path, atlas):
    same = tmp_path / "atlas.png"
    os.link(atlas, same)  # an atlas named .png: plot's default output is the input itself
    content = atlas.read_bytes()
    assert_one_line_error(invoke("plot", same))
    assert_one_line_error(invoke("plot", atlas, "-o", same))
    assert same.read_bytes() == content


def test_simulate_refuses_its_scene_as_output(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text((REPO / "sweeps" / "fig15.toml").read_text())
    os.link(scene, tmp_path / "s.nc")
    r = invoke("simulate", scene, "-o", tmp_path / "s.nc", "--overwrite", "--t-end", "5")
    assert_one_line_error(r)
    assert (tmp_path / "s.nc").read_text() == scene.read_text()


# ------------------------------------------------------------------ exclusive publication
def test_publish_without_overwrite_never_replaces(tmp_path):
    """The check-then-rename race: a target that appears after every check is kept."""
    target = tmp_path / "a.nc"
    tmp = new_temp(target)
    tmp.write_bytes(b"new")
    target.write_bytes(b"theirs")  # appeared after the up-front check
    with pytest.raises(InputError, match="appeared"):
        publish(tmp, target, overwrite=False)
    assert target.read_bytes() == b"theirs"
    publish(tmp, target, overwrite=True)
    assert target.read_bytes() == b"new" and listing(tmp_path) == ["a.nc"]


def test_publish_falls_back_without_hard_links(tmp_path, monkeypatch):
    def no_links(*a, **k):
        raise OSError(errno.EPERM, "Operation not permitted")

    monkeypatch.setattr(outputs.os, "link", no_links)
    target = tmp_path / "a.nc"
    with atomic_output(target, overwrite=False) as tmp:
        tmp.write_bytes(b"one")
    assert target.read_bytes() == b"one"
    with pytest.raises(InputError, match="appeared"):
        with atomic_output(target, overwrite=False) as tmp:
            tmp.write_bytes(b"two")
    assert target.read_bytes() == b"one" and listing(tmp_path) == ["a.nc"]


def test_atomic_output_failure_leaves_nothing(tmp_path):
    target = tmp_path / "a.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_output(target, keep_suffix=True) as tmp:
            assert tmp.suffix == ".png" and tmp.parent == tmp_path
            tmp.write_bytes(b"half")
            raise RuntimeError("boom")
    assert listing(tmp_path) == ["a.png"] and target.read_bytes() == b"old"


# ------------------------------------------------------------------ stale temporary files
def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temps_of_dead_runs_only(tmp_path):
    target = tmp_path / "a.nc"
    host = outputs._host()
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        names = {
            "dead": f".a.nc.{_dead_pid()}.{host}.0badf00d.tmp",
            "dead image": f".a.nc.{_dead_pid()}.{host}.0badf00d.tmp.png",
            "live": f".a.nc.{live.pid}.{host}.0badf00d.tmp",
            "me": f".a.nc.{os.getpid()}.{host}.0badf00d.tmp",
            "other host": f".a.nc.{_dead_pid()}.elsewhere.0badf00d.tmp",
            "other target": f".b.nc.{_dead_pid()}.{host}.0badf00d.tmp",
            "old style": ".a.nc.x1y2z3.tmp",
        }
        for name in names.values():
            (tmp_path / name).write_bytes(b"x")
        assert [p.name for p in stale_temps(target)] == sorted([names["dead"], names["dead image"]])
        tmp = new_temp(target)  # a new run to the same target removes them
        assert tmp.name.startswith(f".a.nc.{os.getpid()}.{host}.")
        left = set(listing(tmp_path))
        assert names["dead"] not in left and names["dead image"] not in left
        assert left == {tmp.name} | {n for k, n in names.items() if not k.startswith("dead")}
    finally:
        live.kill()
        live.wait()


def test_next_sweep_removes_a_dead_runs_temp(tmp_path):
    stale = tmp_path / f".a.nc.{_dead_pid()}.{outputs._host()}.deadbeef.tmp"
    stale.write_bytes(b"left by a killed run")
    r = invoke("sweep", *SMALL, "-o", tmp_path / "a.nc")
    assert r.exit_code == 0, r.stderr
    assert listing(tmp_path) == ["a.nc"]


# ------------------------------------------------------------------ a full disk
def _full_disk_line(r):
    line = assert_one_line_error(r)
    assert line.startswith("error: output: no space left on device"), line
    return line


def test_full_disk_sweep(full_dir):
    before = listing(full_dir)
    _full_disk_line(invoke("sweep", *SMALL[:-1], "--eps=-3:1:400", "--sigma", "log:0.01:10:100",
                           "--no-progress", "-o", full_dir / "a.nc"))
    _full_disk_line(invoke("sweep", *SMALL, "-o", full_dir / "old.nc", "--overwrite"))
    assert listing(full_dir) == before
    assert (full_dir / "old.nc").read_bytes() == b"old atlas"


@pytest.mark.parametrize("name", ["new.png", "new.svg", "old.png"])
def test_full_disk_plot(full_dir, atlas, name):
    before = listing(full_dir)
    _full_disk_line(invoke("plot", atlas, "-o", full_dir / name))
    assert listing(full_dir) == before
    assert (full_dir / "old.png").read_bytes() == b"old image"


def test_full_disk_figure_atlas_simulate(full_dir):
    before = listing(full_dir)
    _full_disk_line(invoke("figure", "fig07", "--quality", "test", "-o", full_dir / "f.svg"))
    _full_disk_line(invoke("atlas", "--only", "fig07", "--quality", "test", "-o", full_dir / "gallery"))
    _full_disk_line(invoke("simulate", "--eps", "0.9", "--beta=-0.1", "--t-end", "20", "-o", full_dir / "s.nc"))
    assert listing(full_dir) == before


def test_full_disk_reported_by_fsync(tmp_path, atlas, monkeypatch):
    """Without a tmpfs: the disk fills at the last moment (fsync reports ENOSPC)."""
    def no_space(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    (tmp_path / "old.png").write_bytes(b"old image")
    before = listing(tmp_path)
    monkeypatch.setattr(outputs.os, "fsync", no_space)
    _full_disk_line(invoke("sweep", *SMALL, "-o", tmp_path / "a.nc"))
    _full_disk_line(invoke("plot", atlas, "-o", tmp_path / "old.png"))
    _full_disk_line(invoke("plot", atlas, "-o", tmp_path / "p.svg"))
    assert listing(tmp_path) == before and (tmp_path / "old.png").read_bytes() == b"old image"


def test_full_disk_while_drawing(tmp_path, atlas, monkeypatch):
    """matplotlib's own write fails half way: the partial file is removed."""
    from sprag_atlas.plot import maps

    def half_then_full(fig, path, dpi=None):
        Path(path).write_bytes(b"\x89PNG half")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(maps, "save_figure", half_then_full)
    _full_disk_line(invoke("plot", atlas, "-o", tmp_path / "p.png"))
    assert listing(tmp_path) == ["atlas.nc"]


# ------------------------------------------------------------------ every command's bad paths
def _bad_outputs(tmp_path: Path, suffix: str):
    (tmp_path / "file.txt").write_text("a file")
    (tmp_path / f"adir{suffix}").mkdir()
    return {
        "missing folder": tmp_path / "nodir" / f"out{suffix}",
        "a folder": tmp_path / f"adir{suffix}",
        "file as folder": tmp_path / "file.txt" / f"out{suffix}",
    }


def _commands(atlas: Path):
    return {
        "sweep": (["sweep", *SMALL, "-o"], ".nc"),
        "plot": (["plot", atlas, "-o"], ".png"),
        "figure": (["figure", "fig07", "--quality", "test", "-o"], ".png"),
        "simulate": (["simulate", "--eps", "0.9", "--beta=-0.1", "--t-end", "5", "-o"], ".nc"),
    }


@pytest.mark.parametrize("command", ["sweep", "plot", "figure", "simulate"])
@pytest.mark.parametrize("case", ["missing folder", "a folder", "file as folder"])
def test_bad_output_paths(tmp_path, atlas, command, case):
    args, suffix = _commands(atlas)[command]
    bad = _bad_outputs(tmp_path, suffix)
    before = listing(tmp_path), listing(tmp_path / f"adir{suffix}")
    r = invoke(*args, bad[case], *(["--overwrite"] if command in ("sweep", "simulate") else []))
    assert_one_line_error(r)
    assert (listing(tmp_path), listing(tmp_path / f"adir{suffix}")) == before


@pytest.mark.parametrize("command", ["sweep", "plot", "figure", "simulate", "atlas"])
def test_read_only_folder(read_only_dir, atlas, command):
    if command == "atlas":
        args = ["atlas", "--only", "fig07", "--quality", "test", "-o", read_only_dir / "gallery"]
    else:
        args, suffix = _commands(atlas)[command]
        args = [*args, read_only_dir / f"out{suffix}"]
    line = assert_one_line_error(invoke(*args))
    assert "not writable" in line
    assert listing(read_only_dir) == []


@pytest.mark.parametrize("case", ["file", "file as folder", "dangling symlink", "fifo inside"])
def test_atlas_bad_folders(tmp_path, case):
    (tmp_path / "file.txt").write_text("a file")
    out = {"file": tmp_path / "file.txt", "file as folder": tmp_path / "file.txt" / "gallery",
           "dangling symlink": tmp_path / "link", "fifo inside": tmp_path / "gallery"}[case]
    if case == "dangling symlink":
        out.symlink_to(tmp_path / "nowhere")
    if case == "fifo inside":
        out.mkdir()
        os.mkfifo(out / "index.html")
    before = listing(tmp_path)
    assert_one_line_error(invoke("atlas", "--only", "fig07", "--quality", "test", "-o", out))
    assert listing(tmp_path) == before
    if case == "fifo inside":
        assert listing(out) == ["index.html"] and stat.S_ISFIFO(os.lstat(out / "index.html").st_mode)


def test_atlas_publishes_everything_or_nothing(tmp_path, monkeypatch):
    from sprag_atlas.plot import gallery

    real = gallery.index_html
    monkeypatch.setattr(gallery, "index_html", lambda *a: (_ for _ in ()).throw(OSError(errno.EIO, "I/O error")))
    r = invoke("atlas", "--only", "fig07", "--quality", "test", "-o", tmp_path / "new" / "gallery")
    assert_one_line_error(r)
    assert listing(tmp_path) == []  # the folders this run created are gone too
    monkeypatch.setattr(gallery, "index_html", real)
    r = invoke("atlas", "--only", "fig07", "--quality", "test", "-o", tmp_path / "gallery")
    assert r.exit_code == 0, r.stderr
    # (issue 29: and the figure's explorer page, which the index links)
    assert listing(tmp_path / "gallery") == ["fig07.html", "fig07.png", "index.html"]


@pytest.mark.parametrize("command", ["info", "plot"])
def test_bad_input_paths(tmp_path, command):
    os.mkfifo(tmp_path / "fifo.nc")  # would block a reader forever
    (tmp_path / "file.txt").write_text("a file")
    for path in (tmp_path / "none.nc", tmp_path, tmp_path / "fifo.nc", tmp_path / "file.txt" / "a.nc"):
        extra = ["-o", tmp_path / "out.png"] if command == "plot" else []
        assert_one_line_error(invoke(command, path, *extra), "file")
    assert listing(tmp_path) == ["fifo.nc", "file.txt"]


# ------------------------------------------------------------------ atlas-like files with bad content
def _bad_files(tmp_path: Path, atlas: Path) -> dict[str, Path]:
    good = xr.load_dataset(atlas).drop_encoding()
    files = {}

    def save(name, ds, **kw):
        files[name] = tmp_path / f"{name}.nc"
        ds.to_netcdf(files[name], **kw)

    d = good.copy(deep=True)
    d["regime"].values[0, 0] = 9
    save("code_9", d)
    d = good.copy(deep=True)
    d["regime"].values[1, 0] = -3
    save("code_-3", d)
    d = good.copy(deep=True)
    d["regime"] = d["regime"].astype(float)
    d["regime"].values[0, 0] = np.nan
    save("nan_regimes", d)
    save("string_axis", good.assign_coords(sigma=["a", "b"]))
    save("empty_axis", good.isel(eps=slice(0, 0)))
    save("no_atlas_variables", good.drop_vars(list(good.data_vars)))
    save("no_model", xr.Dataset({"x": ("t", np.arange(3.0))}))
    files["not_netcdf"] = tmp_path / "not_netcdf.nc"
    files["not_netcdf"].write_text("hello\n")
    raw = atlas.read_bytes()
    files["truncated"] = tmp_path / "truncated.nc"
    files["truncated"].write_bytes(raw[: len(raw) // 2])
    # a corrupt chunk: zlib chunks of varied codes, bytes flipped in the middle of the data
    rng = np.random.default_rng(0)
    big = xr.Dataset(
        {"regime": (("eps", "sigma"), rng.integers(0, 6, (400, 400)).astype(np.int8), good.regime.attrs),
         "frequency": (("eps", "sigma"), rng.random((400, 400)), good.frequency.attrs)},
        coords={"eps": np.linspace(-3, 1, 400), "sigma": np.linspace(0.1, 1, 400)}, attrs=good.attrs,
    )
    enc = {"zlib": True, "chunksizes": (100, 100)}
    for var in ("regime", "frequency"):
        name = f"corrupt_{var}"
        path = tmp_path / f"{name}.nc"
        big[[var]].to_netcdf(path, encoding={var: enc})
        data = bytearray(path.read_bytes())
        at = int(len(data) * 0.6)
        data[at:at + 64] = bytes(b ^ 0x5A for b in data[at:at + 64])
        path.write_bytes(bytes(data))
        files[name] = path
    return files


def test_info_and_plot_on_bad_atlas_files(tmp_path, atlas):
    files = _bad_files(tmp_path, atlas)
    for name, path in files.items():
        var = "frequency" if name == "corrupt_frequency" else "regime"
        commands = [["plot", path, "--var", var, "-o", tmp_path / "o.png"]]
        if name != "corrupt_frequency":  # info reads the coordinates and regime only
            commands += [["info", path], ["info", path, "--json"]]
        for args in commands:
            r = invoke(*args)
            assert r.exit_code == 2, (name, args, r.stderr, r.exception)
            lines = r.stderr.splitlines()
            assert len(lines) == 1 and lines[0].startswith("error: file: "), (name, args, r.stderr)
    assert not (tmp_path / "o.png").exists()
    assert not [n for n in listing(tmp_path) if n.startswith(".")]


# ------------------------------------------------------------------ the CLI's last line of defence
def test_os_error_is_one_line_exit_2(tmp_path, monkeypatch):
    import sprag_atlas.scenes as scenes

    def broken(*a, **k):
        raise PermissionError(errno.EACCES, "Permission denied", "/some/file")

    monkeypatch.setattr(scenes, "build_scene", broken)
    line = assert_one_line_error(invoke("sweep", *SMALL, "-o", tmp_path / "a.nc"), "io")
    assert "Permission denied" in line and "/some/file" in line
    assert listing(tmp_path) == []


def test_no_warnings_before_the_error_line(tmp_path, monkeypatch):
    import sprag_atlas.scenes as scenes

    def warns_then_fails(*a, **k):
        np.float64(1e308) * 10  # an overflow RuntimeWarning, as a bad axis once gave
        warnings.warn("something odd", RuntimeWarning)
        raise InputError("eps", "bad")

    monkeypatch.setattr(scenes, "build_scene", warns_then_fails)
    with np.errstate(over="warn"), warnings.catch_warnings(record=True) as escaped:
        warnings.simplefilter("always")
        r = invoke("sweep", *SMALL, "-o", tmp_path / "a.nc")
    assert_one_line_error(r, "eps")
    assert escaped == []  # none reached the terminal (or pytest) ahead of the line


def test_warnings_of_a_successful_run_come_after_as_one_line_each(tmp_path, monkeypatch):
    import sprag_atlas.scenes as scenes

    real = scenes.build_scene

    def warns(*a, **k):
        warnings.warn("first\nsecond line", UserWarning)
        return real(*a, **k)

    monkeypatch.setattr(scenes, "build_scene", warns)
    r = invoke("sweep", *SMALL, "-o", tmp_path / "a.nc")
    assert r.exit_code == 0
    assert r.stderr.splitlines() == ["warning: UserWarning: first second line"]


def test_a_bare_name_is_written_in_the_current_folder(tmp_path, monkeypatch):
    # Path("a.png").parent is Path("."): checks, temporary file and publication there
    monkeypatch.chdir(tmp_path)
    assert check_target("a.png", False) == Path("a.png")
    with atomic_output("a.png", False, keep_suffix=True) as tmp:
        assert tmp.parent == Path(".")
        tmp.write_bytes(b"image")
    assert (tmp_path / "a.png").read_bytes() == b"image"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]
    with pytest.raises(InputError, match="exists"):
        check_target("a.png", False)
