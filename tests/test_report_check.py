"""tests/report_check.py: headless-browser check of a Snakemake report on a throwaway workflow.

Skipped (with the reason) when Chromium, chromedriver or selenium is missing;
``.ci/install_browser.sh`` installs the browser and the test extras install selenium.
"""

from __future__ import annotations

import base64
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import report_check  # noqa: E402 - importable only after the sys.path insert above

needs_browser = pytest.mark.skipif(
    not report_check.browser_available(),
    reason=(
        "headless browser check needs chromium + chromedriver (.ci/install_browser.sh) and selenium"
    ),
)
ROOT = Path(__file__).resolve().parents[1]
CAPTIONS_DIR = ROOT / "workflow" / "report"

SNAKEFILE = '''
import base64, struct, zlib

configfile: "config.yaml"


def png_base64(width, height, rgb):
    """A valid RGB PNG (base64), made without any imaging library."""
    raw = b"".join(b"\\x00" + bytes(rgb) * width for _ in range(height))
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    png = (b"\\x89PNG\\r\\n\\x1a\\n"
           + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
    return base64.b64encode(png).decode()


rule all:
    input:
        "out/good.png",
        "out/table.csv",


# shell jobs: a run: block costs ~2 s more per job
rule good_png:
    output:
        report("out/good.png", caption="report/good.rst", category="Figures", subcategory="PNG"),
    params:
        png=png_base64(8, 6, (200, 30, 30)),
    shell:
        "echo {params.png} | base64 -d > {output}"


rule table:
    output:
        report("out/table.csv", caption="report/table.rst", category="Tables"),
    params:
        alpha=config["check"]["alpha_level"],
    shell:
        "printf 'parameter,median\\nalpha,0.265\\nsigma,0.035\\n' > {output}"


rule bad_png:
    output:
        report("out/bad.png", caption="report/bad.rst", category="Figures", subcategory="PNG"),
    shell:
        "echo 'this is not a PNG' > {output}"
'''

CAPTIONS = {
    # the caption mechanism the pipeline's captions use: RST through Jinja2 with snakemake.*
    "good.rst": 'A red square. Bounds {{ snakemake.config["check"]["w_bounds_mps"] }} m/s '
    "(rule ``{{ snakemake.rule }}``); see also Tables_.\n",
    "table.rst": "A table; ADF level {{ snakemake.params.alpha }} "
    "(config {{ snakemake.config.check.alpha_level }}); see Figures_.\n",
    "bad.rst": "Not a PNG; see nosuch_.\n",
}


def _snakemake(cwd: Path, *args: str) -> None:
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]


@pytest.fixture(scope="module")
def reports(tmp_path_factory) -> dict[str, Path]:
    """Run the throwaway workflow once; build a good report (PNG + table) and a bad one."""
    wd = tmp_path_factory.mktemp("report_wf")
    (wd / "Snakefile").write_text(SNAKEFILE)
    (wd / "config.yaml").write_text("check:\n  w_bounds_mps: [3.0, 8.0]\n  alpha_level: 0.05\n")
    (wd / "report").mkdir()
    for name, text in CAPTIONS.items():
        (wd / "report" / name).write_text(text)
    _snakemake(wd, "--cores", "1", "all", "out/bad.png")
    _snakemake(wd, "--report", "good.html", "all")
    _snakemake(wd, "--report", "bad.html", "out/bad.png")
    return {"good": wd / "good.html", "bad": wd / "bad.html"}


@pytest.mark.slow
@needs_browser
def test_good_report_has_no_problems_and_captions_are_templated(reports):
    html = reports["good"].read_text()
    # Jinja2 saw snakemake.config / params / rule before docutils turned the RST into HTML
    assert "Bounds [3.0, 8.0] m/s (rule <tt class=" in html
    assert "ADF level 0.05 (config 0.05)" in html
    assert report_check.check_report(reports["good"]) == []


@pytest.mark.slow
@needs_browser
def test_bad_report_names_the_broken_image_and_the_missing_link_target(reports):
    problems = report_check.check_report(reports["bad"])
    assert any("broken image 'bad.png'" in p for p in problems), problems
    assert any('Unknown target name: "nosuch"' in p for p in problems), problems
    assert all("out/bad.png" in p for p in problems), problems
    assert len(problems) == 2, problems


PNG_1X1 = base64.b64encode(
    bytes.fromhex(
        "89504e470d0a1a0a0000000d4948445200000001000000010802000000907753de"
        "0000000c4944415408d763f8cfc000000301010018dd8db00000000049454e44ae426082"
    )
).decode()


