"""`protocell report` opened in headless Chromium: no console error, no broken image, and every
number the page shows (each carries its key and exact value) equals `protocell stats --json`."""

import json
import os
import shutil
import subprocess

import pytest

from conftest import BIN
from test_stats import FAILING_SCENARIO, TINY_SWEEP, run, rust_stats

CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
if not (CHROMIUM and DRIVER) and os.environ.get("PROTOCELL_REQUIRE_BROWSER") != "1":
    pytest.skip("needs chromium and chromedriver (Debian: apt install chromium chromium-driver)", allow_module_level=True)

from selenium import webdriver  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 f"--user-data-dir={tmp_path_factory.mktemp('chromium')}"]:
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options, service=Service(DRIVER))
    yield driver
    driver.quit()


def report(directory, *args):
    p = subprocess.run([str(BIN), "report", str(directory), *args], check=True, capture_output=True, text=True)
    return p.stdout.strip()


def at(tree, key: str):
    for part in key.split("."):
        tree = tree[int(part)] if isinstance(tree, list) else tree[part]
    return tree


def opened(browser, page: str):
    """Loads the page; fails on a console error or a broken image; returns its numbers."""
    browser.get_log("browser")  # drop what an earlier page left
    browser.get(f"file://{page}")
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert not errors, errors
    broken = browser.execute_script(
        "return Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).map(i => i.alt)")
    assert not broken, f"broken images: {broken}"
    shown = []
    for e in browser.find_elements(By.CSS_SELECTOR, "[data-key]"):
        point = browser.execute_script("const r = arguments[0].closest('[data-point]'); return r && r.dataset.point", e)
        shown.append((point, e.get_attribute("data-key"), e.get_attribute("data-value"), e.text))
    return shown


def same(value: str, text: str, expected):
    """The exact value equals the JSON's, and the shown text rounds it (or is "–" for none)."""
    if expected is None:
        return value == "null" and text == "–"
    return float(value) == expected and float(text) == pytest.approx(expected, rel=5e-4, abs=1e-12)


def test_a_run_report_shows_the_numbers_of_stats(tmp_path, browser):
    out = run(tmp_path, FAILING_SCENARIO)
    page = report(out)
    assert page == str(out / "report.html")
    html = (out / "report.html").read_text()
    for fetch in ['src="http', 'href="http', "url(http", "@import"]:  # an SVG's xmlns is fetched by nobody
        assert fetch not in html, f"the page needs no network: {fetch}"
    stats = rust_stats(out)
    shown = opened(browser, page)
    assert len(shown) > 40
    for _, key, value, text in shown:
        assert same(value, text, at(stats, key)), (key, value, text, at(stats, key))
    body = browser.find_element(By.TAG_NAME, "body").text
    for section in ["Scenario and provenance", "Reliability by generation", "Size control", "Lineage tree", "Failures"]:
        assert section in body
    assert len(browser.find_elements(By.TAG_NAME, "svg")) >= 5
    assert browser.execute_script("return document.images.length") == 1, "the founder's movie"
    failed = sum(at(stats, f"measures.fates.{f}.estimate") * at(stats, f"measures.fates.{f}.n") for f in ["ruptured", "stalled", "extinct"])
    rows = browser.find_elements(By.CSS_SELECTOR, "#failures + p + table tr")
    assert failed >= 1 and len(rows) - 1 >= round(failed), "every failed cycle of generation >= 1 is listed"


def test_a_sweep_report_shows_every_points_reliability(tmp_path, browser):
    (tmp_path / "tiny.toml").write_text(TINY_SWEEP)
    out = tmp_path / "out"
    subprocess.run([str(BIN), "sweep", str(tmp_path / "tiny.toml"), "--out", str(out)], check=True, capture_output=True)
    page = report(out, "--out", str(tmp_path / "sweep.html"))
    def point(values: dict) -> tuple:
        return tuple(sorted((k, float(v)) for k, v in values.items()))

    per_point = {point(r["point"]): r for r in rust_stats(out)}
    shown = [(point(json.loads(p)), *rest) for p, *rest in opened(browser, page)]
    assert {p for p, *_ in shown} == set(per_point) and len(per_point) == 2
    for at_point, key, value, text in shown:
        assert same(value, text, at(per_point[at_point], key)), (at_point, key, value, text)
    assert browser.find_elements(By.CSS_SELECTOR, "#map + figure svg"), "the reliability map"
