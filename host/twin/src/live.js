// Live mode: mirror what robots stream through the relay. Each robot is drawn from its reported
// joint angles (forward kinematics from its reported anchored foot), a translucent ghost shows
// the pose the plan expects, a red line and the Δ column show the difference, and realignments
// and faults leave a marker where they happened. Start, pause, resume, abort and clear-fault go
// to every connected robot through the relay.

import * as THREE from 'three';
import { RobotView, staticPose } from './robots.js';
import { describeStep } from './figures.js';
import { footYaws } from './kinematics.js';

// Steps during which both feet stay on their vertices.
const STILL_STEPS = new Set(['release', 'grip', 'wait_sync']);

const DEVIATION_MM = 10;
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
const footKey = (f) => (f === 'FOOT_B' ? 'B' : 'A');

export class LiveMode {
  constructor(world, relay, els) {
    this.world = world;
    this.relay = relay;
    this.els = els;
    this.robots = new Map();
    this.ghosts = new Map();
    this.events = [];
    this.markers = [];
    this.active = false;
    relay.on('telemetry', (m) => this.telemetry(m.robot, m.telemetry));
    relay.on('step_event', (m) => this.stepEvent(m.robot, m.step_event));
    relay.on('robot', (m) => { this.state(m.id).connected = m.connected; this.state(m.id).error = m.error; this.table(); });
    relay.on('hello', (m) => { for (const r of m.robots ?? []) if (r.id) Object.assign(this.state(r.id), r); this.table(); });
    relay.on('sync_released', (m) => this.log(`sync ${m.token} released for ${m.robots.join(', ')}`, 'sync'));
    relay.on('job_done', (m) => this.log(`${m.robot}: job ${m.job} done (${m.steps} steps)`, 'start'));
    relay.on('job_ended', (m) => this.log(`${m.robot}: job ${m.job} ended: ${m.message}`, 'fault'));
    relay.on('started', (m) => this.newJob(m.jobs) || this.log(`job started: ${Object.entries(m.jobs).map(([r, j]) => `${r} job ${j}`).join(', ')}`, 'start'));
    els.start.addEventListener('click', () => relay.send({ type: 'start' }));
    const cmd = (kind) => () => relay.send({ type: 'command', robot: '*', kind });
    els.pause.addEventListener('click', cmd('pause'));
    els.resume.addEventListener('click', cmd('resume'));
    els.abort.addEventListener('click', cmd('abort'));
    els.clear.addEventListener('click', cmd('clear_fault'));
  }

  state(id) {
    if (!this.robots.has(id)) this.robots.set(id, { id, connected: false, mode: '', stepId: 0, lastDone: 0, deviation: 0, telemetry: null, frames: 0 });
    return this.robots.get(id);
  }

  reset() {
    for (const s of this.robots.values()) { s.lastDone = 0; s.stepId = 0; s.deviation = 0; s.realignDeviation = 0; }
    this.clearMarkers();
    this.events = [];
    this.els.events.innerHTML = '';
  }

  newJob(jobs) {
    for (const [id, job] of Object.entries(jobs)) Object.assign(this.state(id), { job, lastDone: 0, stepId: 0, realignDeviation: 0, done: [] });
    this.clearMarkers();
  }

  clearMarkers() {
    for (const m of this.markers) m.removeFromParent();
    this.markers = [];
    this.world.view.layers.ghosts.clear();
    this.ghosts.clear();
  }

  setActive(on) {
    this.active = on;
    this.world.view.layers.ghosts.visible = on;
    this.world.view.layers.markers.visible = on;
    if (on) this.redraw();
  }

  log(text, kind) {
    this.events.push({ text, kind });
    const li = document.createElement('li');
    li.className = kind;
    li.textContent = text;
    this.els.events.appendChild(li);
    this.els.events.scrollTop = this.els.events.scrollHeight;
  }

  marker(kind, at, label) {
    const colour = kind === 'fault' ? 0xe03131 : 0xf08c00;
    const ring = new THREE.Mesh(new THREE.TorusGeometry(70, 9, 10, 40), new THREE.MeshBasicMaterial({ color: colour }));
    ring.position.set(at[0], at[1], at[2] + 12);
    ring.name = `${kind}:${label}`;
    ring.userData = { kind, label, at };
    const post = new THREE.Mesh(new THREE.ConeGeometry(22, 60, 12), ring.material);
    post.rotation.x = -Math.PI / 2;
    post.position.set(0, 0, 300);
    ring.add(post);
    this.world.view.layers.markers.add(ring);
    this.markers.push(ring);
  }

