// A plan file (protobuf JSON of milabot.v1.Plan) turned into what the page draws and plays.
//
// protobuf JSON leaves out default values (0, false, the first enum value), writes enums as
// names and uint64 as strings, so every read here has its default. Times come from the plan's
// schedule when it has one, else from the steps' duration_ms in program order.

import { headingAngle, wrap } from './kinematics.js';
import { blockExtent } from './blocks.js';

const v3 = (v) => [v?.x ?? 0, v?.y ?? 0, v?.z ?? 0];
const footName = (f) => (f === 'FOOT_B' || f === 2 ? 'B' : 'A');

export function actionOf(step) {
  for (const k of ['move', 'grip', 'release', 'pick', 'place', 'stomp', 'waitSync', 'home']) {
    if (k in step) return k;
  }
  return 'none';
}

function poseState(pose, prev) {
  const a = v3(pose?.footA), b = v3(pose?.footB);
  const s = {
    a, b,
    heading: pose?.heading ?? 'HEADING_PLUS_X',
    anchored: footName(pose?.anchored ?? (prev ? (prev.anchored === 'B' ? 'FOOT_B' : 'FOOT_A') : 'FOOT_A')),
  };
  if (prev) {
    s.theta = { ...prev.theta };
  } else {
    const ab = Math.atan2(b[1] - a[1], b[0] - a[0]);
    const same = a[0] === b[0] && a[1] === b[1];
    const t = same ? headingAngle(s.heading) : ab;
    s.theta = { A: t, B: wrap(t + Math.PI) };
  }
  return s;
}

export class Plan {
  constructor(json) {
    if (!json || typeof json !== 'object') throw new Error('a plan is a JSON object');
    this.json = json;
    const st = json.structure ?? {};
    const grid = st.grid ?? {};
    this.pitch = grid.pitchMm ?? 65;
    this.origin = [0, 1, 2].map((i) => (grid.originMm ?? [])[i] ?? 0);
    this.shape = [0, 1, 2].map((i) => (grid.shape ?? [])[i] ?? 0);
    const flat = st.voxels ?? [];
    if (flat.length % 3) throw new Error(`structure.voxels has ${flat.length} numbers, not triples`);
    this.voxels = [];
    for (let n = 0; n < flat.length; n += 3) this.voxels.push([flat[n], flat[n + 1], flat[n + 2]]);
    this.blockTypes = {};
    for (const t of st.blockTypes ?? []) {
      this.blockTypes[t.name] = { sizeX: t.sizeX ?? 1, sizeY: t.sizeY ?? 1, layers: t.layers ?? 1, basePlate: !!t.basePlate };
    }
    this.blocks = (st.blocks ?? []).map((b) => {
      const block = {
        id: b.id ?? 0, type: b.type ?? '1x1', origin: v3(b.origin), rotation: b.rotation ?? 0,
        role: b.role === 'BLOCK_STAIR' || b.role === 1 ? 'stair' : 'structure', overhang: !!b.overhang,
      };
      block.extent = blockExtent(block, this.blockTypes);
      return block;
    });
    this.blockById = new Map(this.blocks.map((b) => [b.id, b]));
    this.feeds = (json.feeds ?? []).map((f) => ({ id: f.id ?? '', cell: v3(f.cell), robots: f.robots ?? [] }));
    this.robotSetups = (json.robots ?? []).map((r) => ({ id: r.id ?? '', start: r.start ?? {}, feed: r.feed ?? '' }));
    this.metrics = json.metrics ?? {};
    this.stairRemoval = json.stairRemovalOrder ?? [];
    this.carry = json.carry ?? 0;
    this._timelines();
  }

  // World position (mm) of lattice vertex / foot position [x, y, z].
  vertexMm(p) { return [this.origin[0] + p[0] * this.pitch, this.origin[1] + p[1] * this.pitch, this.origin[2] + p[2] * this.pitch]; }

