// Open report.html in headless Chromium (puppeteer-core driving the system browser) and check
// what a reader would see: the page is not blank, the 3-D canvas `#shape3d-canvas-0` drew a
// coloured shape, dragging on it turns the shape, the console shows no error and the page asks
// for nothing over the network. Writes a screenshot of the 3-D view.
// Usage: RIBBONFAB_NODE_PREFIX=<npm prefix with puppeteer-core> node check_report.mjs
//        REPORT.html SCREENSHOT.png [chromium path]
import { createRequire } from "node:module";
import { resolve, join } from "node:path";
import { pathToFileURL } from "node:url";

const [report, shotPath, chromium = "/usr/bin/chromium"] = process.argv.slice(2);
if (!report || !shotPath || !process.env.RIBBONFAB_NODE_PREFIX) {
  console.error("usage: RIBBONFAB_NODE_PREFIX=DIR node check_report.mjs REPORT.html SHOT.png [CHROMIUM]");
  process.exit(2);
}
const puppeteer = createRequire(join(process.env.RIBBONFAB_NODE_PREFIX, "resolve.js"))("puppeteer-core");
const problems = [];
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
});
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1200, height: 900 });
  page.on("console", (m) => {
    if (m.type() === "error" || m.type() === "warn") problems.push(`console ${m.type()}: ${m.text()}`);
  });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  page.on("request", (r) => {
    const u = r.url();
    if (!u.startsWith("file:") && !u.startsWith("data:")) problems.push(`network request: ${u}`);
  });
  await page.goto(pathToFileURL(resolve(report)).href, { waitUntil: "load" });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

  // Pixel statistics of a PNG, decoded by the browser itself.
  const stats = (png) =>
    page.evaluate(async (b64) => {
      const img = new Image();
      img.src = "data:image/png;base64," + b64;
      await img.decode();
      const c = document.createElement("canvas");
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext("2d");
      g.drawImage(img, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let ink = 0;
      const colours = new Set();
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] < 245 || d[i + 1] < 245 || d[i + 2] < 245) ink++;
        colours.add((d[i] >> 3) * 1024 + (d[i + 1] >> 3) * 32 + (d[i + 2] >> 3));
      }
      return { pixels: d.length / 4, ink, colours: colours.size, data: Array.from(d.filter((_, i) => i % 16 === 0)) };
    }, png.toString("base64"));

  const whole = await stats(Buffer.from(await page.screenshot({ fullPage: true })));
  console.log(`page: ${whole.pixels} pixels, ${(100 * whole.ink / whole.pixels).toFixed(1)}% not white, ${whole.colours} colours`);
  if (whole.ink < 0.02 * whole.pixels || whole.colours < 16) problems.push("the page looks blank");

  const canvas = await page.$("#shape3d-canvas-0");
  if (!canvas) throw new Error("no #shape3d-canvas-0 in the page");
  // In view, so that the mouse reaches it; boxes are then in viewport coordinates.
  await canvas.scrollIntoView();
  const box = await canvas.boundingBox();
  const before = Buffer.from(await canvas.screenshot());
  const drawn = await stats(before);
  console.log(`3-D canvas at (${box.x}, ${box.y}) ${box.width} x ${box.height}: ${(100 * drawn.ink / drawn.pixels).toFixed(1)}% drawn, ${drawn.colours} colours`);
  if (drawn.ink < 0.03 * drawn.pixels) problems.push("the 3-D canvas is (nearly) empty");
  if (drawn.colours < 12) problems.push("the 3-D canvas shows no colour map");

  // A drag across the canvas must turn the shape: many pixels change.
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 120, cy + 40, { steps: 6 });
  await page.mouse.up();
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const after = await stats(Buffer.from(await canvas.screenshot()));
  let changed = 0;
  for (let i = 0; i < after.data.length; i++) if (after.data[i] !== drawn.data[i]) changed++;
  console.log(`after a drag: ${(100 * changed / after.data.length).toFixed(1)}% of sampled channels changed`);
  if (changed < 0.02 * after.data.length) problems.push("dragging does not turn the 3-D view");

  // The screenshot for the docs: the view as the page opens.
  await page.reload({ waitUntil: "load" });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const view = await page.$("#shape3d-0");
  await view.screenshot({ path: shotPath });
} finally {
  await browser.close();
}
for (const p of problems) console.log(`FAIL ${p}`);
console.log(problems.length === 0 ? "report: ok" : `report: ${problems.length} problem(s)`);
process.exit(problems.length === 0 ? 0 : 1);
