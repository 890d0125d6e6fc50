// The web console in a real browser (issue #13): Debian's Chromium, headless,
// driven by puppeteer-core (no browser download). Against a running
// `holdfast sil --realtime` and `holdfast station`:
//   - the page shows the vehicle's pose (the C++ test compares it with the
//     vehicle's own CSV at the step the page shows);
//   - a setpoint sent through the form is echoed;
//   - the E-stop button gives ESTOP and neutral thrust;
//   - a command without the token gets HTTP 403;
//   - screenshots go to OUT_DIR.
// usage: node console_test.mjs CONSOLE_URL_WITH_TOKEN OUT_DIR
// Prints one JSON object. Exit 0 when every check passed, 1 when one failed,
// 77 when the browser cannot start (a named skip: browser-unavailable).
import fs from "node:fs";
import path from "node:path";
import puppeteer from "puppeteer-core";

const [url, outDir] = process.argv.slice(2);
const out = { url: url.replace(/token=[^&]*/, "token=..."), checks: [], lag_ms: [], screenshots: [] };
const check = (ok, what) => { out.checks.push({ ok: !!ok, what }); return ok; };
const executablePath = process.env.HOLDFAST_CHROMIUM || "/usr/bin/chromium";

let browser;
try {
  browser = await puppeteer.launch({
    executablePath,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
           "--user-data-dir=" + fs.mkdtempSync(path.join(outDir, "chromium-"))],
  });
} catch (e) {
  console.log(JSON.stringify({ skip: "browser-unavailable", why: String(e.message || e).split("\n")[0], executablePath }));
  process.exit(77);
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1500, height: 980 });
  const consoleErrors = [];
  page.on("pageerror", (e) => consoleErrors.push(String(e)));
  await page.goto(url, { waitUntil: "load" });
  check(!(await page.url()).includes("token="), "the token left the address bar once the page read it");
  await page.waitForFunction(() => window.holdfastLast && window.holdfastLast.eta && window.holdfastLast.vehicle_mode === "ARMED",
                             { timeout: 20000 });

  // The live view's lag and refresh rate: the station stamps each snapshot
  // (wall clock) and says how old its newest state was; the page's receive
  // time closes the loop (same host).
  const rate = await page.evaluate(async () => {
    const seen = [];
    const t0 = performance.now();
    let prev = window.holdfastLast;
    while (performance.now() - t0 < 3000) {
      await new Promise((r) => setTimeout(r, 10));
      if (window.holdfastLast !== prev) {
        prev = window.holdfastLast;
        seen.push(Date.now() - prev.wall_ns / 1e6 + (prev.state_stamp_age_ms !== undefined ? prev.state_stamp_age_ms : prev.state_rx_age_ms || 0));
      }
    }
    return seen;
  });
  // Figures, not checks: on a loaded 2-core machine (a build beside the
  // test) the refresh fell to 1.7 Hz and the lag rose to 3.5 s. The targets
  // (10 Hz, <= 200 ms) are measured figures (docs/station.md), and a test
  // that depends on the machine's load would fail CI on timing.
  out.lag_ms = rate;
  out.refresh_hz = rate.length / 3;
  out.lag_ms_max = rate.length ? Math.max(...rate) : null;
  check(rate.length > 0, "the view refreshes: " + out.refresh_hz.toFixed(1) + " Hz, lag up to " +
        (out.lag_ms_max === null ? "-" : out.lag_ms_max.toFixed(1)) + " ms");

  // The displayed pose and the step it belongs to, read from the page itself.
  out.displayed = await page.evaluate(() => ({
    step: Number(document.body.dataset.step),
    eta: ["px", "py", "pz", "pphi", "ptheta", "ppsi"].map((id) => Number(document.getElementById(id).textContent)),
  }));
  check(Number.isFinite(out.displayed.step) && out.displayed.eta.every(Number.isFinite), "the page shows a pose and its step");

  // A setpoint through the form, waiting for the echo.
  const sp = ["0.6", "-0.4", "0.3", "0", "0", "0.3"];
  for (const [i, k] of ["x", "y", "z", "phi", "theta", "psi"].entries()) {
    await page.$eval(`input[name=${k}]`, (el, v) => { el.value = v; }, sp[i]);
  }
  await page.click("#spsend");
  await page.waitForFunction(() => /in use|refused|not echoed|forbidden/.test(document.getElementById("result").textContent), { timeout: 30000 });
  out.setpoint_result = await page.$eval("#result", (el) => el.textContent);
  check(/in use/.test(out.setpoint_result), "the form's setpoint is echoed: " + out.setpoint_result);
  await page.waitForFunction(() => window.holdfastLast.eta_d && Math.abs(window.holdfastLast.eta_d[0] - 0.6) < 1e-9, { timeout: 20000 });
  check(true, "the vehicle's status shows the new setpoint");
  await sleep(3000);  // the vehicle on its way: the screenshot shows the track and the reference
  const shot = path.join(outDir, "console.png");
  await page.screenshot({ path: shot });
  out.screenshots.push(shot);

  // A command without the token, and with a wrong one: 403, nothing sent.
  out.forbidden = await page.evaluate(async () => {
    const a = await fetch("/api/arm", { method: "POST", headers: { "Content-Type": "application/json" }, body: "{}" });
    const b = await fetch("/api/estop", { method: "POST", headers: { "Authorization": "Bearer wrong" }, body: "{}" });
    const c = await fetch("/api/estop", { method: "GET" });
    return [a.status, b.status, c.status];
  });
  check(out.forbidden.every((s) => s === 403), "commands without the right token get 403: " + out.forbidden.join(", "));

  // The E-stop: one click, ESTOP shown, neutral thrust on every bar.
  const t_click = Date.now();
  await page.click("#estop");
  await page.waitForFunction(() => document.getElementById("mode").textContent === "ESTOP", { timeout: 20000 });
  out.estop_shown_ms = Date.now() - t_click;
  await page.waitForFunction(() => (window.holdfastLast.thrust_n || [1]).every((u) => u === 0), { timeout: 20000 });
  out.estop_neutral_ms = Date.now() - t_click;
  out.thrust_after_estop = await page.evaluate(() => window.holdfastLast.thrust_n);
  check(out.thrust_after_estop.length > 0 && out.thrust_after_estop.every((u) => u === 0),
        "after the E-stop every thruster is at zero: " + JSON.stringify(out.thrust_after_estop));
  const bars = await page.$$eval("#thrusters .val", (els) => els.map((e) => e.textContent));
  check(bars.length > 0 && bars.every((v) => Number(v) === 0), "the thruster bars show zero: " + bars.join(" "));
  await sleep(300);
  const shot2 = path.join(outDir, "console-estop.png");
  await page.screenshot({ path: shot2 });
  out.screenshots.push(shot2);
  check(consoleErrors.length === 0, "no script errors on the page" + (consoleErrors.length ? ": " + consoleErrors.join("; ") : ""));
} catch (e) {
  check(false, "the browser session: " + String(e.message || e).split("\n")[0]);
} finally {
  await browser.close();
}
out.passed = out.checks.every((c) => c.ok);
console.log(JSON.stringify(out));
process.exit(out.passed ? 0 : 1);