  _timelines() {
    const sched = new Map();
    for (const s of this.json.schedule ?? []) sched.set(`${s.robot}/${s.stepId ?? 0}`, s);
    this.robots = [];
    const programs = this.json.programs ?? [];
    for (const setup of this.robotSetups) {
      if (!programs.some((p) => p.robotId === setup.id)) programs.push({ robotId: setup.id, start: setup.start, steps: [] });
    }
    for (const prog of programs) {
      const id = prog.robotId ?? '';
      let pose = poseState(prog.start ?? this.robotSetups.find((r) => r.id === id)?.start);
      const start = pose;
      let clock = 0;
      const segments = [];
      for (const step of prog.steps ?? []) {
        const kind = actionOf(step);
        const s = sched.get(`${id}/${step.id ?? 0}`);
        const t0 = s ? (s.startS ?? 0) : clock;
        const t1 = s ? (s.endS ?? t0) : t0 + (step.durationMs ?? 0) / 1000;
        const before = pose;
        const after = poseState(step.expected ?? null, before);
        if (!step.expected) { after.a = before.a; after.b = before.b; after.heading = before.heading; after.anchored = before.anchored; }
        if (kind === 'release') after.anchored = footName(step.release.foot) === 'A' ? 'B' : 'A';
        if (kind === 'move') {
          const swing = footName(step.move.swingFoot);
          const target = v3(step.move.target);
          if (swing === 'A') after.a = target; else after.b = target;
          const other = swing === 'A' ? after.b : after.a;
          const me = swing === 'A' ? after.a : after.b;
          after.theta[swing] = Math.atan2(other[1] - me[1], other[0] - me[0]);
        }
        segments.push({ t0, t1, step, kind, before, after });
        pose = after;
        clock = t1;
      }
      this.robots.push({ id, start, segments, end: clock, feed: this.robotSetups.find((r) => r.id === id)?.feed ?? '' });
    }
    // block events: which step of which robot picks and places each block
    this.blockSteps = new Map();
    for (const r of this.robots) {
      for (const seg of r.segments) {
        if (seg.kind === 'pick' || seg.kind === 'place') {
          const a = seg.step[seg.kind];
          const e = this.blockSteps.get(a.blockId ?? 0) ?? {};
          e[seg.kind] = { robot: r.id, stepId: seg.step.id ?? 0, carrier: a.carrier ?? 1, t: seg.t1 };
          this.blockSteps.set(a.blockId ?? 0, e);
        }
      }
    }
    this.duration = Math.max(0, ...this.robots.map((r) => r.end), this.metrics.makespanS ?? 0);
  }

  // Last finished step id per robot at time t (the playback's progress).
  progressAt(t) {
    const out = {};
    for (const r of this.robots) {
      let done = 0;
      for (const seg of r.segments) if (seg.t1 <= t + 1e-9) done = seg.step.id ?? 0;
      out[r.id] = done;
    }
    return out;
  }

  // Where each block is, given each robot's last finished step: 'placed', 'carried' or 'waiting'.
  // A block no step moves is part of the scene from the start; stairs in stair_removal_order go
  // away once every robot has finished (`finished`).
  blockStates(progress, finished) {
    const out = new Map();
    const removed = new Set(finished ? this.stairRemoval : []);
    for (const b of this.blocks) {
      const e = this.blockSteps.get(b.id);
      let state = { where: 'placed' };
      if (e) {
        const done = (ev) => ev && (progress[ev.robot] ?? 0) >= ev.stepId;
        if (e.place && done(e.place)) state = { where: 'placed' };
        else if (e.pick && done(e.pick)) state = { where: 'carried', robot: e.pick.robot, carrier: e.pick.carrier };
        else state = { where: 'waiting' };
      }
      if (removed.has(b.id)) state = { where: 'removed' };
      out.set(b.id, state);
    }
    return out;
  }

  // A robot's segment at time t: {seg, u in [0, 1]} (before the first: u = 0 of it; after the last: u = 1).
  segmentAt(robot, t) {
    const segs = robot.segments;
    if (!segs.length) return null;
    for (const seg of segs) {
      if (t < seg.t0) return { seg, u: 0, idle: true };
      if (t <= seg.t1) return { seg, u: seg.t1 > seg.t0 ? (t - seg.t0) / (seg.t1 - seg.t0) : 1 };
    }
    return { seg: segs[segs.length - 1], u: 1 };
  }

  // The step with id `stepId` of robot `id` (with its segment), or null.
  stepOf(id, stepId) {
    const r = this.robots.find((x) => x.id === id);
    return r?.segments.find((s) => (s.step.id ?? 0) === stepId) ?? null;
  }
}
