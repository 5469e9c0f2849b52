// Drives armlab view's page in headless Debian chromium through playwright-core, through the
// page's own handlers (slider input events, number boxes, mouse drags on the marker's handles,
// right-clicks, buttons), and prints one JSON line of what it saw for tests/browser.rs to check
// against armlab's FK and the simulated arms.
//
// Usage: node page.test.mjs '{"main": URL, "noMotion": URL, "motion": URL, "shot": FILE.png}'
// `main` has no backend, `noMotion` a simulated arm without --allow-motion, `motion` one with
// it. Mid-run the script prints {"event": "kill-backend"} and waits for a line `done` on stdin:
// the test kills the noMotion viewer's arm then.
import { chromium } from 'playwright-core';
import { readFileSync } from 'node:fs';
import readline from 'node:readline';

const cfg = JSON.parse(process.argv[2]);
const lines = readline.createInterface({ input: process.stdin })[Symbol.asyncIterator]();
const ask = async (event) => {
  console.log(JSON.stringify({ event }));
  const r = await lines.next();
  if (r.done || r.value.trim() !== 'done') throw new Error(`${event}: the test did not answer`);
};
setTimeout(() => { console.error('page.test.mjs: timed out after 120 s'); process.exit(3); }, 120000).unref();

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
const out = {};
const logs = [];
const open = async (url) => {
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 }, deviceScaleFactor: 1, acceptDownloads: true });
  page.on('console', (m) => logs.push(m.type() + ': ' + m.text()));
  page.on('pageerror', (e) => logs.push('pageerror: ' + e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.armlab && window.armlab.firstFrameMs !== null, null, { timeout: 15000 });
  return page;
};
// Moves slider k to `deg` and waits for the server's state with it (the page updates its own
// q at once; the frames come with the server's reply: window.armlab.stateCount counts those).
const setSlider = async (page, k, deg) => {
  const n = await page.evaluate(([k, v]) => {
    const s = document.getElementById('q' + k);
    s.value = v;
    s.dispatchEvent(new Event('input', { bubbles: true }));
    return window.armlab.stateCount;
  }, [k, deg]);
  await page.waitForFunction(([k, v, n]) => window.armlab.stateCount > n && Math.abs(window.armlab.state.q[k] - (v * Math.PI) / 180) < 1e-9, [k, deg, n], { timeout: 5000 });
};
const click = async (page, id, waitFor) => {
  const before = await page.evaluate(() => window.armlab.state);
  await page.click('#' + id);
  if (waitFor) await page.waitForFunction(waitFor, before, { timeout: 5000 });
};
const connected = async (p) => {
  try {
    await p.waitForFunction(() => window.armlab.backend && window.armlab.backend.connected && window.armlab.backend.measured_q, null, { timeout: 10000 });
  } catch (e) {
    throw new Error('the arm did not connect: ' + JSON.stringify(await p.evaluate(() => window.armlab.backend)));
  }
};
const atHome = () => window.armlab.state.q.every((v, k) => Math.abs(v - window.armlab.welcome.joints[k].home) < 1e-12);
try {
  const page = await open(cfg.main);
  out.firstFrameMs = await page.evaluate(() => window.armlab.firstFrameMs);

  // 0. Joint names: every name's box ends before its slider begins, and a long name (put in
  // the first row's label here) is cut with an ellipsis inside its column, the whole name in
  // the label's title.
  out.names = await page.evaluate(() => {
    const rows = [...document.querySelectorAll('#joints .joint')];
    const gap = (row) => row.querySelector('input[type=range]').getBoundingClientRect().left - row.querySelector('.jname').getBoundingClientRect().right;
    const titles = rows.map((r) => r.querySelector('.jname').title);
    const label = rows[0].querySelector('.jname');
    label.textContent = 'a_very_long_joint_name_that_would_run_into_the_slider_0123456789';
    const r = { titles, gaps: rows.map(gap), longGap: gap(rows[0]), longClipped: label.scrollWidth > label.clientWidth, longOverflow: getComputedStyle(label).textOverflow };
    label.textContent = window.armlab.welcome.joints[0].name;
    return r;
  });

  // 1. Move joint 2's slider (degrees) through its input handler.
  out.sliderDeg = 20;
  await setSlider(page, 1, out.sliderDeg);
  out.afterSlider = await page.evaluate(() => ({ q: window.armlab.state.q, frames: window.armlab.state.frames }));

  // 2. Drag the marker's x arrow by 60 px, then its z ring, with the mouse.
  const box = await page.locator('#view').boundingBox();
  const drag = async (kind, axis, dx, dy, steps = 10) => {
    const [x, y] = await page.evaluate(([k, a]) => window.armlab.handlePoint(k, a), [kind, axis]);
    const before = await page.evaluate(() => window.armlab.state.q);
    await page.mouse.move(box.x + x, box.y + y);
    await page.mouse.down();
    for (let i = 1; i <= steps; i++) await page.mouse.move(box.x + x + (dx * i) / steps, box.y + y + (dy * i) / steps);
    await page.mouse.up();
    // The last reply: a state with an ik outcome and the robot moved.
    await page.waitForFunction((b) => {
      const s = window.armlab.state;
      return s.ik && s.q.some((v, k) => Math.abs(v - b[k]) > 1e-6);
    }, before, { timeout: 5000 });
    await page.waitForTimeout(300); // let the last pending drag return
    return page.evaluate(() => ({ q: window.armlab.state.q, ik: window.armlab.state.ik, marker: window.armlab.state.marker, text: document.getElementById('ik').textContent }));
  };
  out.dragTranslate = await drag('t', 0, 60, 0);
  out.dragRotate = await drag('r', 2, 0, 40);

  // 3. A screenshot without marker and ghosts; robot pixels at the projected frame origins.
  await page.evaluate(() => {
    for (const id of ['show-marker', 'show-ghosts']) {
      const e = document.getElementById(id); e.checked = false; e.dispatchEvent(new Event('change'));
    }
  });
  await page.waitForTimeout(200);
  const png = await page.locator('#view').screenshot({ path: cfg.shot });
  out.projected = await page.evaluate(() => window.armlab.state.frames.map((_, i) => window.armlab.projectFrame(i)));
  out.pixels = await page.evaluate(async ([b64, pts]) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas'); c.width = img.width; c.height = img.height;
    const g = c.getContext('2d'); g.drawImage(img, 0, 0);
    const at = ([x, y]) => Array.from(g.getImageData(Math.round(x), Math.round(y), 1, 1).data.slice(0, 3));
    return { points: pts.map(at), corner: at([5, 5]), size: [img.width, img.height] };
  }, [png.toString('base64'), out.projected]);
  await page.evaluate(() => {
    for (const id of ['show-marker', 'show-ghosts']) {
      const e = document.getElementById(id); e.checked = true; e.dispatchEvent(new Event('change'));
    }
  });

  // 4. The number boxes refuse what is not a joint value: out of limits, not a number (an
  // empty box); an exact value is taken.
  out.boxes = [];
  for (const text of ['999', '', '-1e400']) {
    const before = await page.evaluate(() => window.armlab.state.q);
    await page.evaluate((t) => {
      const b = document.getElementById('qn0'); b.value = t; b.dispatchEvent(new Event('change', { bubbles: true }));
    }, text);
    await page.waitForTimeout(200);
    out.boxes.push(await page.evaluate(([t, b]) => ({ text: t, before: b, after: window.armlab.state.q, log: window.armlab.log()[0] }), [text, before]));
  }
  const n0 = await page.evaluate(() => {
    const b = document.getElementById('qn2'); b.value = '10'; b.dispatchEvent(new Event('change', { bubbles: true }));
    return window.armlab.stateCount;
  });
  await page.waitForFunction((n) => window.armlab.stateCount > n && Math.abs(window.armlab.state.q[2] - Math.PI / 18) < 1e-9, n0, { timeout: 5000 });
  out.boxExact = await page.evaluate(() => window.armlab.state.q);

  // 4b. Radians: the sliders' ranges become the joints' limits in radians.
  await page.click('#degrees');
  out.radians = await page.evaluate(() => window.armlab.welcome.joints.map((_, k) => {
    const s = document.getElementById('q' + k); return [+s.min, +s.max, document.getElementById('ql' + k).textContent];
  }));
  await page.click('#degrees');

  // 5. An unreachable marker: from home, pull the x arrow ~0.7 m (in pixels at the marker's
  // depth) along its screen direction; the page shows the best available pose and says so.
  await click(page, 'home', atHome);
  {
    const [m, h, s] = await page.evaluate(() => {
      const A = window.armlab, i = A.welcome.frames.findIndex((f) => f.name === A.state.marker.body);
      return [A.projectFrame(i), A.handlePoint('t', 0), A.handleScale()];
    });
    const v = [h[0] - m[0], h[1] - m[1]], len = Math.hypot(v[0], v[1]);
    const px = Math.min((0.7 * len) / (0.6 * s), 450);
    out.unreachable = await drag('t', 0, (v[0] / len) * px, (v[1] / len) * px, 30);
  }

  // 6. Stored configurations through the buttons, exported as the JSON file the page downloads.
  await click(page, 'home', atHome);
  await click(page, 'store-add', (b) => window.armlab.state.stored.length === b.stored.length + 1);
  await setSlider(page, 1, 20);
  await setSlider(page, 2, -15);
  await click(page, 'store-add', (b) => window.armlab.state.stored.length === b.stored.length + 1);
  await page.fill('#store-dt', '2');
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 5000 }), page.click('#store-export')]);
  out.exportName = download.suggestedFilename();
  out.exported = readFileSync(await download.path(), 'utf8');
  out.stored = await page.evaluate(() => window.armlab.state.stored);

  // 7. Right-click a body to put the marker on it: the first frame origin (link1..) whose
  // pixel picks a body other than the marker's.
  {
    const cand = await page.evaluate(() => {
      const A = window.armlab;
      for (let i = 1; i < A.welcome.frames.length; i++) {
        const [x, y] = A.projectFrame(i), id = A.pickAt(x, y);
        if (id >= 2 && id < 100 && A.welcome.frames[id - 1].name !== A.state.marker.body) return { x, y, body: A.welcome.frames[id - 1].name };
      }
      return null;
    });
    out.rightClick = { candidate: cand };
    if (cand) {
      // Hovering names the body.
      await page.mouse.move(box.x + cand.x, box.y + cand.y);
      await page.waitForFunction(() => !document.getElementById('tip').hidden, null, { timeout: 5000 });
      out.rightClick.tip = await page.evaluate(() => document.getElementById('tip').textContent);
      await page.mouse.click(box.x + cand.x, box.y + cand.y, { button: 'right' });
      await page.waitForFunction((b) => window.armlab.state.marker.body === b, cand.body, { timeout: 5000 });
      out.rightClick.marker = await page.evaluate(() => window.armlab.state.marker);
      out.rightClick.q = await page.evaluate(() => window.armlab.state.q);
    }
  }

  // 8. A second page at once: told it is busy; the first keeps working.
  {
    const second = await browser.newPage({ viewport: { width: 800, height: 600 } });
    await second.goto(cfg.main);
    await second.waitForFunction(() => !document.getElementById('banner').hidden, null, { timeout: 5000 });
    out.secondPage = await second.evaluate(() => ({ banner: document.getElementById('banner').textContent, errors: window.armlab.errors }));
    await setSlider(page, 0, 15);
    out.firstAfterSecond = await page.evaluate(() => window.armlab.state.q);
    await second.close();
  }
  out.errors = await page.evaluate(() => window.armlab.errors);
  await page.close();

  // 9. A simulated arm without --allow-motion: no jog or move buttons; their requests (sent
  // by clicking the hidden buttons) are refused; then the arm dies mid-session.
  {
    const p = await open(cfg.noMotion);
    await connected(p);
    const r = {};
    r.shown = await p.evaluate(() => ({
      motion: Array.from(document.querySelectorAll('.motion'), (e) => e.offsetParent !== null),
      stop: document.getElementById('backend-stop').offsetParent !== null,
      desc: document.getElementById('backend-desc').textContent,
    }));
    await p.evaluate(() => { document.querySelector('#jog button').click(); document.getElementById('backend-move').click(); });
    await p.waitForFunction(() => window.armlab.errors.length >= 2, null, { timeout: 5000 });
    await p.waitForTimeout(500);
    r.errors = await p.evaluate(() => window.armlab.errors);
    r.measured = await p.evaluate(() => window.armlab.backend.measured_q);
    await ask('kill-backend');
    await p.waitForFunction(() => !window.armlab.backend.connected, null, { timeout: 10000 });
    r.dead = await p.evaluate(() => ({
      q: document.getElementById('backend-q').textContent,
      error: document.getElementById('backend-error').textContent,
      log: window.armlab.log(),
    }));
    // The page still works against the server.
    await setSlider(p, 0, 10);
    r.servedAfter = await p.evaluate(() => window.armlab.state.q);
    out.noMotion = r;
    await p.close();
  }

  // 10. With --allow-motion: the buttons are there, jog + on joint 1, then "Move arm here".
  {
    const p = await open(cfg.motion);
    await connected(p);
    const r = {};
    r.shown = await p.evaluate(() => Array.from(document.querySelectorAll('.motion'), (e) => e.offsetParent !== null));
    r.start = await p.evaluate(() => window.armlab.backend.measured_q);
    // A motion is tried up to 3 times: on this shared, loaded machine the driver may lose a
    // reply (its 100 ms answer timeout) and stop; the page then shows why (kept in r.stops).
    r.stops = [];
    // there(b, kind, a): jog moved joint 1 forward past a + 0.02, or move reached a.
    const there = (b, kind, a) => b.measured_q && (kind === 'jog' ? b.measured_q[0] > a + 0.02 : b.measured_q.every((v, k) => Math.abs(v - a[k]) < 5e-3));
    const until = async (press, kind, arg) => {
      for (let k = 0; k < 3; k++) {
        const e0 = await p.evaluate(() => window.armlab.backend.last_error);
        await press();
        await p.waitForFunction(([kind, a, e0]) => {
          const b = window.armlab.backend; // the page's CSP forbids eval: \`there\` again
          const ok = b.measured_q && (kind === 'jog' ? b.measured_q[0] > a + 0.02 : b.measured_q.every((v, k) => Math.abs(v - a[k]) < 5e-3));
          return !b.moving && (ok || (b.last_error && b.last_error !== e0));
        }, [kind, arg, e0], { timeout: 15000 });
        const b = await p.evaluate(() => window.armlab.backend);
        if (there(b, kind, arg)) return;
        r.stops.push(b.last_error);
        await connected(p);
      }
      throw new Error('the arm did not get there: ' + JSON.stringify(r.stops));
    };
    await until(() => p.locator('#jog button').nth(1).click(), 'jog', r.start[0]); // joint1 '+'
    r.afterJog = await p.evaluate(() => window.armlab.backend.measured_q);
    await setSlider(p, 1, 10);
    r.target = await p.evaluate(() => window.armlab.state.q);
    await until(() => p.click('#backend-move'), 'move', r.target);
    r.afterMove = await p.evaluate(() => window.armlab.backend.measured_q);
    r.errors = await p.evaluate(() => window.armlab.errors);
    out.motion = r;
    await p.close();
  }
  out.logs = logs;
} finally {
  await browser.close();
}
console.log(JSON.stringify(out));
process.exit(0);
