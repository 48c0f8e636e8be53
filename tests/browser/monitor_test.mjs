// The web monitor in a real headless Chromium (Debian's), driven by
// playwright-core, against real midsize processes on loopback.
//   node monitor_test.mjs live|viewers|replay BIN_DIR WORK_DIR
// live:    a realtime match of the bots: the page draws the server's ball,
//          the beliefs and intentions the bots report; pause, step, place
//          the ball (page and midsize-control) and resume with the token,
//          refused without it; malformed and oversized messages close only
//          the socket that sent them; the stream's latency in the browser
// viewers: eight pages on a sync match lose no cycle: the recording equals
//          that of the same seed watched by nobody, and every page ends on
//          the last frame
// replay:  midsize-replay play: the timeline with the match's events,
//          seek, step and speed with the token, seek refused without it
// Screenshots of each state go to WORK_DIR (the test's artifacts).
import { spawn, spawnSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { chromium } from "playwright-core";

const [scenario, binArg, workDir] = process.argv.slice(2);
const binDir = binArg && path.resolve(binArg);
if (!scenario || !binArg || !workDir) {
  console.error("usage: node monitor_test.mjs live|viewers|replay|picture BIN_DIR WORK_DIR");
  process.exit(2);
}
const work = path.join(workDir, scenario);
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const chromiumPath = process.env.MIDSIZE_CHROMIUM || "/usr/bin/chromium";
const children = [];

const t0 = Date.now();
const note = (what) => { if (process.env.MIDSIZE_BROWSER_TRACE) console.log(((Date.now() - t0) / 1000).toFixed(1) + " s: " + what); };
function fail(message) {
  throw new Error(message);
}
function check(condition, message) {
  if (!condition) fail(message);
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
/// A deadline that does not keep the test alive once everything else is done.
const deadline = (ms) => new Promise((r) => setTimeout(() => r(null), ms).unref());

/// A process whose stdout lines are kept; waitFor resolves with the first match.
function start(program, args) {
  // a process group of its own: the test can end a match with all its processes
  const child = spawn(path.join(binDir, program), args, { cwd: work, stdio: ["ignore", "pipe", "pipe"], detached: true });
  children.push(child);
  const proc = { child, lines: [], stderr: "", exited: null };
  let partial = "";
  child.stdout.on("data", (d) => {
    partial += d.toString();
    const parts = partial.split("\n");
    partial = parts.pop();
    proc.lines.push(...parts);
  });
  child.stderr.on("data", (d) => { proc.stderr = (proc.stderr + d.toString()).slice(-20000); });
  proc.done = new Promise((resolve) => child.on("exit", (code, signal) => { proc.exited = { code, signal }; resolve(proc.exited); }));
  proc.waitFor = async (regex, timeoutMs) => {
    const until = Date.now() + timeoutMs;
    while (Date.now() < until) {
      for (const line of proc.lines) {
        const m = line.match(regex);
        if (m) return m;
      }
      if (proc.exited) fail(program + " ended (" + JSON.stringify(proc.exited) + ") before printing " + regex + ":\n" + proc.stderr);
      await sleep(50);
    }
    fail(program + " did not print " + regex + " within " + timeoutMs + " ms:\n" + proc.lines.join("\n") + "\n" + proc.stderr);
  };
  return proc;
}

/// Ends a match early: SIGTERM to its process group (the server ends the match, the bots go).
async function stopGroup(proc, what) {
  try { process.kill(-proc.child.pid, "SIGTERM"); } catch (e) { /* gone already */ }
  const result = await Promise.race([proc.done, deadline(20000)]);
  check(result !== null, what + " did not end on SIGTERM");
}

async function ended(proc, timeoutMs, what) {
  const result = await Promise.race([proc.done, deadline(timeoutMs)]);
  check(result !== null, what + " did not end within " + timeoutMs + " ms");
  check(result.code === 0, what + " failed: " + JSON.stringify(result) + "\n" + proc.stderr);
}

/// A page in a context of its own (a browser of its own, as far as the server can tell),
/// with every console error and uncaught exception counted.
async function openPage(browser, url) {
  const context = await browser.newContext({ viewport: { width: 1500, height: 860 } });
  const page = await context.newPage();
  page.errors = [];
  page.on("console", (m) => { if (m.type() === "error") page.errors.push(m.text()); });
  page.on("pageerror", (e) => page.errors.push(String(e)));
  await page.goto(url);
  return page;
}

const frames = (page) => page.evaluate(() => Number(document.body.dataset.frames));
const simTime = (page) => page.evaluate(() => Number(document.body.dataset.simTime));
const cycle = (page) => page.evaluate(() => Number(document.body.dataset.cycle));
async function until(page, fn, arg, timeoutMs, what) {
  try {
    await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 50 });
  } catch (e) {
    fail("the page did not show " + what + " within " + timeoutMs + " ms (" + e.message.split("\n")[0] + ")");
  }
}
async function shot(page, name) {
  await page.screenshot({ path: path.join(work, name + ".png") });
}
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s.length ? s[Math.floor(s.length / 2)] : NaN; };

