// Live mode against the REAL software robot: milabot-sim (the master, joint and gripper cores on
// simulated hardware, docs/sim.md) on a free localhost port with a generated key, `milabot twin`
// pointed at it, a short job (a 2x2x2 box, one robot, 17 steps) started from the page. The page must draw exactly the joints the robot
// streams, see every step finish in order, put the robot's feet where the simulated world has them
// (paused mid-job and at the end) and show the built box. Skipped only when milabot-sim is not built.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { findSim, launch, makeSimPlan, openTwin, screenshot, simWorld, startSim, startTwin, tmpdir, writeKey } from './helpers.js';

const SIM = findSim();
const skip = SIM ? false : 'milabot-sim is not built (cmake --build build --target milabot-sim; MILABOT_BUILD_DIR names the build directory)';
let sim, twin, browser, page, errors, plan;

before(async () => {
  if (!SIM) return;
  const dir = tmpdir();
  const key = writeKey(dir);
  plan = makeSimPlan(dir, '2x2x2');
  sim = await startSim(SIM, plan.world, key, ['--speed', '6', '--telemetry-ms', '200']);
  twin = await startTwin([plan.plan, '--robot', sim.robots[0].url, '--key-file', key]);
  browser = await launch();
  ({ page, errors } = await openTwin(browser.context, twin.url));
});

after(async () => {
  await browser?.close();
  twin?.stop();
  sim?.stop();
});

// The page's drawing against the robot's last report: the drawn joints and the reported ones, the
// drawn soles (mm, plan frame) and the step the page thinks is done.
const snapshot = () => page.evaluate(() => {
  const s = window.twin.live.state('r1');
  const rv = window.twin.world.robotViews.get('r1');
  return {
    reported: (s.telemetry?.joints ?? []).map((j) => j.positionRad ?? 0),
    drawn: rv.group.userData.joints,
    soles: rv.group.userData.soles,
    mode: s.mode, stepId: s.stepId, lastDone: s.lastDone, done: s.done ?? [], deviation: s.deviation,
    planned: window.twin.world.plan.robots[0].segments.map((g) => g.step.id),
  };
});

// The simulated world's feet (metres from lattice vertex 0) in the plan's frame (mm).
async function simFeet() {
  const w = await simWorld(sim.robots[0].url);
  const origin = await page.evaluate(() => window.twin.world.plan.vertexMm([0, 0, 0]));
  return w.robots[0].feet.map((f) => f.sole_m.map((v, n) => v * 1000 + origin[n]));
}

function assertFeetMatch(soles, feet, when) {
  for (const [n, f] of ['A', 'B'].entries()) {
    const d = Math.hypot(...soles[f].map((v, k) => v - feet[n][k]));
    assert.ok(d < 12, `${when}: drawn foot ${f} ${soles[f].map(Math.round)} is ${d.toFixed(1)} mm from the sim's ${feet[n].map(Math.round)}`);
  }
}

// The robot drops a finished job one interpreter tick after the last STEP_DONE; the job runner
// used to hang up inside that gap and the master then held the finished job (HOLDING, never idle).
// The runner now stays until the robot reports the job over (docs/twin.md, "Live mode").
test('the page follows milabot-sim through a job started from the page', { skip, timeout: 180000 }, async () => {
  await page.click('#mode-tabs button[data-mode="live"]');
  await page.waitForFunction(() => window.twin.live.state('r1').frames > 0, null, { timeout: 15000 });
  await page.click('#live-start');
  let compared = 0, paused = false;
  const poses = new Set();
  const deadline = Date.now() + 90000;
  for (;;) {
    const s = await snapshot();
    if (s.reported.length === 5 && s.drawn) {
      // what is drawn is what the robot reported, joint by joint
      s.reported.forEach((q, n) => assert.ok(Math.abs(q - s.drawn[n]) < 1e-5, `joint ${n}: drawn ${s.drawn[n]}, reported ${q}`));
      compared++;
      poses.add(s.reported.map((q) => q.toFixed(3)).join(','));
    }
    // pause early (once step 2, a pick, runs): on a loaded machine the sim lags and then catches up
    // in bursts, and a pause meant for a late step can arrive after the job ended
    if (!paused && (s.stepId >= 2 || s.lastDone >= 2)) {
      await page.click('#live-pause');
      await page.waitForFunction(() => window.twin.live.state('r1').mode === 'paused', null, { timeout: 20000 }).catch(async (e) => {
        throw new Error(`${e.message}: ${JSON.stringify(await snapshot())}; message: ${await page.textContent('#message')}`);
      });
      // PAUSED comes at once; the robot finishes its step, then holds with both feet gripping
      for (let w = await simWorld(sim.robots[0].url); w.robots[0].step_id !== 0 || !w.robots[0].feet.every((f) => f.attached);) {
        assert.ok(Date.now() < deadline, `the robot never held: ${JSON.stringify(w.robots[0])}`);
        await new Promise((r) => setTimeout(r, 100));
        w = await simWorld(sim.robots[0].url);
      }
      await new Promise((r) => setTimeout(r, 400)); // a telemetry frame of the held pose
      const held = await snapshot();
      assertFeetMatch(held.soles, await simFeet(), `paused after step ${held.lastDone}`);
      assert.ok(held.deviation < 10, `paused: ${held.deviation} mm from the planned pose`);
      await screenshot(page, 'live-sim-paused');
      await page.click('#live-resume');
      paused = true;
    }
    if (s.planned.length && s.lastDone >= s.planned.at(-1)) break;
    assert.ok(Date.now() < deadline, `job did not finish: last done ${s.lastDone} of ${s.planned.at(-1)}`);
    await new Promise((r) => setTimeout(r, 150));
  }
  // how many frames the loop sees depends on the machine's load; the drawing must have followed
  // the robot through several distinct poses
  assert.ok(paused && compared >= 5 && poses.size >= 3, `compared ${compared} frames, ${poses.size} poses`);
  // the runner hangs up only once the robot reported the job over: idle comes with the last frames
  await page.waitForFunction(() => window.twin.live.state('r1').mode === 'idle', null, { timeout: 10000 }).catch(async (e) => {
    throw new Error(`${e.message}: the robot never showed idle after the job: ${JSON.stringify(await snapshot())} ${JSON.stringify((await simWorld(sim.robots[0].url)).robots[0])}`);
  });
  await new Promise((r) => setTimeout(r, 400));
  const end = await snapshot();
  // every step's STEP_DONE reached the page, once and in program order
  assert.deepEqual(end.done, end.planned);
  assertFeetMatch(end.soles, await simFeet(), 'at the end');
  assert.ok(end.deviation < 10, `at the end: ${end.deviation} mm from the planned pose`);
  const scene = await page.evaluate(() => window.twin.summary());
  assert.equal(scene.placed, scene.structureBlocks);
  const w = await simWorld(sim.robots[0].url);
  assert.equal(w.blocks.filter((b) => b.as_commanded).length, w.blocks.length, JSON.stringify(w.blocks));
  const shot = await screenshot(page, 'live-sim-end');
  assert.ok(shot.differ > 0.05, JSON.stringify(shot));
  assert.deepEqual(errors, []);
});
