"""The HTML report (``feasplan plan … --report``) in a real browser: headless Chromium opens
the index and the problem pages without a console error, the arm is drawn and moves with
the slider's frame (pixels of screenshots), the index sorts on a click; and the pages parsed
back: the skeleton is ``robot.skeleton_points(q)`` at the frame's ``q``, which follows the
JSON's trajectory; one shared ``plotly.min.js``; bounded page sizes."""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from paths import ROOT

from feasplan import make_robot
from feasplan.batch.jobs import Outputs, problem_digest
from feasplan.batch.outdir import file_stem
from feasplan.batch.run import run_batch
from feasplan.io.loader import load_problems
from feasplan.report.html import ARM_ID, DATA_ID, INDEX_NAME, PLOTLY_JS, index_page, plotly_js, problem_page
from feasplan.report.summary import Summary
from feasplan.robots.models import UR5_JOINT_NAMES
from feasplan.status import Status

PROBLEMS = [ROOT / "problems" / f for f in ("exit-2r-line.yaml", "ur5-elbow.yaml", "infeasible.yaml")]
CHROMIUM = shutil.which("chromium")
needs_browser = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not on PATH (.ci/run installs it)")

MAX_PAGE_BYTES = 250_000
"""A problem page (6 joints, 400 samples, 60 frames) stays below this; measured: 2R ~64 kB,
UR5 ~138 kB, with a self-motion phase ~170 kB."""

BENIGN = (
    # Chromium's own notices about how plotly.js and SwiftShader use the canvas: not page errors.
    re.compile(r"Canvas2D: Multiple readback operations using getImageData"),
    re.compile(r"GL Driver Message .*GPU stall due to ReadPixels"),
)


# --- the browser -------------------------------------------------------------------------

def console_errors(stderr: str) -> list[str]:
    """What the page printed to the console, and uncaught errors (Chromium logs both as
    ``CONSOLE`` lines with ``--enable-logging=stderr``; it does not say their level, so
    every one counts but the browser's own notices in :data:`BENIGN`)."""
    lines = [line for line in stderr.splitlines() if ":CONSOLE" in line or "Uncaught" in line]
    return [line for line in lines if not any(b.search(line) for b in BENIGN)]


def browse(url: str, screenshot: Path | None = None, size: tuple[int, int] = (1000, 1400),
           budget_ms: int = 5000) -> tuple[str, list[str]]:
    """Open ``url`` in headless Chromium: the DOM after ``budget_ms`` of virtual time (or
    the screenshot written to ``screenshot``) and the console errors."""
    with tempfile.TemporaryDirectory() as profile:
        cmd = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
               "--enable-logging=stderr", "--v=0", "--hide-scrollbars", "--force-device-scale-factor=1",
               f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
               f"--virtual-time-budget={budget_ms}",
               f"--screenshot={screenshot}" if screenshot else "--dump-dom", url]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    if screenshot:
        assert screenshot.is_file(), proc.stderr[-2000:]
    return proc.stdout, console_errors(proc.stderr)


def in_parallel(calls: list[tuple]) -> list[tuple[str, list[str]]]:
    with ThreadPoolExecutor(max_workers=4) as pool:
        return list(pool.map(lambda c: browse(*c[:1], **c[1]), calls))


PROBE = """<script>
(function () {
  function probe() {
    if (%(wait)s && !document.body.dataset.ready) return setTimeout(probe, 50);
    const out = {};
    %(body)s
    const pre = document.createElement("pre"); pre.id = "probe"; pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }
  probe();
})();
</script>"""


def with_probe(page: Path, body: str, wait: bool = True) -> Path:
    """A copy of ``page`` beside it with a script that, once the page is drawn, writes
    ``out`` (filled by ``body``) as JSON into ``<pre id="probe">``."""
    probe = page.with_name("probe-" + page.name)
    text = page.read_text(encoding="utf-8")
    probe.write_text(text.replace("</body>", PROBE % {"wait": "true" if wait else "false", "body": body}
                                  + "</body>"), encoding="utf-8")
    return probe