async function live(browser) {
  const match = start("midsize-match", ["--watch", "--half", "12", "--no-oracle", "--record-dir", "rec", "--join-timeout", "60"]);
  const [, url, server, token] = await match.waitFor(/watch it at (\S+) \(server (\S+), control token (\w+)/, 120000);
  note("the match is up");
  const viewer = await openPage(browser, url);
  const controller = await openPage(browser, url + "#token=" + token);
  await until(controller, () => Number(document.body.dataset.frames) >= 20, null, 30000, "20 frames");
  // the bots' telemetry: every robot's belief (pose, covariance) and intention
  await until(controller, () => midsizeMonitor.latest.data.beliefs.length === 8, null, 30000, "the beliefs of all eight robots");
  note("eight beliefs");
  const beliefs = await controller.evaluate(() => midsizeMonitor.latest.data.beliefs);
  check(beliefs.every((b) => b.cov[0] > 0 && b.cov[2] > 0 && b.intention !== "UNSPECIFIED"), "every belief has a covariance and an intention: " + JSON.stringify(beliefs[0]));
  const rows = await controller.$$eval("#robots tr", (r) => r.length);
  check(rows === 9, "the beliefs table has a row per robot (" + rows + " rows)");
  await shot(controller, "live-running");
  note("live-running");

  // without the token: refused, with the reason shown, and logged by the server
  await viewer.click("#pause");
  await until(viewer, () => (document.body.dataset.reply || "").startsWith("refused: control needs the control token"), null, 15000, "the refusal");
  // with it: paused, seen in the stream and in the server's log
  await controller.click("#pause");
  await until(controller, () => document.body.dataset.state === "PAUSED", null, 15000, "the paused state");
  await until(controller, () => document.body.dataset.reply === "ok: paused", null, 15000, "the pause's reply");
  const t1 = await simTime(controller);
  await sleep(1000);
  check((await simTime(controller)) === t1, "sim time stands still while paused");
  const serverLog = () => fs.readFileSync(path.join(work, "rec", "processes", "server.log"), "utf8");
  check(/EVENT_KIND_PAUSED paused by control/.test(serverLog()), "the server logged the pause");
  check(/control refused: control needs the control token/.test(serverLog()), "the server logged the refusal");
  // the belief and intention layers draw something: the still picture changes without them
  const picture = () => controller.evaluate(() => document.getElementById("field").toDataURL());
  const withAll = await picture();
  for (const layer of ["beliefs", "intentions"]) {
    await controller.uncheck("#layers input[data-layer=" + layer + "]");
    const without = await picture();
    check(without !== withAll, "the " + layer + " layer draws on the field");
    await controller.check("#layers input[data-layer=" + layer + "]");
  }
  check((await picture()) === withAll, "the layers back, the same picture");

  // the ball placed by the command-line tool: drawn where the server put it
  const placed = spawnSync(path.join(binDir, "midsize-control"), ["--server", server, "--token", token, "place-ball", "1.5", "-2.0"], { encoding: "utf8" });
  check(placed.status === 0 && /ball placed/.test(placed.stdout), "midsize-control place-ball: " + placed.status + " " + placed.stdout + placed.stderr);
  const refused = spawnSync(path.join(binDir, "midsize-control"), ["--server", server, "--token", "wrong", "pause"], { encoding: "utf8" });
  check(refused.status === 2, "midsize-control with a wrong token exits 2, not " + refused.status);
  await until(controller, () => { const b = midsizeMonitor.latest.data.ball; return Math.hypot(b[0] - 1.5, b[1] + 2.0) < 0.01; }, null, 15000, "the placed ball");
  await shot(controller, "live-paused-ball-placed");
  for (const layer of ["beliefs", "intentions", "detections"]) await controller.uncheck("#layers input[data-layer=" + layer + "]");
  const [r, g, b] = await controller.evaluate(() => midsizeMonitor.pixelAt(1.5, -2.0));
  check(r > 200 && g > 100 && g < 180 && b < 60, "the canvas is ball-orange at (1.5, -2.0): " + [r, g, b]);
  for (const layer of ["beliefs", "intentions", "detections"]) await controller.check("#layers input[data-layer=" + layer + "]");
  note("live-paused-ball-placed");

  // five cycles stepped with the page
  const c0 = await cycle(controller);
  await controller.fill("#step-cycles", "5");
  await controller.click("#step");
  await until(controller, (c) => Number(document.body.dataset.cycle) === c + 5, c0, 15000, "five cycles more than " + c0);

  // the ball dragged to (-1, 1)
  const from = await controller.evaluate(() => { const b = midsizeMonitor.latest.data.ball; return midsizeMonitor.clientPoint(b[0], b[1]); });
  const to = await controller.evaluate(() => midsizeMonitor.clientPoint(-1.0, 1.0));
  await controller.mouse.move(from[0], from[1]);
  await controller.mouse.down();
  await controller.mouse.move(to[0], to[1], { steps: 5 });
  await controller.mouse.up();
  await until(controller, () => { const b = midsizeMonitor.latest.data.ball; return Math.hypot(b[0] + 1.0, b[1] - 1.0) < 0.05; }, null, 15000, "the dragged ball at (-1, 1)");

  // a malformed and an oversized message close only the socket that sent them
  const codes = await viewer.evaluate(async () => {
    const probe = (text) => new Promise((resolve) => {
      const ws = new WebSocket("ws://" + location.host + "/ws");
      ws.onopen = () => ws.send(text);
      ws.onclose = (e) => resolve([e.code, e.reason]);
    });
    return [await probe("{not json"), await probe("x".repeat(5000))];
  });
  check(codes[0][0] === 1007 && /malformed/.test(codes[0][1]), "a malformed message: close 1007 with the reason, not " + codes[0]);
  check(codes[1][0] === 1009, "an oversized message: close 1009, not " + codes[1]);

  await controller.click("#resume");
  await until(controller, (t) => Number(document.body.dataset.simTime) > t + 0.5, t1, 20000, "time going on after resume");
  const f0 = await frames(viewer);
  await until(viewer, (f) => Number(document.body.dataset.frames) > f + 5, f0, 20000, "the view-only page still drawing");
  await shot(viewer, "live-view-only");
  note("live-view-only");
  const latencies = await controller.evaluate(() => midsizeMonitor.latencies_ms);
  const report = { browser_frame_latency_ms_median: median(latencies), samples: latencies.length };
  fs.writeFileSync(path.join(work, "latency.json"), JSON.stringify(report) + "\n");
  console.log("browser frame latency: median " + report.browser_frame_latency_ms_median + " ms of " + report.samples + " frames");
  for (const p of [viewer, controller]) check(p.errors.length === 0, "console errors: " + p.errors.slice(0, 3).join(" | "));
  await stopGroup(match, "midsize-match");
}

function exportWorld(log, dir) {
  const out = spawnSync(path.join(binDir, "midsize-replay"), ["export", log, "--csv", dir], { encoding: "utf8" });
  check(out.status === 0, "midsize-replay export " + log + ": " + out.stderr);
  // every cycle's ball with the world hash, and every robot's state
  return fs.readFileSync(path.join(dir, "world_ball.csv"), "utf8") + fs.readFileSync(path.join(dir, "world_robots.csv"), "utf8");
}
const logIn = (dir) => {
  const logs = fs.readdirSync(path.join(work, dir)).filter((f) => f.endsWith(".mslog"));
  check(logs.length === 1, "one recording in " + dir + ": " + logs);
  return path.join(work, dir, logs[0]);
};

async function viewers(browser) {
  const args = ["--half", "8", "--seed", "11", "--no-oracle", "--join-timeout", "60"];
  const watched = start("midsize-match", ["--monitor", "--wait-for-viewers", "8", "--record-dir", "watched", ...args]);
  const [, url] = await watched.waitFor(/watch it at (\S+) /, 120000);
  const pages = [];
  for (let k = 0; k < 8; ++k) pages.push(await openPage(browser, url));
  note("eight pages open");
  await ended(watched, 180000, "the watched midsize-match");
  note("the watched match ended");
  const alone = start("midsize-match", ["--record-dir", "alone", ...args]);
  await ended(alone, 180000, "the unwatched midsize-match");
  note("the unwatched match ended");
  const a = exportWorld(logIn("watched"), path.join(work, "watched-csv"));
  const b = exportWorld(logIn("alone"), path.join(work, "alone-csv"));
  const ballRows = (t) => t.split("cycle,sim_time_s,team")[0].trim().split("\n").slice(1);
  const rowsOf = (t) => ballRows(t).length;
  check(rowsOf(a) === rowsOf(b) && rowsOf(a) > 300, "as many world records watched as not: " + rowsOf(a) + " vs " + rowsOf(b));
  check(a === b, "the watched match's world records (with every cycle's world hash) equal the unwatched one's (same seed)");
  const lastTime = Number(ballRows(a).pop().split(",")[1]);
  for (const [k, p] of pages.entries()) {
    await until(p, () => document.body.dataset.connection === "closed", null, 20000, "the end of the stream");
    const t = await simTime(p);
    check(Math.abs(t - lastTime) < 1e-6, "page " + k + " ends on the last frame (" + t + " s, the match ended at " + lastTime + " s)");
    check((await frames(p)) >= 1, "page " + k + " drew frames");
    check(p.errors.length === 0, "page " + k + " console errors: " + p.errors.slice(0, 3).join(" | "));
  }
  await shot(pages[0], "viewers-last-frame");
  console.log("8 pages on a sync match: " + rowsOf(a) + " world records, equal to the unwatched match's; each page drew " +
    (await Promise.all(pages.map(frames))).join(", ") + " frames");
}

async function replay(browser) {
  const match = start("midsize-match", ["--half", "5", "--seed", "3", "--no-oracle", "--record-dir", "rec", "--join-timeout", "60"]);
  await ended(match, 180000, "midsize-match");
  const player = start("midsize-replay", ["play", logIn("rec"), "--http-port", "0", "--hold", "--control-token", "replay-token"]);
  const [, url] = await player.waitFor(/http=(\S+)/, 30000);
  const page = await openPage(browser, url + "#token=replay-token");
  const guest = await openPage(browser, url);
  await until(page, () => Number(document.body.dataset.frames) >= 5, null, 20000, "5 frames");
  const marks = await page.$$eval("#event-marks option", (o) => o.length);
  check(marks >= 3, "the timeline marks the referee's events (" + marks + ")");
  check(await page.isVisible("#timeline"), "the timeline is shown for a replay");
  const seek = (p, t) => p.$eval("#timeline", (el, t) => { el.value = String(t); el.dispatchEvent(new Event("change")); }, t);
  await seek(guest, 2.0);
  await until(guest, () => (document.body.dataset.reply || "").startsWith("refused: "), null, 15000, "the refused seek");
  // paused first, so the frame sought for stays on the page however loaded the machine is
  await page.click("#pause");
  await until(page, () => (document.body.dataset.reply || "").startsWith("ok: paused"), null, 15000, "the pause");
  await seek(page, 6.0);
  await until(page, () => Math.abs(Number(document.body.dataset.simTime) - 6.0) < 0.051, null, 20000, "the frame at 6 s");
  const c0 = await cycle(page);
  await page.fill("#step-cycles", "3");
  await page.click("#step");
  await until(page, (c) => Number(document.body.dataset.cycle) === c + 3, c0, 15000, "three cycles more than " + c0);
  await page.fill("#speed", "4");
  await page.click("#set-speed");
  await until(page, () => document.body.dataset.reply === "ok: speed 4", null, 15000, "the new speed");
  await shot(page, "replay-seeked");
  for (const p of [page, guest]) check(p.errors.length === 0, "console errors: " + p.errors.slice(0, 3).join(" | "));
  player.child.kill("SIGINT");
  await ended(player, 20000, "midsize-replay play");
}

/// Not a test: the README's picture, the default match in open play (scripts/monitor-picture).
async function picture(browser) {
  const match = start("midsize-match", ["--watch", "--half", "30", "--no-oracle", "--record-dir", "rec", "--join-timeout", "60"]);
  const [, url] = await match.waitFor(/watch it at (\S+) /, 120000);
  const page = await openPage(browser, url);
  await until(page, () => Number(document.body.dataset.simTime) >= 12 &&
    midsizeMonitor.latest.data.beliefs.some((b) => b.intention === "APPROACH_BALL"), null, 60000, "open play");
  await shot(page, "monitor");
  await stopGroup(match, "midsize-match");
}

const scenarios = { live, viewers, replay, picture };
let browser;
try {
  check(scenarios[scenario], "unknown scenario " + scenario);
  check(fs.existsSync(chromiumPath), "no Chromium at " + chromiumPath + " (scripts/bootstrap installs Debian's)");
  browser = await chromium.launch({ executablePath: chromiumPath, args: ["--no-sandbox", "--disable-gpu"] });
  await scenarios[scenario](browser);
  console.log("Browser." + scenario + ": passed; screenshots in " + work);
} catch (e) {
  console.error("Browser." + scenario + ": FAILED: " + e.message);
  process.exitCode = 1;
} finally {
  note("closing the browser");
  if (browser) await browser.close();
  note("closed");
  for (const c of children) {
    if (c.exitCode === null && c.signalCode === null) {
      try { process.kill(-c.pid, "SIGKILL"); } catch (e) { /* gone already */ }
    }
  }
}
