"""html.write: one content, two files."""

from __future__ import annotations

import pytest

from granshock_cli.report import html, render
from granshock_cli.report.figures import Figure


def test_write_puts_both_files_in_the_directory(make_data, tmp_path):
    data = make_data(sweep_configs={"/s/one": "a: <1>\n"})
    figs = [Figure("fig3", "Fig. 3", "", skipped="no <crystal>")]
    page, md = html.write(data, figs, tmp_path)
    assert (page, md) == (f"{tmp_path}/report.html", f"{tmp_path}/report.md")
    page_text = (tmp_path / "report.html").read_text(encoding="utf-8")
    md_text = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "Fig. 3: skipped (no &lt;crystal&gt;)." in page_text
    assert "<pre>a: &lt;1&gt;\n</pre>" in page_text
    assert md_text.startswith("# granshock report\n\n")
    assert "*Fig. 3: skipped (no <crystal>).*" in md_text and "Sweep config" not in md_text


def test_a_failed_rendering_leaves_the_previous_report(make_data, tmp_path, monkeypatch):
    (tmp_path / "report.html").write_text("the previous page\n")
    (tmp_path / "report.md").write_text("the previous markdown\n")

    def fails(content):
        raise RuntimeError("renderer broke")

    monkeypatch.setattr(render, "to_markdown", fails)
    with pytest.raises(RuntimeError, match="renderer broke"):
        html.write(make_data(), [], tmp_path)
    assert (tmp_path / "report.html").read_text() == "the previous page\n"
    assert (tmp_path / "report.md").read_text() == "the previous markdown\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html", "report.md"]
    monkeypatch.undo()
    html.write(make_data(), [], tmp_path)  # and without the failure both are replaced
    assert (tmp_path / "report.md").read_text().startswith("# granshock report")
    assert (tmp_path / "report.html").read_text().startswith("<!DOCTYPE html>")