def probed(dom: str) -> dict:
    found = re.search(r'<pre id="probe">(.*?)</pre>', dom, re.S)
    assert found, dom[-2000:]
    return json.loads(html.unescape(found.group(1)))


def load_png(path: Path) -> np.ndarray:
    from PIL import Image  # pillow comes with matplotlib, a core dependency

    return np.asarray(Image.open(path).convert("L"), dtype=float)


# --- the report --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report")
    result = run_batch([str(p) for p in PROBLEMS], out_dir=str(out), workers=0, report=True)
    assert result.exit_code == 0
    return out


def page_document(page: Path) -> dict:
    """The figures embedded in a page, ``{"$array": name}`` references resolved."""
    text = page.read_text(encoding="utf-8")
    found = re.search(rf'<script type="application/json" id="{DATA_ID}">(.*?)</script>', text, re.S)
    assert found
    doc = json.loads(found.group(1))

    def resolve(v):
        if isinstance(v, list):
            return [resolve(x) for x in v]
        if isinstance(v, dict):
            if list(v) == ["$array"]:
                return doc["arrays"][v["$array"]]
            return {k: resolve(x) for k, x in v.items()}
        return v

    return {**doc, "figures": resolve(doc["figures"])}


def test_the_batch_writes_a_page_per_problem_an_index_and_one_bundle(report):
    names = [item.name for item in load_problems([str(p) for p in PROBLEMS])]
    for name in names:
        assert (report / f"{name}.html").is_file(), name
    assert (report / INDEX_NAME).is_file()
    assert (report / PLOTLY_JS).read_bytes() == plotly_js()
    assert sorted(p.name for p in report.glob("*.js")) == [PLOTLY_JS]


def test_pages_reference_the_one_bundle_and_stay_small(report):
    sizes = {}
    for page in report.glob("*.html"):
        text = page.read_text(encoding="utf-8")
        sizes[page.name] = len(text.encode())
        assert "plotly.js v" not in text and "Copyright 2012" not in text, page.name  # no inline bundle
        scripts = re.findall(r"<script src=\"([^\"]+)\"", text)
        assert scripts == ([PLOTLY_JS] if f'id="{DATA_ID}"' in text else []), page.name
        assert 'name="viewport" content="width=device-width, initial-scale=1"' in text
    assert max(sizes.values()) < MAX_PAGE_BYTES, sizes
    assert sizes["ur5-elbow-exit.html"] > 50_000  # the figures are there


@pytest.mark.parametrize("name, robot", [("ur5-elbow-exit", "ur5"), ("ur5-elbow-approach", "ur5"),
                                         ("exit-2r-line-up", "planar2r")])
