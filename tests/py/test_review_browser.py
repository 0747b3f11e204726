"""The review page in a real browser: Debian's Chromium, headless, driven by Playwright (its
own browser download is never used), WebGL through SwiftShader (no GPU). The network is cut:
every request that is not the local server or a file is aborted and counted."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from gco import review
from gco.planfile import approval_state, load_plan, plan_sha256, save_plan
from gco.reviewpage import COLOURS
from gco.worksite import load_worksite

from plans import approved_plan

pytestmark = pytest.mark.browser

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless=new", "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--no-sandbox"]
READY_MS = 60_000  # generous: CI machines are shared; bench/review.py measures the real figure


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    if not Path(CHROMIUM).is_file():
        pytest.fail(f"{CHROMIUM} is missing: `make system-deps` installs Debian's chromium")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    path, scene = approved_plan(tmp_path_factory.mktemp("browser"))
    return path, load_worksite(scene)


@pytest.fixture
def plan(made, tmp_path):
    """A copy of the plan, not yet decided on."""
    path, ws = made
    out = tmp_path / "plan.json"
    shutil.copy(path, out)
    rec = load_plan(out)
    rec.approval = None
    save_plan(out, rec)
    return out, ws


@pytest.fixture
def served(plan):
    path, ws = plan
    server = review.ReviewServer(path, ws, port=0).start()
    yield server, path, ws
    server.close()


def open_page(browser, url):
    """A page at `url` with everything but the local server and files aborted; returns the
    page and the list of what was blocked."""
    page = browser.new_page(viewport={"width": 1100, "height": 750})
    blocked, errors = [], []
    page.on("pageerror", lambda e: errors.append(str(e)))

    def route(r):
        u = r.request.url
        if u.startswith(("file:", "http://127.0.0.1", "data:", "blob:")):
            r.continue_()
        else:
            blocked.append(u)
            r.abort()

    page.route("**/*", route)
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']", timeout=READY_MS)
    assert not errors, errors
    return page, blocked


def pixels(page) -> np.ndarray:
    """The screenshot with the page's panels hidden: only what WebGL drew (the legend's
    swatches have the tile's colour too)."""
    from io import BytesIO

    import matplotlib.image as mpimg

    page.evaluate("for (const id of ['info', 'bar']) document.getElementById(id).style.visibility = 'hidden'")
    png = page.screenshot()
    page.evaluate("for (const id of ['info', 'bar']) document.getElementById(id).style.visibility = ''")
    return (mpimg.imread(BytesIO(png), format="png")[:, :, :3] * 255).astype(int)


def tile_mask(img: np.ndarray) -> np.ndarray:
    """Pixels of the tile's colour (its hue; shading darkens it, other bodies have other hues)."""
    c = COLOURS["tile"]
    want = np.array([(c >> 16) & 255, (c >> 8) & 255, c & 255])
    rgb = img.astype(float)
    scale = rgb.max(axis=2, keepdims=True) / want.max()
    return (np.abs(rgb - want * scale).max(axis=2) < 40) & (rgb.max(axis=2) > 90)


def projected(page, xyz) -> tuple[float, float]:
    """Screen pixel of a scene point through the page's camera (three's world is y up)."""
    return tuple(page.evaluate("""p => { const v = gcoReview._viewer, T = MeshCat.THREE;
        const w = new T.Vector3(p[0], p[2], -p[1]).project(v.camera);
        const r = v.renderer.domElement.getBoundingClientRect();
        return [r.left + (w.x + 1) / 2 * r.width, r.top + (1 - w.y) / 2 * r.height]; }""",
                               list(map(float, xyz))))


def test_page_loads_offline_and_renders_the_tile(browser, served):
    server, _, _ = served
    page, blocked = open_page(browser, server.url)
    assert blocked == []
    img = pixels(page)
    assert img.std() > 20 and len(np.unique(img.reshape(-1, 3), axis=0)) > 200  # not blank
    assert tile_mask(img).sum() > 100  # the tile's colour is on screen
    page.close()


def test_scrubbing_to_the_end_shows_the_tile_at_its_seat(browser, served):
    server, _, ws = served
    page, _ = open_page(browser, server.url)
    duration = page.evaluate("gcoReview.duration")
    page.locator("#scrub").fill(f"{duration:.2f}")
    page.wait_for_timeout(300)
    st = page.evaluate("gcoReview.state()")
    seat, _ = ws.cell_target(2, 5)
    np.testing.assert_allclose(st["tile_scene"], seat[:3], atol=3e-3)
    assert st["phase"] == "seat" and page.locator("#phase").inner_text() == "seat"
    # and in pixels: the tile's colour is drawn around the seat's place on screen
    mask = tile_mask(pixels(page))
    ys, xs = np.nonzero(mask)
    u, v = projected(page, seat[:3])
    assert mask.sum() > 100
    assert abs(np.median(xs) - u) < 60 and abs(np.median(ys) - v) < 60
    # scrubbed back to the start the tile is elsewhere
    page.locator("#scrub").fill("0")
    page.wait_for_timeout(300)
    st0 = page.evaluate("gcoReview.state()")
    assert np.linalg.norm(np.subtract(st0["tile_scene"], seat[:3])) > 0.3
    page.close()


def test_approve_writes_the_plan_file(browser, served):
    server, path, _ = served
    page, _ = open_page(browser, server.url)
    page.fill("#note", "grid checked on site")
    page.click("#approve")
    page.wait_for_selector("body[data-decision='approved']", timeout=30_000)
    rec = load_plan(path)
    assert approval_state(rec) == "approved"
    assert rec.approval["plan_sha256"] == plan_sha256(rec)
    assert rec.approval["note"] == "grid checked on site"
    assert "APPROVED" in page.locator("#decision").inner_text()
    assert review.static_html_path(path).is_file()
    page.close()


def test_reject_leaves_it_unapproved(browser, served):
    server, path, _ = served
    page, _ = open_page(browser, server.url)
    page.click("#reject")
    page.wait_for_selector("body[data-decision='rejected']", timeout=30_000)
    rec = load_plan(path)
    assert approval_state(rec) == "rejected" and not rec.approved
    page.close()


def test_static_html_opens_from_file_and_renders(browser, plan):
    path, ws = plan
    review.decide(path, "approved", "", ws)
    html = review.static_html_path(path)
    assert html.stat().st_size <= 5 * 2**20
    page, blocked = open_page(browser, html.as_uri())
    assert blocked == []
    assert page.locator("#approve").count() == 0  # a record, not a form
    assert "APPROVED" in page.locator("#decision").inner_text()
    img = pixels(page)
    assert img.std() > 20 and tile_mask(img).sum() > 100
    page.evaluate("gcoReview.seek(gcoReview.duration)")
    page.wait_for_timeout(200)
    seat, _ = ws.cell_target(2, 5)
    np.testing.assert_allclose(page.evaluate("gcoReview.state()")["tile_scene"], seat[:3],
                               atol=3e-3)
    page.close()
