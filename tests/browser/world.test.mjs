// Playwright tests of the world view (web/world.js over crates/web's WorldView) on the release
// build: it renders, areas drag, keys drive the agent to the task, specs edit, and the camera
// image has the same bytes as natively.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import { SHOW_MS, colours, decodePng, dragArea, launch, openPage, setTask } from './harness.mjs';

/** The key path crates/web's native tests replay too. */
const FIXTURE = JSON.parse(
  readFileSync(new URL('./fixtures/nav-left-path.json', import.meta.url), 'utf8'),
);

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** Resets the world with `seed`. */
async function resetWith(page, seed) {
  await page.getByTestId('world-seed').fill(String(seed));
  await page.getByTestId('world-reset').click();
  await page.waitForFunction((s) => window.siamsWorld.state().seed === s && window.siamsWorld.state().steps === 0, seed);
}

/** Presses the fixture's keys on the focused map; returns the world's status afterwards. */
async function driveFixture(page) {
  await page.getByTestId('world-map').focus();
  for (const key of FIXTURE.keys) await page.keyboard.press(key);
  return page.evaluate(() => window.siamsWorld.state());
}

test('the world renders its map and the agent camera', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F(reach_redbox & F check_letter_left)');
  assert.equal(await page.getByTestId('world-scenario').inputValue(), 'nav1');
  assert.ok((await colours(page, 'world-map')) > 8, 'the map shows the room, boxes and areas');
  assert.ok((await colours(page, 'world-camera')) > 3, 'the camera shows the room');
  assert.equal(await page.getByTestId('world-next').textContent(), 'reach_redbox');
  assert.equal(await page.getByTestId('spec-row').count(), 4);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the camera image has the same bytes as the native renderer', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F reach_bluebox');
  await resetWith(page, FIXTURE.camera.seed);
  assert.equal(await page.evaluate(() => window.siamsWorld.cameraChecksum()), FIXTURE.camera.checksum);
  assert.deepEqual(errors, []);
  await page.close();
});

test('where each letter is checked the camera shows its sign, with the native bytes', async () => {
  // Regression: the signs were culled as back faces and the camera never showed a letter.
  const { page, errors } = await openPage(browser);
  await setTask(page, FIXTURE.formula);
  await resetWith(page, FIXTURE.seed);
  const left = await driveFixture(page);
  assert.equal(left.status, 'true');
  assert.equal(await page.evaluate(() => window.siamsWorld.cameraChecksum()), FIXTURE.letter_cameras.left.checksum);
  const right = FIXTURE.letter_cameras.right;
  await setTask(page, right.formula);
  await resetWith(page, right.seed);
  await page.evaluate(() => {
    const autopilot = document.querySelector('[data-testid="world-autopilot"]');
    for (let i = 0; i < 400 && !window.siamsWorld.state().done; i += 1) autopilot.click();
  });
  assert.equal((await page.evaluate(() => window.siamsWorld.state())).status, 'true');
  assert.equal(await page.evaluate(() => window.siamsWorld.cameraChecksum()), right.checksum);
  assert.deepEqual(errors, []);
  await page.close();
});

test('dragging a detectable area changes its spec values', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, FIXTURE.formula);
  const d = page.getByTestId('spec-check_letter_left-d');
  const theta = page.getByTestId('spec-check_letter_left-theta_deg');
  assert.equal(Number(await d.inputValue()), 2.5);
  assert.equal(Number(await theta.inputValue()), 0);
  await dragArea(page, 'check_letter_left', FIXTURE.drag_to);
  // From the letter at (0, 5) to drag_to: d = |v|, θ = atan2(v_y, v_x) from the normal +x.
  const [vx, vy] = [FIXTURE.drag_to[0], FIXTURE.drag_to[1] - 5];
  const expectedD = Math.hypot(vx, vy);
  const expectedTheta = (Math.atan2(vy, vx) * 180) / Math.PI;
  assert.ok(Math.abs(Number(await d.inputValue()) - expectedD) < 0.1, await d.inputValue());
  assert.ok(Math.abs(Number(await theta.inputValue()) - expectedTheta) < 2, await theta.inputValue());
  // Dragged past the paper's range, θ stops at 60°.
  await dragArea(page, 'check_letter_left', [0.5, 9.5]);
  assert.equal(Number(await theta.inputValue()), 60);
  assert.deepEqual(errors, []);
  await page.close();
});

