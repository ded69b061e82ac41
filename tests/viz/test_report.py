"""`escs reproduce --out DIR`: a self-contained report, tables and figures, written safely."""

import io
import json
from html.parser import HTMLParser

import pytest

from escs._io import write_text
from escs.cli import main
from escs.viz import report as report_module
from escs.viz.report import write_report

FIGURES = [
    "figure-04-trajectories",
    "figure-05-table-1-injuries",
    "figure-07-fit-synthetic",
    "figure-08-crash-model",
    "figure-09-fuzzy-universes",
    "figure-10-crash-example",
    "figure-11-fuzzy-example",
    "figure-12-costs",
    "figure-13-costs",
    "figure-14-costs",
    "decision-map",
]


class Resources(HTMLParser):
    def __init__(self):
        super().__init__()
        self.attributes: list[tuple[str, str, str]] = []
        self.tags: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for name, value in attrs:
            self.attributes.append((tag, name, value or ""))
            if name == "id":
                self.ids.add(value or "")


@pytest.fixture
def written(paper_report):
    return paper_report


def test_report_is_self_contained(written):
    html = (written / "report.html").read_text(encoding="utf-8")
    parser = Resources()
    parser.feed(html)
    for tag, name, value in parser.attributes:
        if tag == "a" and name == "href" and not value.startswith("#"):
            # links (not resources) to the files written beside the report
            assert (written / value).is_file(), value
            assert not value.startswith("/")
            assert ":" not in value
            assert ".." not in value
        elif name in ("src", "href", "srcset", "data", "poster"):
            assert value.startswith(("data:", "#")), (tag, name, value[:60])
    assert "script" not in parser.tags
    assert "link" not in parser.tags
    assert "http://" not in html
    assert "https://" not in html
    assert "@import" not in html


def test_report_contains_every_figure_and_table(written):
    html = (written / "report.html").read_text(encoding="utf-8")
    parser = Resources()
    parser.feed(html)
    for name in FIGURES:
        assert f"figure-{name}" in parser.ids
        assert (written / "figures" / f"{name}.png").stat().st_size > 1000
        assert (written / "figures" / f"{name}.svg").read_text().lstrip().startswith("<?xml")
    for table in (
        "example-corrected",
        "example-published",
        "crash-model",
        "tables-8-10-published",
        "tables-8-10-corrected",
        "table-11-published",
        "decisions",
        "fit-lpm",
        "study-published",
    ):
        assert f"table-{table}" in parser.ids
        assert (written / "tables" / f"{table}.csv").is_file()
        data = json.loads((written / "tables" / f"{table}.json").read_text())
        assert data["name"] == table
        assert data["rows"]
    assert html.count('src="data:image/png;base64,') == len(FIGURES)
    assert "Fact 5" in html
    assert "Fact 12" in html


def test_report_escapes_user_text(written):
    html = (written / "report.html").read_text(encoding="utf-8")
    assert "<script>alert" not in html
    assert "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co" in html


def test_tables_hold_the_printed_and_computed_values(written):
    rows = json.loads((written / "tables" / "example-published.json").read_text())["rows"]
    barrier = next(r for r in rows if r["quantity"] == "cost_barrier")
    assert barrier["printed"] == 390.2
    assert barrier["computed"] == pytest.approx(389.81, abs=0.01)
    csv = (written / "tables" / "tables-8-10-published.csv").read_text().splitlines()
    assert len(csv) == 46
    assert csv[0].startswith("source,case,printed_pedestrians")


@pytest.mark.parametrize("convention", ["published", "corrected"])
def test_tables_8_10_are_two_stacked_halves_with_the_row_keys(written, convention):
    html = (written / "report.html").read_text(encoding="utf-8")
    for who in ("pedestrians", "occupants"):
        start = html.index(f'<table id="table-tables-8-10-{convention}-{who}">')
        table = html[start : html.index("</table>", start)]
        assert f"Tables 8-10 (convention: {convention}): cost of the {who}" in table
        headers = table[table.index("<thead>") : table.index("</thead>")]
        for label in ("source", "case", "printed", "computed", "deviation", "status", "facts"):
            assert f">{label}</th>" in headers
        assert table.count("<tr>") + table.count('<tr class="has-check">') == 46  # + header


def test_the_file_list_links_every_file(written):
    html = (written / "report.html").read_text(encoding="utf-8")
    files = html[html.index('<ul class="files">') :]
    manifest = json.loads((written / "manifest.json").read_text())
    for name in manifest["files"]:
        assert f'<li><a href="{name}"><code>{name}</code></a></li>' in files


def test_manifest_lists_every_file(written):
    manifest = json.loads((written / "manifest.json").read_text())
    for name in manifest["files"]:
        assert (written / name).is_file(), name
    on_disk = {str(p.relative_to(written)) for p in written.rglob("*") if p.is_file()}
    assert on_disk == set(manifest["files"]) | {"manifest.json"}


def test_rerun_replaces_cleanly_and_keeps_foreign_files(report_stub, tmp_path):
    write_report(tmp_path)
    stale = tmp_path / "figures" / "figure-99-old.png"
    stale.write_bytes(b"old")
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    manifest["files"].append("figures/figure-99-old.png")
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    mine = tmp_path / "notes.txt"
    mine.write_text("keep")
    result = write_report(tmp_path)
    assert not stale.exists()
    assert mine.read_text() == "keep"
    assert result.html == tmp_path / "report.html"
    assert not list(tmp_path.rglob("*.tmp"))


def test_failed_write_keeps_the_previous_report(report_stub, tmp_path, monkeypatch):
    write_text(tmp_path / "report.html", "previous report")

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(report_module, "write_text", fail)
    with pytest.raises(OSError, match="No space left"):
        write_report(tmp_path)
    assert (tmp_path / "report.html").read_text() == "previous report"


def test_reproduce_without_out_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--convention", "published"], stdout=io.StringIO()) == 0
    assert list(tmp_path.iterdir()) == []


def test_write_report_rejects_a_file(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(ValueError, match=r"^Invalid out '.*file': must be a directory"):
        write_report(target)


def test_a_foreign_manifest_deletes_nothing(report_stub, tmp_path):
    precious = tmp_path / "important.txt"
    precious.write_text("mine")
    (tmp_path / "figures").mkdir()
    figure = tmp_path / "figures" / "old.png"
    figure.write_bytes(b"x")
    (tmp_path / "manifest.json").write_text(
        json.dumps({"files": ["important.txt", "figures/old.png"]})
    )
    write_report(tmp_path)
    assert precious.read_text() == "mine"
    assert figure.exists()  # not listed by an escs manifest: left alone
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["generator"] == "escs reproduce --out"


def test_svg_output_is_reproducible(report_stub, tmp_path):
    write_report(tmp_path / "a")
    write_report(tmp_path / "b")
    for name in ("figure-07-fit-synthetic.svg", "decision-map.svg"):
        assert (tmp_path / "a" / "figures" / name).read_bytes() == (
            tmp_path / "b" / "figures" / name
        ).read_bytes()


def test_title_needs_out(capsys):
    assert main(["reproduce", "--title", "x"], stdout=io.StringIO()) == 2
    assert "Invalid title 'x': only used with --out DIR." in capsys.readouterr().err


def test_interrupt_is_one_line(monkeypatch, capsys):
    import escs.cli.reproduce

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(escs.cli.reproduce, "reproduce", interrupted)
    assert main(["reproduce"], stdout=io.StringIO()) == 130
    assert capsys.readouterr().err.count("\n") == 1
