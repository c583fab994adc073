"""``polywear fleet report`` in a real headless Chromium (Debian's, driven by Playwright), D36.

The store is filled with wheels whose distance to the limit is known independently: run-outs on
an exact exponential in odometer (the ranking then follows from the analytic crossing
d = ln(limit / r0) / b, computed here, not by the report), one wheel re-profiled, one at the
limit, one without growth. The page must load without console errors or failed requests,
every image must render (naturalWidth > 0), and the table's order must be that ranking; every
vehicle page likewise.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.cli.main import main
from polywear_ros.io.store import EstimateRecord, EventRecord, open_store

CHROMIUM = "/usr/bin/chromium"
LIMIT_M = 0.2e-3
# (vehicle, wheel, r0 at 100,000 km in m, growth rate b in 1/km)
WHEELS = [
    ("A1", "1L", 0.05e-3, 3.0e-5),
    ("A1", "2R", 0.08e-3, 2.0e-5),
    ("B2", "1L", 0.03e-3, 0.0),
    ("B2", "2L", 0.12e-3, 4.0e-5),
    ("C3", "3R", 0.21e-3, 1.0e-5),  # above the limit: 0 km
]
REPROFILED = ("A1", "2R", 112_000.0)


def _fill(url: str) -> dict[tuple[str, str], float]:
    """Write the wheels; their true km left after the last estimate (inf: no growth)."""
    rng = np.random.default_rng(5)
    odo = np.arange(100_000.0, 120_001.0, 1_000.0)
    truth: dict[tuple[str, str], float] = {}
    with open_store(url) as store:
        for vehicle, wheel, r0, b in WHEELS:
            start = REPROFILED[2] if (vehicle, wheel) == REPROFILED[:2] else odo[0]
            records = []
            for k, x in enumerate(odo):
                since = x - start if x >= start else x - odo[0]
                r = r0 * math.exp(b * since) * (1.0 + 0.002 * rng.standard_normal())
                if (vehicle, wheel) == REPROFILED[:2] and x < start:
                    r = 0.19e-3 * (1.0 + 0.002 * rng.standard_normal())
                records.append(
                    EstimateRecord(
                        vehicle_id=vehicle,
                        wheel_id=wheel,
                        source=f"bag:run{k:02d}",
                        window_ns=int(1.7e18) + k * 86_400 * 10**9,
                        time_s=1.7e9 + k * 86_400,
                        odometer_km=float(x),
                        runout_m=r,
                        dominant_order=19,
                        dominant_order_level_db=20 * math.log10(r / 2 / 1e-6),
                        order_levels_db=(1.0,) * 20,
                        level="ERROR" if r >= LIMIT_M else "OK",
                    )
                )
            store.write_estimates(records)
            since = odo[-1] - (start if start > odo[0] else odo[0])
            r_last = r0 * math.exp(b * since)
            if r_last >= LIMIT_M:
                truth[vehicle, wheel] = 0.0
            elif b == 0.0:
                truth[vehicle, wheel] = math.inf
            else:
                truth[vehicle, wheel] = math.log(LIMIT_M / r0) / b - since
        store.add_event(
            EventRecord(REPROFILED[0], REPROFILED[1], "reprofile", REPROFILED[2], 1.7e9 + 5)
        )
    return truth


def _browser():
    if not Path(CHROMIUM).exists() or shutil.which("chromium") is None:
        reason = "Debian's chromium not installed (make test installs it)"
        if os.environ.get("POLYWEAR_REQUIRE_PG") == "1":
            pytest.fail(reason)
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    return sync_playwright()


def _check_page(page, url: str) -> list[tuple[str, str, float]]:
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("requestfailed", lambda r: errors.append(f"failed {r.url}"))
    page.goto(url)
    page.wait_for_load_state("load")
    images = page.eval_on_selector_all(
        "img", "els => els.map(e => [e.getAttribute('src'), e.complete, e.naturalWidth])"
    )
    assert all(done and width > 0 for _, done, width in images), images
    assert not errors, errors
    rows = page.eval_on_selector_all(
        "#ranking tr[data-vehicle]",
        "els => els.map(e => [e.dataset.vehicle, e.dataset.wheel, e.dataset.distanceKm])",
    )
    return [(v, w, float(d)) for v, w, d in rows], len(images)


def test_fleet_report_in_chromium(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'fleet.sqlite'}"
    truth = _fill(url)
    out = tmp_path / "report"
    assert main(["fleet", "report", "--store", url, "--out", str(out)]) == 0
    expected = sorted(truth, key=lambda k: (truth[k], k))
    with _browser() as pw:
        # a fresh profile folder (Playwright passes it as --user-data-dir)
        browser = pw.chromium.launch_persistent_context(
            str(tmp_path / "chromium-profile"),
            executable_path=CHROMIUM,
            headless=True,
            args=[
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
            ],
        )
        try:
            page = browser.new_page()
            rows, n_images = _check_page(page, (out / "index.html").as_uri())
            assert [(v, w) for v, w, _ in rows] == expected
            for v, w, d in rows:
                t = truth[v, w]
                assert (
                    (d == t == 0.0) or (math.isinf(d) and math.isinf(t)) or (abs(d - t) < 0.05 * t)
                ), (v, w, d, t)
            for vehicle in sorted({v for v, _ in truth}):
                page = browser.new_page()
                vrows, n_images = _check_page(page, (out / f"vehicle_{vehicle}.html").as_uri())
                assert n_images == sum(1 for v, _ in truth if v == vehicle)
                assert [(v, w) for v, w, _ in vrows] == [k for k in expected if k[0] == vehicle]
        finally:
            browser.close()