test('driving by keys satisfies the task under the default spec, and not once the area moved', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, FIXTURE.formula);
  await resetWith(page, FIXTURE.seed);
  let state = await driveFixture(page);
  assert.equal(state.status, 'true');
  assert.equal(state.steps, FIXTURE.keys.length);
  const outcome = page.getByTestId('world-outcome');
  assert.equal(await outcome.isVisible(), true);
  assert.match(await outcome.textContent(), /Success/);
  assert.equal(await page.getByTestId('world-status').getAttribute('data-status'), 'true');
  assert.match(await page.getByTestId('world-return').textContent(), /^0\.8\d$/);

  await dragArea(page, 'check_letter_left', FIXTURE.drag_to);
  await resetWith(page, FIXTURE.seed);
  state = await driveFixture(page);
  assert.notEqual(state.status, 'true');
  assert.equal(await outcome.isVisible(), false);
  assert.deepEqual(errors, []);
  await page.close();
});

test('spec fields apply edits and refuse bad values with a message', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, FIXTURE.formula);
  const d = page.getByTestId('spec-check_letter_right-d');
  await d.fill('3.5');
  await d.press('Enter');
  await page.waitForFunction(() => window.siamsWorld.state().areas
    .find((a) => a.proposition === 'check_letter_right').spec.d === 3.5);
  await d.fill('9');
  await d.press('Enter');
  const error = page.getByTestId('world-error');
  await error.waitFor({ state: 'visible', timeout: SHOW_MS });
  assert.match(await error.textContent(), /d = 9 is outside \[1, 4\]/);
  await page.getByTestId('world-map').focus();
  assert.equal(Number(await d.inputValue()), 3.5, 'the refused value is not kept');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a formula of another world switches the scenario; WASD moves the arm', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F(read_meter & F check_rust_valve)');
  assert.equal(await page.getByTestId('world-scenario').inputValue(), 'arm');
  // The training panel follows the world's scenario until a run starts.
  assert.equal(await page.getByTestId('train-scenario').inputValue(), 'arm');
  const before = await page.evaluate(() => window.siamsWorld.state().agent);
  await page.getByTestId('world-map').focus();
  await page.keyboard.press('w');
  await page.keyboard.press('q');
  const after = await page.evaluate(() => window.siamsWorld.state().agent);
  assert.ok(Math.abs(after[1] - before[1] - 0.02) < 1e-5);
  assert.ok(Math.abs(after[2] - before[2] - 0.02) < 1e-5);
  assert.equal(await page.getByTestId('world-steps').textContent(), '2 / 500');
  // Arrow keys mean nothing to the arm and step nothing.
  await page.keyboard.press('ArrowUp');
  assert.equal(await page.getByTestId('world-steps').textContent(), '2 / 500');
  await page.getByTestId('arm-view-backend').filter({ hasText: /^(webgpu|webgl2|unavailable.*)$/ })
    .waitFor({ timeout: 30_000 });
  assert.deepEqual(errors, []);
  await page.close();
});

/** How many distinct colours a PNG screenshot shows. */
function distinctColours(png) {
  const { pixels, channels } = decodePng(png);
  const seen = new Set();
  for (let i = 0; i < pixels.length; i += channels) {
    seen.add((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
  }
  return seen.size;
}

test('the arm 3D view draws (WebGL2 here) and dragging a sphere changes its cone spec', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F(read_meter & F check_rust_valve)');
  const canvas = page.getByTestId('arm-view');
  await page.getByTestId('arm-view-backend').filter({ hasText: /^webgl2$/ }).waitFor({ timeout: 30_000 });
  await canvas.scrollIntoViewIfNeeded();
  await page.waitForTimeout(300);
  assert.ok(distinctColours(await canvas.screenshot()) > 20, 'the 3D view shows the scene');

  // Find the meter's sphere on screen with the view's own picking, then drag it sideways.
  const box = await canvas.boundingBox();
  const hit = await page.evaluate(([w, h]) => {
    for (let y = 4; y < h; y += 6) {
      for (let x = 4; x < w; x += 6) {
        if (window.siamsWorld.pickArm(x, y) === 'read_meter') return [x, y];
      }
    }
    return null;
  }, [box.width, box.height]);
  assert.ok(hit, 'the read_meter sphere is on screen');
  const spec = () => page.evaluate(() => window.siamsWorld.state().areas
    .find((a) => a.proposition === 'read_meter').spec);
  const before = await spec();
  await page.mouse.move(box.x + hit[0], box.y + hit[1]);
  await page.mouse.down();
  await page.mouse.move(box.x + hit[0] + 30, box.y + hit[1] + 10, { steps: 5 });
  await page.mouse.up();
  const after = await spec();
  assert.equal(after.kind, 'cone');
  assert.equal(after.d, before.d, 'a plain drag keeps d');
  assert.ok(after.theta_deg !== before.theta_deg || after.r_c !== before.r_c, JSON.stringify(after));
  const field = page.getByTestId('spec-read_meter-theta_deg');
  assert.ok(Math.abs(Number(await field.inputValue()) - after.theta_deg) < 0.01);
  assert.deepEqual(errors, []);
  await page.close();
});
