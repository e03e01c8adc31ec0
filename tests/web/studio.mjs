// The studio's web build in a real browser: headless Chromium (Debian's
// /usr/bin/chromium, WebGL through SwiftShader) loads the page from a
// localhost server, drags a curve control point on the canvas, checks the
// document changed as the drag says, opens the surface editor and checks the
// 3-D view drew something, and keeps screenshots.
//
//   bash scripts/build-web.sh && node tests/web/studio.mjs [out-dir]
//
// The studio mirrors its state into <pre id="studio_doc"> as JSON (web.rs):
// the tab, the tab buttons' centres, the curve's description and where each
// control point is drawn (canvas pixels, = CSS pixels at device scale 1).
import { chromium } from "playwright-core";
import { mkdir } from "node:fs/promises";
import { join, resolve } from "node:path";
import assert from "node:assert/strict";
import { serve } from "../../crates/armature-studio/web/serve.mjs";

const root = resolve(new URL("../..", import.meta.url).pathname);
const site = join(root, "target/studio-web");
const out = resolve(process.argv[2] ?? join(root, "target/studio-web-test"));
await mkdir(out, { recursive: true });

const server = await serve(site, 0);
const url = `http://127.0.0.1:${server.address().port}/`;
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  args: [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--enable-unsafe-swiftshader",
  ],
});
const errors = [];
let failed = false;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  page.on("console", (m) => {
    if (m.type() === "error") errors.push(m.text());
    if (process.env.VERBOSE) console.log(`[page ${m.type()}] ${m.text()}`);
  });
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(
    () => ["running", "failed"].includes(document.getElementById("status")?.dataset.state),
    null,
    { timeout: 120_000 },
  );
  const status = await page.locator("#status").textContent();
  assert.equal(await page.locator("#status").getAttribute("data-state"), "running", `the studio did not start: ${status}`);

  const state = async () => JSON.parse((await page.locator("#studio_doc").textContent()) || "null");
  const waitState = async (pred, what) => {
    const t0 = Date.now();
    for (;;) {
      const s = await state();
      if (s && pred(s)) return s;
      if (Date.now() - t0 > 30_000) throw new Error(`timed out waiting for ${what}; last state ${JSON.stringify(s)}`);
      await page.waitForTimeout(100);
    }
  };

  const before = await waitState((s) => s.tab === "curve" && s.curve.points.length > 0, "the curve editor");
  await page.screenshot({ path: join(out, "web_curve_before.png") });
  const pts = before.curve.points;
  const k = Math.floor(pts.length / 2);
  const [x0, y0] = pts[k];
  const [dx, dy] = [60, -45];
  await page.mouse.move(x0, y0);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) {
    await page.mouse.move(x0 + (dx * i) / 10, y0 + (dy * i) / 10);
    await page.waitForTimeout(16);
  }
  await page.mouse.up();
  const after = await waitState(
    (s) => JSON.stringify(s.curve.description) !== JSON.stringify(before.curve.description),
    "the dragged control point to change the document",
  );
  await page.screenshot({ path: join(out, "web_curve_dragged.png") });

  // The dragged point now sits under the cursor; the others did not move.
  const moved = after.curve.points[k];
  assert.ok(Math.hypot(moved[0] - (x0 + dx), moved[1] - (y0 + dy)) < 1.5, `point ${k} drawn at ${moved}, cursor at ${[x0 + dx, y0 + dy]}`);
  const cpBefore = before.curve.description.control_points;
  const cpAfter = after.curve.description.control_points;
  assert.equal(cpAfter.length, cpBefore.length);
  for (let i = 0; i < cpBefore.length; i++) {
    if (i === k) continue;
    assert.deepEqual(cpAfter[i], cpBefore[i], `control point ${i} changed`);
    assert.ok(Math.hypot(after.curve.points[i][0] - pts[i][0], after.curve.points[i][1] - pts[i][1]) < 0.5);
  }
  // Screen right is +x, screen up (negative dy) is +y in the curve's plane.
  assert.ok(cpAfter[k][0] > cpBefore[k][0], "x grew");
  assert.ok(cpAfter[k][1] > cpBefore[k][1], "y grew");
  assert.deepEqual(after.curve.description.knots, before.curve.description.knots);

  // The surface editor draws its lit mesh through wgpu's WebGL2 backend.
  const [sx, sy] = after.tabs.surface;
  await page.mouse.click(sx, sy);
  const surf = await waitState((s) => s.tab === "surface" && s.surface.triangles > 0, "the surface editor");
  await page.waitForTimeout(500);
  const shot = await page.screenshot({ path: join(out, "web_surface.png") });
  const view = surf.surface.view; // [x, y, w, h] of the 3-D view
  const colours = await page.evaluate(
    async ({ png, view }) => {
      const img = new Image();
      img.src = "data:image/png;base64," + png;
      await img.decode();
      const c = document.createElement("canvas");
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext("2d");
      g.drawImage(img, 0, 0);
      const d = g.getImageData(view[0], view[1], view[2], view[3]).data;
      const seen = new Set();
      for (let i = 0; i < d.length; i += 4 * 7) seen.add((d[i] >> 3) * 1024 + (d[i + 1] >> 3) * 32 + (d[i + 2] >> 3));
      return seen.size;
    },
    { png: shot.toString("base64"), view },
  );
  assert.ok(colours > 50, `the 3-D view shows ${colours} colours: the shaded surface did not draw`);
  console.log(
    `web studio ok: dragged control point ${k} by (${dx}, ${dy}) px -> ${JSON.stringify(cpBefore[k])} -> ${JSON.stringify(cpAfter[k])}; ` +
      `surface view ${surf.surface.triangles} triangles, ${colours} colours; screenshots in ${out}`,
  );
  const serious = errors.filter((e) => !/favicon/.test(e));
  assert.deepEqual(serious, [], "the page logged errors");
} catch (e) {
  failed = true;
  console.error(e);
  if (errors.length) console.error("page errors:\n" + errors.join("\n"));
} finally {
  await browser.close();
  server.close();
}
process.exit(failed ? 1 : 0);