  // The plan's idea of robot `id`: the segment of the step in progress, or of the last one done.
  planned(id, s) {
    const plan = this.world.plan;
    if (!plan) return null;
    if (s.stepId) return { seg: plan.stepOf(id, s.stepId), running: true };
    if (s.lastDone) return { seg: plan.stepOf(id, s.lastDone), running: false };
    const r = plan.robots.find((x) => x.id === id);
    return r ? { start: r.start } : null;
  }

  // The anchored foot's world facing (radians). The plan's is what the planner expects, but the
  // master may turn a foot on its patch (re-indexing a yaw joint near its limit) where the plan
  // does not. While no step moves the robot both feet are on their reported vertices, and the
  // facing is the quarter turn (feet land square) that puts the other sole on its own vertex; a
  // swing keeps the facing its anchored foot had before it.
  anchorFacing(s, p, anchored, joints, planned) {
    const pose = s.telemetry?.pose;
    const still = !s.stepId || STILL_STEPS.has(p?.seg?.kind);
    if (still && pose?.footA && pose?.footB) {
      const v = (f) => this.world.plan.vertexMm([f.x ?? 0, f.y ?? 0, f.z ?? 0]);
      const [s0, s1] = anchored === 'A' ? [v(pose.footA), v(pose.footB)] : [v(pose.footB), v(pose.footA)];
      if (Math.hypot(s1[0] - s0[0], s1[1] - s0[1]) > 1) {
        const chain = Math.atan2(s1[1] - s0[1], s1[0] - s0[0]);
        const quarter = Math.PI / 2;
        s.facing = { anchored, theta: Math.round((chain - footYaws(joints)[anchored]) / quarter) * quarter };
      }
    }
    return s.facing?.anchored === anchored ? s.facing.theta : planned;
  }

  telemetry(id, t) {
    const s = this.state(id);
    s.telemetry = t;
    s.connected = true;
    s.frames++;
    s.mode = (t.mode ?? 'ROBOT_BOOT').replace('ROBOT_', '').toLowerCase();
    // progress counts only for the job this page started (a robot reports its last job's until then)
    if (!s.job || (t.jobId ?? 0) === s.job) {
      s.stepId = t.stepId ?? 0;
      s.lastDone = Math.max(s.lastDone, t.lastDoneStepId ?? 0);
    }
    if (this.active) this.redraw();
    this.table();
  }

