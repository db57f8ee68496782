"""The explorer in a real headless browser (Debian's chromium driven by Playwright).

What the page plots and tabulates is compared with simulate() for the same
parameters, number for number; the page is driven as a user drives it
(sliders, menus, typing, buttons, downloads).  The CSP stays on: the page is
polled with page.evaluate, which it allows, instead of wait_for_function.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
import time

import numpy as np
import pytest

pytest.importorskip("starlette")
sync_api = pytest.importorskip("playwright.sync_api")

from grf_mujoco import PARAMETERS, make_params, simulate  # noqa: E402
from grf_mujoco.explore import running  # noqa: E402
from grf_mujoco.metrics import REQUIRED_FRICTION_NOTE  # noqa: E402
from grf_mujoco.study.measured import CAVANAGH_LAFORTUNE_1980, stance_ensemble  # noqa: E402

# Debian's chromium (Playwright cannot download its own here): skipped without it, a
# failure under GRF_MUJOCO_REQUIRE_SYSTEM=1 (.ci/run installs it; tests/conftest.py)
pytestmark = pytest.mark.system("chromium")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

LATENCY_BUDGET_MS = 150.0  # the "a slider change shows the new curve in under 150 ms"


@pytest.fixture(scope="module")
def browser():
    with running() as server, sync_api.sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            yield server, chromium
        finally:
            chromium.close()


@pytest.fixture(scope="module")
def page(browser):
    """One tab for the tests that drive it in turn (each starts from a fresh load)."""
    server, chromium = browser
    context = chromium.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    tab = context.new_page()
    tab.problems = []
    tab.requests = []
    tab.on("pageerror", lambda exc: tab.problems.append(str(exc)))
    refused = (
        "Failed to load resource: the server responded with a status of 400"  # a bad value's answer
    )
    tab.on(
        "console",
        lambda msg: (
            msg.type == "error"
            and not msg.text.startswith(refused)
            and tab.problems.append(msg.text)
        ),
    )
    tab.on("request", lambda req: tab.requests.append(req.url))
    yield tab
    context.close()


def wait(page, js: str, timeout: float = 30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = page.evaluate(js)
        if value:
            return value
        time.sleep(0.01)
    raise AssertionError(
        f"timed out waiting for {js}; error line: {page.evaluate('explorer.error')}"
    )


def load(page, server, query: str = "") -> None:
    page.goto(server.url + query)
    wait(page, "window.explorer && window.explorer.ready")


def settle(page, runs_before: int) -> None:
    wait(page, f"explorer.runs > {runs_before} && !explorer.busy")


def slide(page, key: str, value: str) -> None:
    runs = page.evaluate("explorer.runs")
    page.eval_on_selector(
        f"#s-{key}", "(s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }", value
    )
    settle(page, runs)


def plotted(page, div: str = "grf", meta: str = "current") -> tuple[list, list]:
    return page.evaluate(f"""(() => {{ const d = document.getElementById('{div}').data
        .find((t) => t.meta === '{meta}');
        return d ? [Array.from(d.x), Array.from(d.y)] : null; }})()""")


def table(page) -> dict[str, tuple[float | None, str]]:
    cells = page.eval_on_selector_all(
        "#metrics td.current", "cs => cs.map(c => [c.dataset.key, c.dataset.value, c.textContent])"
    )
    return {key: (json.loads(value), text) for key, value, text in cells}


def assert_shows(page, result) -> None:
    """The plotted curve is the result's up to its stance's end, bit for bit; the table its
    metrics."""
    x, y = plotted(page)
    n = len(x)
    assert x == (result.t[:n] * 1000).tolist() and x[-1] >= result.metrics.stance_end_t_s * 1000
    assert y == result.grf_bw[:n].tolist()
    shown = table(page)
    metrics = json.loads(result.metrics_json())
    for key, (value, _text) in shown.items():
        assert value == metrics[key], key
    assert shown["impact_peak_bw"][1] == f"{metrics['impact_peak_bw']:.3f}"
    assert shown["stance_end_t_s"][1] == f"{metrics['stance_end_t_s'] * 1000:.1f}"


def test_page_loads_with_every_control_and_the_default_run(page, browser):
    server, _ = browser
    load(page, server)
    for name, info in PARAMETERS.items():
        row = page.locator(f".row[data-key='{name}']")
        assert row.count() == 1, name
        assert row.locator(".unit").text_content() == info.unit
        shown = re.search(r"plausible (\S+)\.\.(\S+) (\S+)$", row.locator(".range").text_content())
        assert (float(shown[1]), float(shown[2]), shown[3]) == (*info.plausible, info.unit), name
    for key in ("model", "preset", "sole", "speed", "body_mass", "dt", "t_max"):
        assert page.locator(f"[data-key='{key}']").count() == 1, key
    assert_shows(page, simulate(make_params(), ground="plugin"))
    assert page.locator("#grf-x").is_visible()
    assert "5-DOF mechanism: propulsive, then braking" in page.locator("#grf-x").text_content()
    # required friction is named with what it is: the hinge mechanism's, not a runner's
    label = page.locator("#metrics tr[data-key='required_friction'] td").first.text_content()
    assert label == f"required friction ({REQUIRED_FRICTION_NOTE})"
    assert all(url.startswith(server.url) for url in page.requests), set(page.requests)
    assert page.problems == []


def test_speed_and_sole_change_the_curve_and_metrics_exactly(page, browser):
    server, _ = browser
    load(page, server)
    slide(page, "speed", "16")
    runs = page.evaluate("explorer.runs")
    page.select_option("#v-sole", "hard")
    settle(page, runs)
    assert_shows(page, simulate(make_params(sole="hard", speed_kmh=16), ground="plugin"))
    assert "speed=16" in page.url and "sole=hard" in page.url
    runs = page.evaluate("explorer.runs")
    page.fill("#v-ka", "18.66")
    page.press("#v-ka", "Enter")
    settle(page, runs)
    assert_shows(page, simulate(make_params(sole="hard", speed_kmh=16, ka=18.66), ground="plugin"))


def test_bad_value_shows_its_error_and_the_page_keeps_working(page, browser):
    server, _ = browser
    load(page, server, "?sole=hard")
    before = plotted(page)
    errors = page.evaluate("explorer.errors")
    page.fill("#v-ka", "abc")
    page.press("#v-ka", "Enter")
    wait(page, f"explorer.errors > {errors} && !explorer.busy")
    assert page.locator("#error").is_visible()
    assert page.locator("#error").text_content() == "ka = 'abc' N*m/rad/kg: not a number"
    assert plotted(page) == before  # the last good run stays on screen
    page.fill("#v-ka", "75")
    page.press("#v-ka", "Enter")
    wait(page, f"explorer.errors > {errors + 1} && !explorer.busy")
    assert (
        page.locator("#error")
        .text_content()
        .startswith("ka = 75 N*m/rad/kg: outside the plausible range 0..60 N*m/rad/kg")
    )
    runs = page.evaluate("explorer.runs")
    page.fill("#v-ka", "15")
    page.press("#v-ka", "Enter")
    settle(page, runs)
    assert page.locator("#error").is_hidden()
    assert_shows(page, simulate(make_params(sole="hard", ka=15), ground="plugin"))
    assert page.problems == []


def test_downloads_are_the_run_files(page, browser, tmp_path):
    server, _ = browser
    load(page, server, "?speed=12&kk=13.86")
    result = simulate(make_params(speed_kmh=12, kk=13.86), ground="plugin")
    got = {}
    for name in ("grf.csv", "metrics.json", "params.json"):
        with page.expect_download() as info:
            page.click(f"#dl-{name.replace('.', '-')}")
        download = info.value
        assert download.suggested_filename == name
        download.save_as(tmp_path / name)
        got[name] = (tmp_path / name).read_text()
    assert got["grf.csv"] == result.csv_text()
    assert got["metrics.json"] == result.metrics_json()
    record = json.loads(got["params.json"])
    assert (
        record["params"] == result.params.user_values() and record["settings"]["ground"] == "plugin"
    )


def test_pin_references_link_animation_and_screenshot(page, browser, tmp_path):
    server, chromium = browser
    load(page, server, "?sole=soft&speed=10")
    page.click("#pin")
    slide(page, "kk", "13.86")
    page.check("#ref-fukuchi")
    page.check("#ref-cavanagh")
    current = simulate(make_params(speed_kmh=10, kk=13.86), ground="plugin")
    pinned = simulate(make_params(speed_kmh=10), ground="plugin")
    assert_shows(page, current)
    shown = plotted(page, meta="pinned")[1]
    assert shown == pinned.grf_bw[: len(shown)].tolist()
    ens = stance_ensemble()
    assert plotted(page, meta="fukuchi") == [ens.t_ms.tolist(), ens.mean_bw.tolist()]
    cl = CAVANAGH_LAFORTUNE_1980
    assert plotted(page, meta="cavanagh")[1] == [cl.impact_peak_bw.mean, cl.active_peak_bw.mean, 0]
    pinned_cells = page.eval_on_selector_all(
        "#metrics td.pinned", "cs => cs.map(c => c.dataset.value)"
    )
    assert json.loads(pinned_cells[0]) == pinned.metrics.impact_peak_bw
    # scrub the animation: the canvas shows the run's own state at that time
    frame = 40
    page.eval_on_selector(
        "#scrub", "(s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }", str(frame)
    )
    assert page.locator("#frame-t").text_content() == f"t = {frame:.1f} ms"
    x, z = current.mass_positions()[np.searchsorted(current.t, frame / 1000)][3]
    pixel = page.evaluate(f"""(() => {{ const c = document.getElementById('stage');
        const s = (c.height - 70) / 1.25;
        const px = c.width * 0.55 + {x} * s, pz = c.height - 40 - {z} * s;
        const at = c.getContext('2d').getImageData(Math.round(px), Math.round(pz), 1, 1);
        return Array.from(at.data); }})()""")
    assert pixel[:3] == [0xF2, 0xC1, 0x4E]  # m4's colour, where m4 is at that time
    shot = tmp_path / "explorer.png"
    page.screenshot(path=str(shot), full_page=True)
    assert shot.stat().st_size > 50_000
    # the link reproduces the view, in another tab that shares nothing with this one
    other = chromium.new_page()
    try:
        load(other, server, "?" + page.url.split("?", 1)[1])
        assert plotted(other) == plotted(page)
        assert plotted(other, meta="pinned") == plotted(page, meta="pinned")
        assert plotted(other, meta="fukuchi") is not None
        slide(other, "speed", "20")
        assert_shows(page, current)  # the first tab still shows its own run
    finally:
        other.close()


def click(page, selector: str) -> None:
    runs = page.evaluate("explorer.runs")
    page.click(selector)
    settle(page, runs)


def test_paper_values_four_dof_model_and_reset(page, browser):
    server, _ = browser
    load(page, server)
    click(page, "[data-chips='speed'] button[data-value='20']")
    click(page, "[data-chips='ka'] button[data-value='18.66']")
    assert_shows(page, simulate(make_params(speed_kmh=20, ka=18.66), ground="plugin"))
    runs = page.evaluate("explorer.runs")
    page.select_option("#v-model", "4dof")
    settle(page, runs)
    # the speed and ka act on the 5-DOF leg only: switching drops them (the CLI refuses a speed)
    assert_shows(page, simulate(make_params(), model="4dof", ground="plugin"))
    assert page.evaluate("explorer.state") == {"model": "4dof"} and "speed" not in page.url
    assert page.locator("#grf-x").is_hidden()
    assert page.locator("#v-speed").is_disabled() and page.locator("#v-theta0").is_disabled()
    assert page.locator("[data-chips='speed'] button").first.is_disabled()
    click(page, "#reset-all")
    assert_shows(page, simulate(make_params(), ground="plugin"))
    assert page.locator("#grf-x").is_visible() and "?" not in page.url


def test_a_slider_change_draws_the_new_curve_within_budget(page, browser):
    """The median of 10 slider moves, each until its curve is drawn; the best of 3 rounds, so that
    a burst of other work on a shared machine does not decide it."""
    server, _ = browser
    load(page, server)
    medians = []
    for _ in range(3):
        page.evaluate("explorer.latencies = []; explorer.timings = []")
        for speed in np.arange(9, 19, 1.0):
            slide(page, "speed", f"{speed:g}")
        latencies = page.evaluate("explorer.latencies")
        timings = page.evaluate("explorer.timings")
        assert len(latencies) == 10 and all(t["run"] > 0 for t in timings)
        medians.append(statistics.median(latencies))
        print(
            f"slider -> new curve: median {medians[-1]:.0f} ms, max {max(latencies):.0f} ms "
            f"(of which the simulation {statistics.median(t['run'] for t in timings):.0f} ms, the "
            f"drawing {statistics.median(t['draw'] for t in timings):.0f} ms)"
        )
        if medians[-1] < LATENCY_BUDGET_MS:
            break
    # the budget holds on a machine with a core to spare; one busier than its cores (the
    # load average over the core count) is slower in proportion, and the budget is stretched so
    busy = max(1.0, os.getloadavg()[0] / (os.cpu_count() or 1))
    print(
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores: budget "
        f"{LATENCY_BUDGET_MS * busy:.0f} ms"
    )
    assert min(medians) < LATENCY_BUDGET_MS * busy


def test_a_fast_drag_ends_on_the_last_value(page, browser):
    """30 slider events without waiting (a drag): at most one request in flight, the last one
    wins."""
    server, _ = browser
    load(page, server)
    runs = page.evaluate("explorer.runs")
    page.eval_on_selector(
        "#s-kk",
        """s => { for (let i = 0; i < 30; i++) {
        s.value = String(5 + 0.25 * i); s.dispatchEvent(new Event('input')); } }""",
    )
    wait(page, "!explorer.busy && explorer.state.kk === '12.25'")
    done = page.evaluate("explorer.runs") - runs
    assert 1 <= done < 30  # coalesced, not one request per event
    assert_shows(page, simulate(make_params(kk=12.25), ground="plugin"))
    assert "kk=12.25" in page.url
