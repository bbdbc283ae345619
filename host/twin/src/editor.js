// Editing a setup: voxels, robots and feeds placed by hand, saved as a setup file (a
// milabot.v1.Plan with structure voxels, feeds, robots and carry but no programs; docs/twin.md
// "Setup files") and re-planned through the relay, which runs `milabot plan` on it.

import * as THREE from 'three';
import { feedMesh, voxelMesh } from './blocks.js';
import { RobotView, staticPose } from './robots.js';

const key = (v) => `${v[0]},${v[1]},${v[2]}`;
const HEADINGS = ['HEADING_PLUS_X', 'HEADING_PLUS_Y', 'HEADING_MINUS_X', 'HEADING_MINUS_Y'];

export class Editor {
  constructor(view, model, relay, els, notify) {
    this.view = view;
    this.model = model;
    this.relay = relay;
    this.els = els;
    this.notify = notify;
    this.active = false;
    this.pitch = model.pitch_mm;
    this.origin = [0, 0, 0];
    this.voxels = new Map();
    this.feeds = [];
    this.robots = [];
    this.carry = 3;
    this.source = 'milabot twin';
    this.blocks = [];
    this.blockTypes = [];
    this.raycaster = new THREE.Raycaster();
    view.layers.edit.visible = false;
    const canvas = view.renderer.domElement;
    let down = null;
    canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    canvas.addEventListener('pointerup', (e) => {
      if (!this.active || !down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
      this.click(e.clientX, e.clientY);
    });
    els.save.addEventListener('click', () => this.save());
    els.replan.addEventListener('click', () => this.replan());
    els.carry.addEventListener('change', () => { this.carry = Number(els.carry.value); });
  }

  get tool() { return document.querySelector('input[name="tool"]:checked')?.value ?? 'add'; }

  // Start from a plan (its voxels, feeds and robots' start poses) or a structure file.
  fromPlan(plan) {
    this.pitch = plan.pitch;
    this.origin = plan.origin.slice();
    this.voxels = new Map(plan.voxels.map((v) => [key(v), v.slice()]));
    if (!plan.voxels.length) {
      for (const b of plan.blocks) {
        if (b.role !== 'structure') continue;
        for (let i = 0; i < b.extent[0]; i++) for (let j = 0; j < b.extent[1]; j++) for (let k = 0; k < b.extent[2]; k++) {
          const v = [b.origin[0] + i, b.origin[1] + j, b.origin[2] + k];
          this.voxels.set(key(v), v);
        }
      }
    }
    this.feeds = plan.feeds.map((f) => ({ id: f.id, cell: f.cell.slice(), robots: f.robots.slice() }));
    this.robots = plan.robotSetups.map((r) => ({ id: r.id, start: JSON.parse(JSON.stringify(r.start)), feed: r.feed }));
    this.carry = plan.carry || 3;
    this.els.carry.value = String(Math.min(3, Math.max(1, this.carry)));
    this.source = plan.json.structure?.source || 'milabot twin';
    // the plan's blocks go with the setup until a voxel is edited (then the planner re-blocks)
    this.blocks = (plan.json.structure?.blocks ?? []).filter((b) => b.role !== 'BLOCK_STAIR');
    this.blockTypes = plan.json.structure?.blockTypes ?? [];
    this.draw();
  }

  setActive(on) {
    this.active = on;
    this.view.layers.edit.visible = on;
    if (on) this.draw();
  }

  addVoxel(v) {
    if (v.some((x) => x < 0)) throw new Error(`voxel ${key(v)} is outside the grid (indices start at 0)`);
    if (v[2] > 0 && !this.voxels.has(key([v[0], v[1], v[2] - 1]))) throw new Error(`voxel ${key(v)} would float: nothing under it`);
    this.voxels.set(key(v), v.slice());
    this.blocks = [];
    this.draw();
  }

  removeVoxel(v) {
    if (!this.voxels.delete(key(v))) throw new Error(`no voxel at ${key(v)}`);
    this.blocks = [];
    this.draw();
  }

  addFeed(cell) {
    if (cell.some((x) => x < 0)) throw new Error(`feed cell ${key(cell)} is outside the grid`);
    if (this.voxels.has(key(cell))) throw new Error(`feed cell ${key(cell)} is inside the structure`);
    let n = this.feeds.length + 1;
    while (this.feeds.some((f) => f.id === `feed-${n}`)) n++;
    const feed = { id: `feed-${n}`, cell: cell.slice(), robots: [] };
    this.feeds.push(feed);
    this.draw();
    return feed.id;
  }

  // A robot standing with foot A on lattice vertex `at`, foot B two voxels along `heading`.
  addRobot(at, heading = 0) {
    const d = [[2, 0], [0, 2], [-2, 0], [0, -2]][heading];
    const b = [at[0] + d[0], at[1] + d[1], at[2]];
    if ([...at, ...b].some((x) => x < 0)) throw new Error(`robot at ${key(at)} would stand outside the grid`);
    let n = this.robots.length + 1;
    while (this.robots.some((r) => r.id === `r${n}`)) n++;
    const id = `r${n}`;
    const nearest = this.feeds.slice().sort((p, q) => dist(p.cell, at) - dist(q.cell, at))[0];
    const robot = {
      id,
      start: { footA: { x: at[0], y: at[1], z: at[2] }, footB: { x: b[0], y: b[1], z: b[2] }, heading: HEADINGS[heading], anchored: 'FOOT_A' },
      feed: nearest?.id ?? '',
    };
    this.robots.push(robot);
    this.draw();
    return id;
  }

  click(x, y) {
    const rect = this.view.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - rect.left) / rect.width) * 2 - 1, -((y - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.view.camera);
    const vox = this.view.layers.edit.getObjectByName('edit-voxels');
    const hits = vox ? this.raycaster.intersectObject(vox) : [];
    const p = this.pitch, o = this.origin;
    let cell, above;
    if (hits.length && hits[0].instanceId !== undefined && hits[0].instanceId < vox.count) {
      cell = vox.userData.voxels[hits[0].instanceId];
      const n = hits[0].face.normal;
      above = [cell[0] + Math.round(n.x), cell[1] + Math.round(n.y), cell[2] + Math.round(n.z)];
    } else {
      const floor = new THREE.Plane(new THREE.Vector3(0, 0, 1), -o[2]);
      const at = new THREE.Vector3();
      if (!this.raycaster.ray.intersectPlane(floor, at)) return;
      above = [Math.floor((at.x - o[0]) / p), Math.floor((at.y - o[1]) / p), 0];
      cell = null;
    }
    try {
      const tool = this.tool;
      if (tool === 'add') this.addVoxel(above);
      else if (tool === 'remove') { if (cell) this.removeVoxel(cell); }
      else if (tool === 'feed') this.notify(`placed ${this.addFeed(above)}`);
      else if (tool === 'robot') this.notify(`placed robot ${this.addRobot(above)}`);
    } catch (error) {
      this.notify(error.message, true);
    }
  }