def test_the_skeleton_is_the_robots_at_each_frame(report, name, robot):
    """Independent of the page's maker: the frame's skeleton is ``skeleton_points`` of the
    frame's ``q`` on a freshly built robot, that ``q`` lies on the JSON's trajectory (cubic
    Hermite between its nodes), the first frame is what is drawn first, and the tip path
    ends where the JSON's last ``q`` puts the tip."""
    from scipy.interpolate import CubicHermiteSpline

    doc = page_document(report / f"{name}.html")
    result = json.loads((report / f"{name}.json").read_text())
    assert result["problem"]["robot"]["model"] == robot
    arm = make_robot(robot)
    frames, fig = doc["frames"], doc["figures"][ARM_ID]
    assert len(fig["frames"]) == len(frames["t"]) == len(frames["q"]) >= 30
    traj = result["trajectory"]
    spline = CubicHermiteSpline(traj["t"], np.array(traj["q"]), np.array(traj["qd"]))
    np.testing.assert_allclose(spline(frames["t"]), frames["q"], atol=2e-4)
    spatial = arm.tip is not None
    for k in (0, len(frames["t"]) // 2, len(frames["t"]) - 1):
        drawn = fig["frames"][k]["data"][0]
        points = np.column_stack([drawn["x"], drawn["y"], drawn["z"] if spatial else np.zeros(len(drawn["x"]))])
        np.testing.assert_allclose(points, arm.skeleton_points(frames["q"][k]), atol=2e-4)
    first = fig["data"][0]
    assert first["x"] == fig["frames"][0]["data"][0]["x"]
    tip = fig["data"][1]
    end = np.array([tip["x"][-1], tip["y"][-1]] + ([tip["z"][-1]] if spatial else []))
    expected = arm.tip_pose(traj["q"][-1])[0] if spatial else arm.fk(traj["q"][-1])[:2]
    np.testing.assert_allclose(end, expected, atol=2e-4)


def test_the_plots_follow_the_png(report):
    """q, q̇, q̈ per joint with the limits as dashed lines, jerk only when limited, σ_n/κ and
    the task error on log axes, the joint distance for approaches, orientation for spatial arms."""
    ur5 = page_document(report / "ur5-elbow-approach.html")["figures"]
    assert set(ur5) == {ARM_ID, "q", "qd", "qdd", "sigma", "error", "orientation"}
    assert [t["name"] for t in ur5["qd"]["data"]] == list(UR5_JOINT_NAMES)
    dashed = [s for s in ur5["qd"]["layout"]["shapes"] if s.get("line", {}).get("dash") == "dash"]
    assert sorted({abs(s["y0"]) for s in dashed}) == [3.14] and len(dashed) == 12
    assert ur5["sigma"]["layout"]["yaxis"]["type"] == "log" and ur5["error"]["layout"]["yaxis"]["type"] == "log"
    assert any("q_singular" in t["name"] for t in ur5["error"]["data"])
    jerk = page_document(report / "exit-2r-jerk-limited.html")["figures"]
    assert "jerk" in jerk and "orientation" not in jerk
    assert "jerk" not in page_document(report / "exit-2r-line-up.html")["figures"]
    assert len(ur5["qd"]["data"][0]["x"]) == len(ur5["qd"]["data"][0]["y"]) == 400


def test_sigma_on_the_log_axis_is_its_magnitude(report):
    """σ_n is signed (negative on branch −1); its log plot must show |σ_n| leaving 0 on either
    branch, not drop the negative half."""
    for name in ("exit-2r-line-up", "exit-2r-line-down"):
        doc = page_document(report / f"{name}.html")
        trace = doc["figures"]["sigma"]["data"][0]
        assert trace["name"] == "|σ_n|"
        values = trace["y"]
        assert len(values) == len(doc["arrays"]["sim_t"]) > 50
        assert all(v is not None and v > 0 for v in values[1:]), name
        assert values[-1] > 1e3 * values[1] and values[-1] > 0.1  # it leaves the singularity


def test_header_only_pages_and_the_index_in_python():
    """No figures: the header and the whole message; the index: counts, links only where a
    page exists, sort keys that blank out NaN."""
    bad = Summary.failure("bad<one>", "x.yaml", Status.INFEASIBLE, "a long message " * 20 + "& the end", "ok",
                          "exit")
    page = problem_page(bad, None, "bad_one_.json").decode()
    assert "plotly" not in page and "bad&lt;one&gt;" in page and "&amp; the end" in page
    assert 'href="bad_one_.json"' in page and f'href="{INDEX_NAME}"' in page
    good = Summary("fine", "y.yaml", "exit", Status.OK, "ok", "planned", 1.25, 1, 1e-15, 1e-16, 0.99, True, 0.1)
    index = index_page([bad, good], {"fine": "fine.html"}).decode()
    assert '<a href="fine.html">fine</a>' in index and "<a href=\"bad" not in index
    assert "2 problems:" in index and "not as expected: bad&lt;one&gt;" in index
    assert 'data-sort="1.25"' in index and 'data-sort=""' in index


def test_report_is_an_output_option():
    """The report flag is part of the digest (``--resume`` with and without it differ);
    no problem takes the index's file name."""
    item = next(i for i in load_problems([str(PROBLEMS[0])]) if i.ok)
    assert problem_digest(item.origin, "ok", Outputs()) != problem_digest(item.origin, "ok", Outputs(report=True))
    used: set[str] = set()
    assert file_stem("report", used) == "report~2" and file_stem("Report", used) == "Report~3"


# --- in the browser ----------------------------------------------------------------------

@needs_browser
def test_the_error_detection_sees_a_deliberate_error(tmp_path):
    """The detector used below: a page with a JS error and a console.error is caught, a
    plain page is clean."""
    broken = tmp_path / "broken.html"
    broken.write_text("<!DOCTYPE html><html><body><p>hi</p><script>console.error('deliberate');"
                      "no_such_function();</script></body></html>")
    plain = tmp_path / "plain.html"
    plain.write_text("<!DOCTYPE html><html><body><p>hi</p></body></html>")
    (_, bad), (_, good) = in_parallel([(broken.as_uri(), {}), (plain.as_uri(), {})])
    assert any("Uncaught ReferenceError: no_such_function" in e for e in bad), bad
    assert any("deliberate" in e for e in bad), bad
    assert good == []


@needs_browser
def test_index_opens_and_sorts_by_clicking_a_header(report):
    """``report.html#sort=-max_task_error`` sorts on load (descending, blanks last); a click
    on "T [s]" sorts ascending, a second click descending; no console error."""
    names = [item.name for item in load_problems([str(p) for p in PROBLEMS])]
    body = """
    const rows = () => Array.from(document.querySelectorAll("#problems tbody tr")).map((r) =>
        [r.cells[0].textContent, r.cells[4].dataset.sort, r.cells[5].dataset.sort, !!r.cells[0].querySelector("a")]);
    out.hashSorted = rows();
    const th = document.querySelector('th[data-key="duration"]');
    th.click(); out.once = rows(); th.click(); out.twice = rows();
    out.counts = document.querySelector("main p").textContent;"""
    probe = with_probe(report / INDEX_NAME, body, wait=False)
    dom, errors = browse(probe.as_uri() + "#sort=-max_task_error")
    assert errors == []
    got = probed(dom)

    def numbers(rows, col):
        return [float(r[col]) for r in rows if r[col] != ""]

    def blanks_last(rows, col):
        flags = [r[col] == "" for r in rows]
        return flags == sorted(flags)

    assert sorted(r[0] for r in got["hashSorted"]) == sorted(names)
    errors_desc = numbers(got["hashSorted"], 2)
    assert errors_desc == sorted(errors_desc, reverse=True) and blanks_last(got["hashSorted"], 2)
    once, twice = numbers(got["once"], 1), numbers(got["twice"], 1)
    assert once == sorted(once) and twice == sorted(twice, reverse=True)
    assert len(once) == len(names) - 1  # all but the infeasible exit (a track has its T)
    assert blanks_last(got["once"], 1) and blanks_last(got["twice"], 1)
    assert all(r[3] for r in got["once"])  # every problem has its page, infeasible ones too
    counts = got["counts"]
    assert counts.startswith(f"{len(names)} problems:") and f"{len(names) - 2} ok" in counts
    assert "2 infeasible" in counts


ARM_REGION = """
    const arm = document.getElementById("arm");
    const area = arm.querySelector(".gl-container > div") || arm.querySelector(".nsewdrag");
    const r = area.getBoundingClientRect();
    out.region = [r.left + scrollX, r.top + scrollY, r.width, r.height];
    out.frame = arm.dataset.frame;
    out.frames = JSON.parse(document.getElementById("feasplan-data").textContent).frames.t.length;
    out.cursor = document.getElementById("qd").layout.shapes.find((s) => s.name === "cursor").x0;
    out.label = document.getElementById("frame-q").textContent;
    out.overflow = [document.documentElement.scrollWidth, innerWidth];
    out.plots = Array.from(document.querySelectorAll(".plot")).map((d) => d.getBoundingClientRect().left);"""


@needs_browser
@pytest.mark.parametrize("name, view", [("ur5-elbow-exit", "3-D"), ("exit-2r-line-up", "2-D")])
def test_problem_page_shows_the_arm_moving(report, tmp_path, name, view):
    """No console error; the hash picks the frame (``#frame=-1``: the last; ``#t=``: the
    nearest) and moves the plots' cursor; the arm's plotting area of the screenshot is not
    blank, and differs between the first and the last frame; the page fits a narrow window
    (the last two on the planar page)."""
    page = report / f"{name}.html"
    probe = with_probe(page, ARM_REGION)
    shots = [tmp_path / "first.png", tmp_path / "last.png"]
    loads = [(probe.as_uri() + "#frame=-1", {}), (page.as_uri() + "#frame=0", {"screenshot": shots[0]}),
             (page.as_uri() + "#frame=-1", {"screenshot": shots[1]})]
    narrow_too = view == "2-D"  # the layout and the #t= link once, on the cheaper page
    if narrow_too:
        loads.append((probe.as_uri() + "#t=0.3", {"size": (500, 1400)}))
    runs = in_parallel(loads)
    for _, errors in runs:
        assert errors == [], errors
    last = probed(runs[0][0])
    frames = last["frames"]
    assert last["frame"] == str(frames - 1)
    times = page_document(page)["frames"]["t"]
    assert last["cursor"] == pytest.approx(times[-1])
    if narrow_too:
        narrow = probed(runs[3][0])
        k = int(np.argmin(np.abs(np.array(times) - 0.3)))
        assert narrow["frame"] == str(k) and narrow["cursor"] == pytest.approx(times[k])
        assert narrow["label"].startswith("t = ") and "q = [" in narrow["label"]
        assert narrow["overflow"][0] <= narrow["overflow"][1] and len(set(round(x) for x in narrow["plots"])) == 1, \
            narrow
    x, y, w, h = (int(round(v)) for v in last["region"])
    assert w > 300 and h > 250, last["region"]
    first_px, last_px = (load_png(s)[y:y + h, x:x + w] for s in shots)
    assert first_px.shape == (h, w)
    for px in (first_px, last_px):
        assert px.std() > 8, px.std()  # drawn, not a blank area
        assert (px < 128).mean() > 0.002  # dark pixels: the arm's links
    moved = np.abs(first_px - last_px) > 40
    assert moved.sum() > 300, moved.sum()


@needs_browser
def test_infeasible_page_shows_the_header_and_the_message(report):
    dom, errors = browse((report / "infeasible-outward.html").as_uri())
    assert errors == []
    assert "infeasible" in dom and "No figures" in dom and "report.html" in dom
    message = json.loads((report / "infeasible-outward.json").read_text())["message"]
    assert html.escape(message, quote=False) in dom


@needs_browser
def test_command_line_report_and_resume(tmp_path):
    """The real command: ``--report`` writes the pages, the index and the bundle; a
    ``--resume`` with it plans nothing again and still links every page."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "feasplan", "plan", str(PROBLEMS[2]), str(PROBLEMS[1]), "--report", "--out",
           str(out), "--quiet", "--workers", "1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    pages = sorted(p.name for p in out.glob("*.html"))
    assert pages == sorted(["infeasible-outward.html", "infeasible-track-outward.html", "ur5-elbow-exit.html",
                            "ur5-elbow-approach.html", INDEX_NAME])
    assert (out / PLOTLY_JS).stat().st_size > 1_000_000
    again = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert again.returncode == 0, again.stderr
    index = (out / INDEX_NAME).read_text(encoding="utf-8")
    assert all(f'href="{p}"' in index for p in pages if p != INDEX_NAME)
    dom, errors = browse((out / "ur5-elbow-approach.html").as_uri())
    assert errors == [] and 'data-ready="yes"' in dom
    helptext = subprocess.run([sys.executable, "-m", "feasplan", "plan", "--help"], capture_output=True, text=True,
                              cwd=ROOT).stdout
    assert "--report" in helptext and "works offline" in helptext

