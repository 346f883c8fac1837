"""The atlas folder (sprag_atlas.plot.gallery): each figure published as it is done,
the index valid at every moment (issue 29, item 5)."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path

import pytest

from sprag_atlas.plot import gallery
from sprag_atlas.plot.spec import FigureSpec

PNG = bytes.fromhex("89504e470d0a1a0a0000000d4948445200000001000000010806000000"
                    "1f15c4890000000d49444154789c63000100000500010d0a2db40000000049454e44ae426082")


class _Page(HTMLParser):
    """The images, figure ids and refresh of a page; fails on a tag left open at the end."""

    def __init__(self, text: str):
        super().__init__()
        self.images, self.figures, self.refresh, self.open = [], [], False, []
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a["src"])
        elif tag == "meta" and a.get("http-equiv") == "refresh":
            self.refresh = True
        elif tag not in ("meta", "img", "br"):
            self.open.append(tag)
            if tag == "figure":
                self.figures.append(a["id"])

    def handle_endtag(self, tag):
        assert self.open and self.open[-1] == tag, (tag, self.open)
        self.open.pop()


def _specs(fail: str | None = None, seen=None):
    def make(name):
        def render(out: Path, quality: str) -> dict:
            if seen is not None:
                seen(name)
            if name == fail:
                raise RuntimeError(f"{name} failed")
            out.write_bytes(PNG)
            return {"quality": quality}
        return FigureSpec(name=name, caption=f"{name}: a caption long enough for the index page", render=render)
    return {n: make(n) for n in ("figa", "figb", "figc")}


def test_each_figure_is_published_as_it_is_done_and_the_index_is_valid_meanwhile(tmp_path, monkeypatch):
    out = tmp_path / "atlas"
    pages = []

    def look(name):  # when a figure starts rendering: what a reader sees at that moment
        page = _Page((out / "index.html").read_text(encoding="utf-8"))
        for src in page.images:
            assert (out / src).read_bytes() == PNG  # whole, not partial
        temps = [p.name for p in out.iterdir() if p.name.startswith(".")]
        assert len(temps) == 1 and temps[0].startswith(f".{name}.png.")  # only the one being rendered
        pages.append((name, page))

    monkeypatch.setattr(gallery, "all_figures", lambda: _specs(seen=look))
    lines = []
    entries = gallery.render_atlas(out, "test", report=lines.append)
    assert [e.image for e in entries] == ["figa.png", "figb.png", "figc.png"]
    assert [(n, p.figures, p.refresh) for n, p in pages] == [
        ("figa", [], True), ("figb", ["figa"], True), ("figc", ["figa", "figb"], True)]
    final = _Page((out / "index.html").read_text(encoding="utf-8"))
    assert final.figures == ["figa", "figb", "figc"] and not final.refresh
    assert lines[0] == f"index: {out / 'index.html'} (updated as each figure is done)"
    assert [line.split(":")[0] for line in lines[1:]] == ["figa", "figb", "figc"]
    assert lines[1].startswith(f"figa: {out / 'figa.png'} (")


def test_a_failure_keeps_what_was_done_with_a_valid_index(tmp_path, monkeypatch):
    out = tmp_path / "atlas"
    monkeypatch.setattr(gallery, "all_figures", lambda: _specs(fail="figb"))
    with pytest.raises(RuntimeError):
        gallery.render_atlas(out, "test")
    page = _Page((out / "index.html").read_text(encoding="utf-8"))
    assert page.figures == ["figa"] and page.images == ["figa.png"] and not page.refresh
    assert sorted(p.name for p in out.iterdir()) == ["figa.png", "index.html"]


def test_a_failure_before_any_figure_removes_the_folder_it_made(tmp_path, monkeypatch):
    out = tmp_path / "atlas"
    monkeypatch.setattr(gallery, "all_figures", lambda: _specs(fail="figa"))
    with pytest.raises(RuntimeError):
        gallery.render_atlas(out, "test")
    assert not out.exists()