  draw() {
    const L = this.view.layers.edit;
    L.clear();
    const vox = [...this.voxels.values()];
    L.add(voxelMesh(vox, this.origin, this.pitch, { colour: 0x748ffc, opacity: 0.95, name: 'edit-voxels' }));
    for (const f of this.feeds) L.add(feedMesh(f, this.origin, this.pitch));
    const plan = { vertexMm: (v) => v.map((c, i) => this.origin[i] + c * this.pitch) };
    this.robots.forEach((r, n) => {
      const rv = new RobotView(r.id, this.model, n);
      const a = [r.start.footA?.x ?? 0, r.start.footA?.y ?? 0, r.start.footA?.z ?? 0];
      const b = [r.start.footB?.x ?? 0, r.start.footB?.y ?? 0, r.start.footB?.z ?? 0];
      const t = Math.atan2(b[1] - a[1], b[0] - a[0]);
      const pose = { a, b, anchored: r.start.anchored === 'FOOT_B' ? 'B' : 'A', theta: { A: t, B: t + Math.PI } };
      const s = staticPose(plan, this.model, pose);
      rv.setJoints(s.anchored, s.sole, s.theta, s.joints);
      L.add(rv.group);
    });
    this.els.counts.textContent = `${vox.length} voxels · ${this.robots.length} robots · ${this.feeds.length} feeds`;
  }

  // The setup file: milabot.v1.Plan JSON without programs (docs/twin.md).
  setup() {
    const vox = [...this.voxels.values()].sort((a, b) => a[2] - b[2] || a[1] - b[1] || a[0] - b[0]);
    const shape = [0, 1, 2].map((i) => Math.max(1, ...vox.map((v) => v[i] + 1)));
    const feeds = this.feeds.map((f) => ({
      id: f.id,
      cell: { x: f.cell[0], y: f.cell[1], z: f.cell[2] },
      robots: this.robots.filter((r) => r.feed === f.id).map((r) => r.id),
    }));
    return {
      version: 1,
      structure: {
        version: 1, grid: { pitchMm: this.pitch, originMm: this.origin.slice(), shape }, voxels: vox.flat(), source: this.source,
        ...(this.blocks.length ? { blocks: this.blocks, blockTypes: this.blockTypes } : {}),
      },
      feeds,
      robots: this.robots.map((r) => ({ id: r.id, start: r.start, feed: r.feed })),
      carry: this.carry,
      robotModel: this.model.source ?? '',
    };
  }

  save() {
    const name = this.els.name.value.trim() || 'setup.json';
    const text = JSON.stringify(this.setup(), null, 1);
    const a = document.createElement('a');
    a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
    a.download = name;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
    this.relay.send({ type: 'save_setup', name, setup: this.setup() });
  }

  replan() {
    this.notify('re-planning…');
    this.relay.send({ type: 'replan', setup: this.setup() });
  }
}

function dist(a, b) { return Math.abs(a[0] - b[0]) + Math.abs(a[1] - b[1]); }
