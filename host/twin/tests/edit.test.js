// A plan from the real planner (`milabot plan --box 4x4x4 --robots 2`) plays to its end; in Edit
// a click on the floor adds a voxel, robots and feeds are placed, the setup is saved through the
// relay, and Re-plan runs `milabot plan` on it and shows the new plan.

import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { PYTHON, launch, openTwin, screenshot, startTwin, tmpdir } from './helpers.js';

let dir, twin, browser, page, errors;

before(async () => {
  dir = tmpdir();
  const plan = path.join(dir, 'box.json');
  const r = spawnSync(PYTHON, ['-m', 'milabot.cli', 'plan', '--box', '4x4x4', '--robots', '2', '-o', plan], { encoding: 'utf8' });
  assert.equal(r.status, 0, r.stderr);
  twin = await startTwin([plan, '--workdir', dir]);
  browser = await launch();
  ({ page, errors } = await openTwin(browser.context, twin.url));
});

after(async () => {
  await browser?.close();
  twin?.stop();
});

test('the planner\'s 4x4x4 plan plays to the end with every block placed', async () => {
  const placements = await page.evaluate(() => window.twin.world.plan.metrics.placements);
  assert.equal(placements, 4);
  await page.evaluate(() => { window.twin.timeline.setSpeed(100); window.twin.timeline.play(); });
  await page.waitForFunction(() => window.twin.timeline.ended, null, { timeout: 20000 });
  const s = await page.evaluate(() => window.twin.summary());
  assert.equal(s.placed, 4);
  assert.equal(s.stairsPlaced, 0);
  assert.equal(s.robots.length, 2);
  await screenshot(page, 'box-end');
  assert.deepEqual(errors, []);
});

test('editing: a click adds a voxel, robots and feeds are placed, the setup is saved', async () => {
  await page.click('#mode-tabs button[data-mode="edit"]');
  const before = await page.evaluate(() => window.twin.editor.voxels.size);
  assert.equal(before, 64);
  // click the middle of floor cell (20, 14): outside the cube
  const at = await page.evaluate(() => {
    const { editor, view } = window.twin;
    const v = new view.camera.position.constructor(
      editor.origin[0] + 20.5 * editor.pitch, editor.origin[1] + 14.5 * editor.pitch, editor.origin[2]).project(view.camera);
    const r = view.renderer.domElement.getBoundingClientRect();
    return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
  });
  await page.mouse.click(at[0], at[1]);
  const added = await page.evaluate(() => [window.twin.editor.voxels.size, window.twin.editor.voxels.has('20,14,0')]);
  assert.deepEqual(added, [65, true]);
  const floating = await page.evaluate(() => { try { window.twin.editor.addVoxel([3, 3, 9]); return 'added'; } catch (e) { return e.message; } });
  assert.match(floating, /would float/);
  await page.evaluate(() => {
    const e = window.twin.editor;
    e.addFeed([4, 4, 0]);
    e.addRobot([5, 5, 0], 1);
  });
  await page.fill('#setup-name', 'my-setup.json');
  await page.click('#save-setup');
  await page.waitForFunction(() => document.getElementById('message').textContent === 'saved my-setup.json');
  const setup = JSON.parse(fs.readFileSync(path.join(dir, 'my-setup.json'), 'utf8'));
  assert.equal(setup.version, 1);
  assert.equal(setup.robots.length, 3);
  assert.equal(setup.feeds.length, 3);
  assert.equal(setup.structure.voxels.length, 65 * 3);
  assert.equal(setup.robots[2].start.footA.x, 5);
  assert.equal(setup.robots[2].start.footB.y, 7);
  assert.equal(setup.carry, 2);
  await screenshot(page, 'edit');
  // the saved setup is a milabot.v1.Plan: protobuf's own parser reads it
  const r = spawnSync(PYTHON, ['-c', 'import sys; from milabot.structure import load_proto_json; from milabot.proto import plan_pb2; '
    + 'p = load_proto_json(sys.argv[1], plan_pb2.Plan()); print(len(p.robots), len(p.structure.voxels))', path.join(dir, 'my-setup.json')], { encoding: 'utf8' });
  assert.equal(r.stdout.trim(), `3 ${65 * 3}`, r.stderr);
});

test('re-plan runs the planner on the edited setup and shows the new plan', async () => {
  await page.evaluate(() => {
    const e = window.twin.editor;
    e.robots.pop();
    e.feeds.pop();
    e.removeVoxel([20, 14, 0]);
    e.draw();
  });
  await page.click('#replan');
  await page.waitForFunction(() => /^re-planned|re-plan failed/.test(document.getElementById('message').textContent), null, { timeout: 60000 });
  const message = await page.textContent('#message');
  assert.match(message, /^re-planned: 4 placements/);
  await page.click('#mode-tabs button[data-mode="plan"]');
  const s = await page.evaluate(() => window.twin.summary());
  assert.equal(s.structureBlocks, 4);
  assert.equal(s.robots.length, 2);
  assert.ok(s.duration > 0);
  assert.deepEqual(errors, []);
});
