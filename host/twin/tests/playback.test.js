// The page loads a bench-like plan with no console errors, renders blocks, feeds and robots,
// plays to the end at speed and shows the final structure (stairs removed).

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launch, makePlan, openTwin, screenshot, startTwin, tmpdir } from './helpers.js';

let twin, browser, page, errors;

before(async () => {
  const plan = makePlan(tmpdir());
  twin = await startTwin([plan]);
  browser = await launch();
  ({ page, errors } = await openTwin(browser.context, twin.url));
});

after(async () => {
  await browser?.close();
  twin?.stop();
});

test('the plan loads with no console errors and the scene has blocks, feeds and robots', async () => {
  const s = await page.evaluate(() => window.twin.summary());
  assert.deepEqual(errors, []);
  assert.equal(s.mode, 'plan');
  assert.equal(s.blocks, 6);
  assert.equal(s.structureBlocks, 5);
  assert.equal(s.stairBlocks, 1);
  assert.equal(s.feeds, 2);
  assert.equal(s.grid, 65);
  assert.equal(s.robots.length, 2);
  for (const r of s.robots) {
    assert.equal(r.joints.length, 5);
    assert.equal(r.carriers, 3);
    assert.ok(r.joints.every(Number.isFinite), `joints of ${r.id}: ${r.joints}`);
  }
  // r1 starts with foot A on vertex (7, 1, 0) and foot B on (9, 1, 0): forward kinematics of the
  // joints drawn puts the soles back there
  const r1 = s.robots.find((r) => r.id === 'r1');
  assert.deepEqual(r1.soles.A.map(Math.round), [455, 65, 0]);
  assert.deepEqual(r1.soles.B.map(Math.round), [585, 65, 0]);
  assert.equal(s.placed, 0, 'nothing is built at t = 0');
  const shot = await screenshot(page, 'plan-start');
  assert.ok(shot.differ > 0.05, `the view is blank: ${JSON.stringify(shot)}`);
  assert.ok(shot.colours > 20, `the view has ${shot.colours} colours`);
});

test('the figures and legend show the plan', async () => {
  const figures = await page.$$eval('#figures dd', (dd) => Object.fromEntries(dd.map((d) => [d.dataset.figure, d.textContent])));
  const metrics = await page.evaluate(() => window.twin.world.plan.metrics);
  const m = Math.round(metrics.makespanS);
  assert.equal(figures['build-time'], `${Math.floor(m / 60)}:${String(m % 60).padStart(2, '0')}`);
  assert.match(figures.throughput, /^[\d,]+ mm³\/min$/);
  assert.equal(figures.placements, '5');
  assert.equal(figures.robots, '2');
  const legend = await page.$$eval('#legend li', (li) => li.map((l) => l.textContent));
  assert.ok(legend.includes('4x2x2 × 2'), legend.join('|'));
  assert.ok(legend.includes('stair (temporary) × 1'), legend.join('|'));
  assert.ok(legend.some((l) => l.startsWith('feed')));
});

test('scrubbing shows blocks carried mid-plan and each robot\'s current step', async () => {
  await page.evaluate(() => window.twin.timeline.seek(6));
  const s = await page.evaluate(() => window.twin.summary());
  assert.equal(s.carried, 3, 'r1 carries both seat blocks and the stair at 6 s');
  assert.equal(s.placed, 0);
  await page.waitForFunction(() => document.querySelector('#steps li[data-robot="r1"]')?.textContent.includes('move'));
  const r1 = s.robots.find((r) => r.id === 'r1');
  assert.equal(r1.anchored, 'B', 'r1 swings foot A with foot B anchored');
  await screenshot(page, 'plan-carrying');
});

test('playing runs to the end and shows the final structure', async () => {
  const duration = await page.evaluate(() => {
    window.twin.timeline.seek(0);
    window.twin.timeline.setSpeed(100);
    document.getElementById('play').click();
    return window.twin.timeline.duration;
  });
  assert.ok(duration > 30);
  await page.waitForFunction(() => window.twin.timeline.ended && !window.twin.timeline.playing, null, { timeout: 15000 });
  const s = await page.evaluate(() => window.twin.summary());
  assert.equal(s.placed, 5, 'every structure block is in place');
  assert.equal(s.stairsPlaced, 0, 'the stair is removed at the end');
  assert.equal(s.carried, 0);
  assert.equal(s.waiting, 0);
  const play = await page.$eval('#play', (b) => b.getAttribute('aria-label'));
  assert.equal(play, 'play');
  const shot = await screenshot(page, 'plan-end');
  assert.ok(shot.differ > 0.05, JSON.stringify(shot));
  assert.deepEqual(errors, []);
});
