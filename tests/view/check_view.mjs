// mp_view's browser: Debian's Chromium, headless, driven by puppeteer-core (pinned in
// simulator/viewer/web/package-lock.json; no browser download). It opens fleet_view's page and
// checks, from the page's own state (window.fleetView.snapshot()), that the 3D scene is up, that
// the vehicles move (positions differ between two reads) and that the gamma plot's point count
// grows; then it keeps a screenshot and prints the figures (page load, frames per second).
//
// Usage: node check_view.mjs URL SCREENSHOT.png live|replay [SHOT_AT]
//   SHOT_AT: the simulation time [s] the screenshot is taken at (or the run's end; default 10)
//   prints "check_view: page ready" once the page holds a frame (the live case starts the flight
//   then), exit 0 when every check passed, 1 otherwise (it says which).
import puppeteer from "puppeteer-core";

const [url, screenshot, kind, shotAt = "10"] = process.argv.slice(2);
const fail = (message) => {
  console.error(`check_view: FAIL (${kind}): ${message}`);
  process.exit(1);
};
if (!url || !screenshot || !["live", "replay"].includes(kind)) fail("usage: node check_view.mjs URL SCREENSHOT live|replay");
const chromium = process.env.CHROMIUM || "/usr/bin/chromium";
// Long enough for a flight to get going on a loaded 2-core host; the ctest timeout is the real bound.
const WAIT_MS = 120000;

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  // WebGL through SwiftShader (no GPU on a build machine); no sandbox as root in a container.
  args: ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--window-size=1400,800",
         "--disable-dev-shm-usage"],
  defaultViewport: { width: 1400, height: 800 },
});
const errors = [];
try {
  const page = await browser.newPage();
  page.on("pageerror", (e) => errors.push(`page error: ${e.message}`));
  page.on("console", (m) => { if (m.type() === "error") errors.push(`console: ${m.text()}`); });
  const begin = Date.now();
  await page.goto(url, { waitUntil: "load", timeout: WAIT_MS });
  const loaded = Date.now() - begin;
  await page.waitForFunction(() => window.fleetView && window.fleetView.snapshot().frames > 0, { timeout: WAIT_MS });
  const firstFrame = Date.now() - begin;
  const ready = await page.evaluate(() => window.fleetView.snapshot());
  if (!ready.webgl) fail("no WebGL: the 3D scene did not start");
  console.log(`check_view: page ready (loaded in ${loaded} ms, first frame after ${firstFrame} ms)`);

  // Two reads of the page's state: the vehicles moved and the plot grew in between.
  await page.waitForFunction(() => {
    const s = window.fleetView.snapshot();
    return Object.keys(s.vehicles).length > 0 && s.plotPoints > 0 && s.paths > 0;
  }, { timeout: WAIT_MS });
  const a = await page.evaluate(() => window.fleetView.snapshot());
  await page.waitForFunction((before) => {
    const s = window.fleetView.snapshot();
    const moved = Object.entries(before.vehicles).every(([id, p]) => {
      const q = s.vehicles[id];
      return q && Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]) > 0.5;
    });
    return moved && s.plotPoints > before.plotPoints;
  }, { timeout: WAIT_MS }, a);
  const b = await page.evaluate(() => window.fleetView.snapshot());
  const moves = Object.keys(a.vehicles).map((id) => {
    const p = a.vehicles[id], q = b.vehicles[id];
    return `UAV ${id} ${Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]).toFixed(1)} m`;
  });
  console.log(`check_view: between t = ${a.t.toFixed(1)} s and ${b.t.toFixed(1)} s the vehicles moved (${moves.join(", ")}); ` +
              `the gamma plot grew from ${a.plotPoints} to ${b.plotPoints} points (${b.plotSeries} series)`);
  if (b.plotSeries !== Object.keys(b.vehicles).length) fail(`${b.plotSeries} plot series for ${Object.keys(b.vehicles).length} vehicles`);

  // The screenshot at SHOT_AT (or the end).
  await page.waitForFunction((n) => {
    const s = window.fleetView.snapshot();
    return s.finished || s.t >= n;
  }, { timeout: WAIT_MS }, Number(shotAt));
  // Two animation frames: the last frame's scene is drawn before the picture is taken.
  await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
  await page.screenshot({ path: screenshot });
  const c = await page.evaluate(() => window.fleetView.snapshot());
  console.log(`check_view: screenshot ${screenshot} at t = ${c.t.toFixed(1)} s: ${Object.keys(c.vehicles).length} vehicles, ` +
              `${c.paths} paths, ${c.previousPaths} replaced by a replan, ${c.obstacles} obstacles, ${c.plotPoints} plot points, ` +
              `${c.events} events`);
  console.log(`check_view: figures: page load ${loaded} ms, first frame ${firstFrame} ms, ${c.frames} frames, ` +
              `${c.framesPerSecond.toFixed(1)} frames/s`);
  if (errors.length) fail(errors.join("; "));
  console.log(`check_view: OK (${kind})`);
} catch (e) {
  fail(`${e.message}${errors.length ? " (" + errors.join("; ") + ")" : ""}`);
} finally {
  await browser.close();
}
