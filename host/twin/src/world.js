// The plan in the scene: a mesh per block, feeds, one articulated robot per program, and the
// state of all of them at a moment (playback) or at each robot's reported progress (live).

import * as THREE from 'three';
import { blockCentre, blockMesh, feedMesh, voxelMesh } from './blocks.js';
import { RobotView, playbackPose } from './robots.js';

export class World {
  constructor(view, model) {
    this.view = view;
    this.model = model;
    this.plan = null;
    this.blockMeshes = new Map();
    this.robotViews = new Map();
    this.showStairs = true;
    this.showVoxels = false;
  }

  load(plan) {
    const L = this.view.layers;
    for (const name of ['blocks', 'feeds', 'robots', 'ghosts', 'markers', 'voxels']) L[name].clear();
    this.plan = plan;
    this.blockMeshes.clear();
    this.robotViews.clear();
    const { origin, pitch } = plan;
    for (const b of plan.blocks) {
      const m = blockMesh(b, pitch);
      m.position.set(...blockCentre(b, origin, pitch));
      L.blocks.add(m);
      this.blockMeshes.set(b.id, m);
    }
    for (const f of plan.feeds) L.feeds.add(feedMesh(f, origin, pitch));
    plan.robots.forEach((r, n) => {
      const rv = new RobotView(r.id, this.model, n);
      L.robots.add(rv.group);
      this.robotViews.set(r.id, rv);
    });
    if (plan.voxels.length) L.voxels.add(voxelMesh(plan.voxels, origin, pitch));
    L.voxels.visible = this.showVoxels;
    const { lo, hi } = this.bounds();
    this.view.setFloor(origin, pitch, lo, hi);
    this.view.fit(plan.vertexMm([lo[0], lo[1], 0]), plan.vertexMm([hi[0], hi[1], Math.max(hi[2], 3)]));
  }

  // Extent of everything in voxel units: structure, feeds and robot start poses.
  bounds() {
    const p = this.plan;
    const lo = [0, 0, 0], hi = [Math.max(1, p.shape[0]), Math.max(1, p.shape[1]), Math.max(1, p.shape[2])];
    const take = (v) => { for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], v[i]); hi[i] = Math.max(hi[i], v[i] + 1); } };
    for (const b of p.blocks) { take(b.origin); take(b.origin.map((o, i) => o + b.extent[i] - 1)); }
    for (const f of p.feeds) take(f.cell);
    for (const r of p.robots) { take(r.start.a); take(r.start.b); }
    return { lo, hi };
  }

  // Blocks and robots at playback time t.
  showAt(t) {
    const plan = this.plan;
    if (!plan) return;
    const finished = t >= plan.duration - 1e-9;
    const states = plan.blockStates(plan.progressAt(t), finished);
    const poses = new Map(plan.robots.map((r) => [r.id, playbackPose(plan, this.model, r, t)]));
    this.apply(states, poses);
    return poses;
  }

  // Draw robots from poses {anchored, sole, theta, joints} and blocks from their states.
  apply(states, poses) {
    const held = new Map();
    for (const [id, s] of states) {
      if (s.where === 'carried') held.set(`${s.robot}/${s.carrier}`, id);
    }
    for (const [id, rv] of this.robotViews) {
      const pose = poses.get(id);
      if (!pose) continue;
      const closed = rv.carriers.map((_, k) => held.has(`${id}/${k + 1}`));
      rv.setJoints(pose.anchored, pose.sole, pose.theta, pose.joints, closed);
      rv.group.userData.stepId = pose.stepId;
      rv.group.userData.stepKind = pose.kind;
    }
    const { origin, pitch } = this.plan;
    for (const [id, s] of states) {
      const mesh = this.blockMeshes.get(id);
      const block = this.plan.blockById.get(id);
      mesh.userData.where = s.where;
      if (s.where === 'placed') {
        mesh.visible = block.role !== 'stair' || this.showStairs;
        mesh.position.set(...blockCentre(block, origin, pitch));
        mesh.quaternion.identity();
      } else if (s.where === 'carried') {
        const rv = this.robotViews.get(s.robot);
        const frame = rv?.carrierFrames[s.carrier - 1];
        mesh.visible = !!frame;
        if (frame) {
          const half = mesh.userData.size;
          const p = frame.position.clone().addScaledVector(frame.side, Math.min(half[0], half[1]) / 2);
          mesh.position.copy(p).add(new THREE.Vector3(0, 0, -half[2] / 2));
        }
      } else {
        mesh.visible = false;
      }
    }
  }

  setStairsVisible(on) {
    this.showStairs = on;
    for (const m of this.blockMeshes.values()) {
      if (m.userData.role === 'stair' && m.userData.where === 'placed') m.visible = on;
    }
  }

  setVoxelsVisible(on) {
    this.showVoxels = on;
    this.view.layers.voxels.visible = on;
  }

  // A summary of the scene graph, for the tests and the status line.
  summary() {
    const blocks = [...this.blockMeshes.values()];
    const vis = (f) => blocks.filter((m) => m.visible && f(m.userData)).length;
    const robots = [...this.robotViews.values()].map((rv) => ({
      id: rv.id,
      joints: rv.group.userData.joints,
      anchored: rv.group.userData.anchored,
      soles: rv.group.userData.soles,
      stepId: rv.group.userData.stepId ?? 0,
      parts: rv.group.children.length,
      carriers: rv.carriers.length,
    }));
    return {
      blocks: blocks.length,
      placed: vis((u) => u.where === 'placed' && u.role === 'structure'),
      stairsPlaced: vis((u) => u.where === 'placed' && u.role === 'stair'),
      carried: vis((u) => u.where === 'carried'),
      waiting: blocks.filter((m) => m.userData.where === 'waiting').length,
      structureBlocks: blocks.filter((m) => m.userData.role === 'structure').length,
      stairBlocks: blocks.filter((m) => m.userData.role === 'stair').length,
      feeds: this.view.layers.feeds.children.length,
      robots,
      grid: this.view.layers.floor.getObjectByName('grid')?.userData.pitch ?? 0,
    };
  }
}