  redraw() {
    const plan = this.world.plan;
    if (!plan) return;
    const poses = new Map();
    const progress = {};
    for (const r of plan.robots) progress[r.id] = this.state(r.id).lastDone;
    for (const [id, s] of this.robots) {
      const rv = this.world.robotViews.get(id);
      const t = s.telemetry;
      if (!rv || !t) continue;
      const p = this.planned(id, s);
      const anchored = footKey(t.pose?.anchored);
      const reportedFoot = anchored === 'A' ? t.pose?.footA : t.pose?.footB;
      const sole = plan.vertexMm([reportedFoot?.x ?? 0, reportedFoot?.y ?? 0, reportedFoot?.z ?? 0]);
      const before = p?.seg ? (p.running ? p.seg.before : p.seg.after) : p?.start;
      const joints = [0, 1, 2, 3, 4].map((n) => t.joints?.[n]?.positionRad ?? 0);
      const theta = this.anchorFacing(s, p, anchored, joints, before?.theta?.[anchored] ?? 0);
      poses.set(id, { anchored, sole, theta, joints, stepId: s.stepId || s.lastDone, kind: p?.seg?.kind ?? 'idle' });
      // the ghost: where the plan expects the robot once the current (or last) step is done
      const expected = p?.seg ? p.seg.after : p?.start;
      if (expected) {
        let ghost = this.ghosts.get(id);
        if (!ghost) {
          ghost = new RobotView(id, this.world.model, [...this.world.robotViews.keys()].indexOf(id), { ghost: true });
          this.ghosts.set(id, ghost);
          this.world.view.layers.ghosts.add(ghost.group);
        }
        const g = staticPose(plan, this.world.model, expected);
        ghost.setJoints(g.anchored, g.sole, g.theta, g.joints);
      }
    }
    const finished = plan.robots.every((r) => !r.segments.length || progress[r.id] >= (r.segments[r.segments.length - 1].step.id ?? 0));
    this.world.apply(plan.blockStates(progress, finished), poses);
    // the pose difference: reported soles against the expected ones (the swing foot only once it has landed)
    for (const [id, s] of this.robots) {
      const rv = this.world.robotViews.get(id), ghost = this.ghosts.get(id);
      if (!rv || !ghost || !s.telemetry) continue;
      // the swing foot counts once it is down: between moves, and while the robot realigns
      // during a move only the anchored foot has a place to be; between moves both have
      const moving = s.stepId && this.planned(id, s)?.seg?.kind === 'move';
      const anchored = rv.group.userData.anchored;
      const feet = moving ? [anchored] : ['A', 'B'];
      let worst = 0, from = null, to = null;
      for (const f of feet) {
        const a = rv.soles[f], b = ghost.soles[f];
        const d = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
        if (d > worst) { worst = d; from = a; to = b; }
      }
      s.deviation = worst;
      let line = this.world.view.layers.ghosts.getObjectByName(`deviation:${id}`);
      if (!line) {
        line = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xe03131 }));
        line.name = `deviation:${id}`;
        this.world.view.layers.ghosts.add(line);
      }
      line.visible = worst > DEVIATION_MM;
      if (line.visible) line.geometry.setFromPoints([new THREE.Vector3(...from).setZ(from[2] + 20), new THREE.Vector3(...to).setZ(to[2] + 20)]);
      line.userData = { kind: 'deviation', robot: id, mm: worst };
    }
  }

  // How far the swing foot, as last reported, is from where the plan expects it to land (mm).
  swingError(id) {
    const rv = this.world.robotViews.get(id), ghost = this.ghosts.get(id);
    if (!rv || !ghost) return 0;
    const f = rv.group.userData.anchored === 'A' ? 'B' : 'A';
    const a = rv.soles[f], b = ghost.soles[f];
    return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  }

  stepEvent(id, e) {
    const s = this.state(id);
    const plan = this.world.plan;
    const stepId = e.stepId ?? 0;
    const seg = plan?.stepOf(id, stepId);
    const what = seg ? describeStep(seg.step) : `#${stepId}`;
    const rv = this.world.robotViews.get(id);
    const where = () => {
      if (!rv) return [0, 0, 0];
      const swing = rv.group.userData.anchored === 'A' ? 'B' : 'A';
      return rv.soles[seg?.kind === 'move' ? swing : rv.group.userData.anchored].slice();
    };
    switch (e.kind) {
      case 'STEP_DONE':
        if (s.job && (e.jobId ?? 0) === s.job) (s.done ??= []).push(stepId);
        s.lastDone = Math.max(s.lastDone, stepId);
        if (s.stepId === stepId) s.stepId = 0;
        s.realigning = false;
        break;
      case 'STEP_STARTED':
        s.stepId = stepId;
        s.realigning = false;
        break;
      case 'STEP_REALIGNING':
        s.realigning = true;
        s.realignDeviation = this.swingError(id);
        this.log(`${id}: realigning ${what} (attempt ${e.attempt ?? 0}), ${s.realignDeviation.toFixed(0)} mm off`, 'realign');
        this.marker('realign', where(), `${id}/${stepId}`);
        break;
      case 'STEP_FAILED':
        this.log(`${id}: ${what} failed: ${(e.reason ?? 'FAIL_NONE').replace('FAIL_', '').toLowerCase()}`, 'fault');
        this.marker('fault', where(), `${id}/${stepId}`);
        break;
      case 'STEP_WAITING_SYNC':
        this.log(`${id}: waiting at ${what}`, 'sync');
        break;
      default:
        break;
    }
    if (this.active) this.redraw();
    this.table();
  }

  table() {
    const rows = [...this.robots.values()].sort((a, b) => a.id.localeCompare(b.id)).map((s) => {
      const bad = s.deviation > DEVIATION_MM;
      const mode = s.connected ? s.mode || 'connected' : `offline${s.error ? `: ${s.error}` : ''}`;
      return `<tr data-robot="${esc(s.id)}"><td>${esc(s.id)}</td><td class="${s.mode === 'fault' ? 'bad' : ''}">${esc(mode)}</td>` +
        `<td>${s.stepId || s.lastDone || '–'}</td><td class="${bad ? 'bad' : ''}" data-deviation="${s.deviation.toFixed(1)}">${s.deviation.toFixed(0)}</td></tr>`;
    });
    this.els.table.innerHTML = rows.join('');
  }

  summary() {
    return {
      robots: [...this.robots.values()].map(({ telemetry, ...rest }) => ({ ...rest, joints: telemetry?.joints?.length ?? 0 })),
      markers: this.markers.map((m) => m.userData),
      events: this.events.slice(),
    };
  }
}