@needs_browser
def test_plain_page_with_broken_image_bad_links_and_a_js_error(tmp_path):
    (tmp_path / "present.txt").write_text("here")
    page = tmp_path / "page.html"
    page.write_text(
        textwrap.dedent(f"""\
        <!doctype html><html><head><meta charset="utf-8"><title>t</title></head><body>
        <h1 id="top">page</h1>
        <img alt="fine" src="data:image/png;base64,{PNG_1X1}">
        <img alt="missing-file" src="nothere.png">
        <img alt="not-a-png" src="data:image/png;base64,{base64.b64encode(b"garbage").decode()}">
        <a href="#top">ok anchor</a> <a href="present.txt">ok file</a> <a href="https://example.org/">external</a>
        <a href="#nowhere">bad anchor</a> <a href="absent.csv">bad file</a>
        <a href="javascript:noSuchFunction('x')">bad js</a>
        <a href="data:text/csv;base64,">empty data</a>
        <script>undefinedVariable.prop = 1;</script>
        </body></html>
        """)
    )
    problems = report_check.check_report(page, snakemake_report=False)
    text = "\n".join(problems)
    assert "broken image 'missing-file'" in text
    assert "broken image 'not-a-png'" in text
    assert "'fine'" not in text
    assert "missing anchor '#nowhere'" in text
    assert "missing file" in text and "absent.csv" in text
    assert "present.txt" not in text and "#top" not in text and "example.org" not in text
    assert "undefined function noSuchFunction" in text
    assert "empty data: URI" in text
    assert "undefinedVariable" in text
    # nothing but these (the failed image loads show up once, as broken images)
    assert len(problems) == 7, problems


@needs_browser
def test_missing_file_and_non_report_page(tmp_path):
    assert report_check.check_report(tmp_path / "none.html") == [
        f"{tmp_path / 'none.html'}: no such file"
    ]
    page = tmp_path / "plain.html"
    page.write_text("<!doctype html><html><body><p>no report here</p></body></html>")
    problems = report_check.check_report(page, timeout_s=1)
    assert len(problems) == 1 and "Snakemake report app did not render" in problems[0]


# ------------------------------------------------------------------ the pipeline's captions
class _Names(dict):
    """Stands in for snakemake's Namedlist / Wildcards: item and attribute access, items()."""

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None


def _render_caption(path: Path, config: dict, table: str = "table1") -> tuple[str, str, str]:
    """Render a caption as snakemake --report does (Jinja2, then docutils); StrictUndefined."""
    import io

    import jinja2
    from docutils.core import publish_parts

    env = jinja2.Environment(trim_blocks=True, lstrip_blocks=True, undefined=jinja2.StrictUndefined)
    sm = _Names(
        config=config,
        wildcards=_Names(table=table),
        rule="some_rule",
        input=[],
        output=[],
        params=_Names(dt_s=0.1, newell={"w_bounds_mps": [3.0, 8.0]}, empty="", name=" padded "),
    )
    rst = env.from_string(path.read_text()).render(snakemake=sm)
    import warnings as _warnings

    messages = io.StringIO()
    with _warnings.catch_warnings():  # docutils deprecates writer_name, which snakemake uses
        _warnings.simplefilter("ignore", PendingDeprecationWarning)
        body = publish_parts(
            rst, writer_name="html", settings_overrides={"warning_stream": messages}
        )["body"]
    return rst, body, messages.getvalue()


EXPECTED_CAPTIONS = {
    "prediction",
    "prediction_table",
    "table1",
    "table2",
    "paper_table",
    "table3",
    "scorecard",
    "newell_landscape",
    "sensitivity",
    "ou_by_interval",
    "tau_variogram",
    "tau_steps",
    "tau_which_process",
    *(f"fig{n:02d}" for n in range(3, 15)),
}


@pytest.mark.parametrize("config_file", ["config.yaml", "smoke.yaml"])
def test_every_caption_renders_without_template_or_rst_errors(config_file):
    import yaml

    config = yaml.safe_load((ROOT / "config" / config_file).read_text())
    found = {p.stem for p in CAPTIONS_DIR.glob("*.rst")}
    assert found == EXPECTED_CAPTIONS
    for path in sorted(CAPTIONS_DIR.glob("*.rst")):
        for table in ("table1", "table2"):
            rst, body, warnings = _render_caption(path, config, table)
            assert warnings == "" and "system-message" not in body, (path.name, warnings)
            assert "{{" not in body and "{%" not in body, path.name
            # every caption says what it shows, where it comes from, its data and its settings
            for label in ("Shows:", "Data:"):
                assert label in rst, (path.name, label)
            assert (
                ("paper:" in rst.split("\n")[0])
                or ("no paper figure" in rst.split("\n")[0])
                or path.stem == "scorecard"
            ), path.name
            assert (
                "Parameters of this job" in rst
                and "``empty``: ``(empty)``" in rst
                and "``name``: ``padded``" in rst
            )


def test_captions_show_the_config_values():
    import yaml

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    rst, _, _ = _render_caption(CAPTIONS_DIR / "table1.rst", config)
    assert f"w in ``{config['newell']['w_bounds_mps']}`` m/s" in rst
    table1_first = config["tables"]["table1"][0]
    assert f"``{table1_first}`` ({config['datasets'][table1_first]['format']} files" in rst
    rst, _, _ = _render_caption(CAPTIONS_DIR / "fig09.rst", config)
    assert f"Leader at {config['sqrt_n']['leader_speed_mps'] * 3.6:.0f} km/h" in rst
    rst, _, _ = _render_caption(CAPTIONS_DIR / "sensitivity.rst", config, table="table2")
    assert rst.startswith("**Sensitivity of Table 2 to the wave speed w**")
    # the rule paper_table serves both tables: its caption is table1.rst or table2.rst by wildcard
    for table in ("table1", "table2"):
        combined, _, _ = _render_caption(CAPTIONS_DIR / "paper_table.rst", config, table)
        single, _, _ = _render_caption(CAPTIONS_DIR / f"{table}.rst", config, table)
        assert combined == single
