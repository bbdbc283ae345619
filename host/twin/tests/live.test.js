// Live mode follows two fake robots (host protocol, HMAC handshake, Telemetry) through a short
// job started from the page: robots drawn from reported joints, a realignment marked where it
// happened, the WaitSync released by the relay, every block in place at the end. Pause and
// resume from the page reach the robots.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launch, makePlan, openTwin, screenshot, startFakeRobots, startTwin, tmpdir, writeKey } from './helpers.js';

let robots, twin, browser, page, errors;

before(async () => {
  const dir = tmpdir();
  const key = writeKey(dir);
  // r1's step 6 (its first full step) lands off target once, then realigns
  robots = await startFakeRobots(key, ['r1', 'r2'], ['--speed', '6', '--rate', '20', '--deviate', 'r1:6']);
  twin = await startTwin([makePlan(dir), ...robots.urls.flatMap((u) => ['--robot', u]), '--key-file', key]);
  browser = await launch();
  ({ page, errors } = await openTwin(browser.context, twin.url));
});

after(async () => {
  await browser?.close();
  twin?.stop();
  robots?.stop();
});

const liveRobot = (id) => page.evaluate((rid) => window.twin.live.summary().robots.find((r) => r.id === rid), id);

test('both robots connect through the relay and the page never sees a key', async () => {
  await page.click('#mode-tabs button[data-mode="live"]');
  await page.waitForFunction(() => ['r1', 'r2'].every((id) => window.twin.live.state(id).frames > 0), null, { timeout: 15000 });
  const rows = await page.$$eval('#live-robots tbody tr', (tr) => tr.map((r) => r.dataset.robot));
  assert.deepEqual(rows, ['r1', 'r2']);
  const html = await page.content();
  assert.ok(!/robot\.key|[0-9a-f]{64}/.test(html));
});

test('a job started from the page is mirrored to the end, with the realignment marked', async () => {
  await page.click('#live-start');
  let maxDeviation = 0;
  const lastStep = await page.evaluate(() => Object.fromEntries(window.twin.world.plan.robots.map((r) => [r.id, r.segments.at(-1).step.id])));
  const deadline = Date.now() + 60000;
  for (;;) {
    const s = await page.evaluate(() => ({ live: window.twin.live.summary(), scene: window.twin.summary() }));
    for (const r of s.live.robots) maxDeviation = Math.max(maxDeviation, r.realignDeviation ?? 0);
    if (s.live.robots.every((r) => r.lastDone >= lastStep[r.id])) break;
    assert.ok(Date.now() < deadline, `job did not finish: ${JSON.stringify(s.live.robots)}`);
    if (s.scene.carried === 3 && !(await page.evaluate(() => window.__shot))) {
      await page.evaluate(() => { window.__shot = true; });
      await screenshot(page, 'live-carrying');
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  const live = await page.evaluate(() => window.twin.live.summary());
  const realign = live.markers.filter((m) => m.kind === 'realign');
  assert.equal(realign.length, 1);
  assert.equal(realign[0].label, 'r1/6');
  // the marker sits where the swing foot came down off target (0.4, -0.3 pitch beyond x=5, y=1)
  assert.ok(Math.hypot(realign[0].at[0] - 5.4 * 65, realign[0].at[1] - 0.7 * 65) < 20, JSON.stringify(realign[0].at));
  // it landed (0.4, -0.3) pitches off: 32.5 mm, shown as the pose difference while realigning
  assert.ok(Math.abs(maxDeviation - 32.5) < 3, `pose difference while realigning: ${maxDeviation} mm`);
  assert.ok(live.events.some((e) => e.kind === 'realign' && e.text.includes('r1: realigning #6 move')));
  assert.ok(live.events.some((e) => e.kind === 'sync' && e.text.includes('released')));
  const scene = await page.evaluate(() => window.twin.summary());
  assert.equal(scene.placed, 5);
  assert.equal(scene.stairsPlaced, 0);
  // at rest on the plan's final pose: drawn soles match the expected lattice vertices
  await page.waitForFunction(() => window.twin.live.summary().robots.every((r) => r.deviation < 1 && r.mode === 'idle'));
  const r2 = scene.robots.find((r) => r.id === 'r2');
  assert.deepEqual(r2.soles.B.map(Math.round), [325, 325, 0]);
  const shot = await screenshot(page, 'live-end');
  assert.ok(shot.differ > 0.05, JSON.stringify(shot));
});

// Pause from inside the page the moment r1 reports `STEP_DONE` of the job the page started, so
// the pause lands mid-job however slow the browser is driven (a pause clicked from the test, a
// poll and a round trip later, once landed after r1 had finished its short job).
const armPause = () => page.evaluate(() => { window.__pauseArmed = true; });

test('pause, resume and abort from the page reach the robots', async () => {
  await page.evaluate(() => window.twin.relay.on('step_event', (m) => {
    const s = window.twin.live.state('r1');
    if (window.__pauseArmed && m.robot === 'r1' && m.step_event.kind === 'STEP_DONE' && m.step_event.jobId === s.job) {
      window.__pauseArmed = false;
      document.getElementById('live-pause').click();
    }
  }));
  await armPause();
  await page.click('#live-start');
  await page.waitForFunction(() => ['r1', 'r2'].every((id) => window.twin.live.state(id).mode === 'paused'), null, { timeout: 20000 }).catch(async (e) => {
    throw new Error(`${e.message}; message: ${await page.textContent('#message')}; ${JSON.stringify(await page.evaluate(() => window.twin.live.summary()))}`);
  });
  const held = (await liveRobot('r1')).lastDone;
  await new Promise((r) => setTimeout(r, 800));
  assert.equal((await liveRobot('r1')).lastDone, held, 'no step finishes while paused');
  await armPause(); // the next STEP_DONE after the resume pauses again
  await page.click('#live-resume');
  await page.waitForFunction((h) => window.twin.live.state('r1').lastDone > h && window.twin.live.state('r1').mode === 'paused', held, { timeout: 30000 });
  await page.click('#live-abort');
  await page.waitForFunction(() => window.twin.live.summary().events.some((e) => e.kind === 'fault' && e.text.includes('aborted')), null, { timeout: 10000 });
  assert.notEqual(await page.getAttribute('#message', 'class'), 'error', `a command was refused: ${await page.textContent('#message')}`);
  assert.deepEqual(errors, []);
});
