"""html.write: one content, two files."""

from __future__ import annotations

from granshock_cli.report import html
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
