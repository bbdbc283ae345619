// Articulated robots: two feet, five joints (yaw, pitch, pitch_mid, pitch, yaw), two links and
// three carriers on leg A, drawn from the robot model (/api/model) by forward kinematics of the
// joint angles, so playback (joints by inverse kinematics of the plan's poses) and live mode
// (joints as the robot reports them) draw through the same code.

import * as THREE from 'three';
import { chainFromJoints, jointsFor, wrap } from './kinematics.js';

const UP = new THREE.Vector3(0, 1, 0);
export const ROBOT_COLOURS = [0x2d6cdf, 0xd9480f, 0x2b8a3e, 0x862e9c, 0xc2255c, 0x0b7285];
const JOINT_NAMES = ['yaw_a', 'pitch_a', 'pitch_mid', 'pitch_b', 'yaw_b'];

function rod(material, radius) {
  const m = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 1, 16), material);
  m.castShadow = true;
  return m;
}

function placeRod(mesh, p, q) {
  const a = new THREE.Vector3(...p), b = new THREE.Vector3(...q);
  const d = b.clone().sub(a);
  const len = d.length();
  mesh.position.copy(a).addScaledVector(d, 0.5);
  mesh.scale.set(1, Math.max(len, 1e-3), 1);
  if (len > 1e-6) mesh.quaternion.setFromUnitVectors(UP, d.normalize());
}

export class RobotView {
  constructor(id, model, index, { ghost = false } = {}) {
    this.id = id;
    this.model = model;
    const colour = ROBOT_COLOURS[index % ROBOT_COLOURS.length];
    const opts = ghost ? { transparent: true, opacity: 0.28, depthWrite: false } : {};
    const body = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.5, metalness: 0.2, ...opts });
    const dark = new THREE.MeshStandardMaterial({ color: 0x2a2f36, roughness: 0.6, ...opts });
    this.open = new THREE.MeshStandardMaterial({ color: 0xf2c94c, roughness: 0.5, ...opts });
    this.closed = dark;
    this.group = new THREE.Group();
    this.group.name = ghost ? `ghost:${id}` : `robot:${id}`;
    this.group.userData = { kind: ghost ? 'ghost' : 'robot', robot: id, joints: [0, 0, 0, 0, 0], jointNames: JOINT_NAMES };
    const foot = () => new THREE.Mesh(new THREE.BoxGeometry(80, 80, 16), dark);
    this.feet = { A: foot(), B: foot() };
    this.feet.A.name = 'foot_a';
    this.feet.B.name = 'foot_b';
    this.ankles = { A: rod(body, 14), B: rod(body, 14) };
    this.links = [rod(body, 16), rod(body, 16)];
    this.links[0].name = 'link_a';
    this.links[1].name = 'link_b';
    this.jointBalls = JOINT_NAMES.map((n) => {
      const s = new THREE.Mesh(new THREE.SphereGeometry(n.startsWith('yaw') ? 20 : 24, 16, 12), dark);
      s.name = n;
      return s;
    });
    this.carriers = model.carriers.map((c, k) => {
      const m = new THREE.Mesh(new THREE.CylinderGeometry(22, 14, 30, 12), this.open);
      m.name = `carrier_${k + 1}`;
      m.userData = { leg: c.leg, along: c.along };
      return m;
    });
    this.group.add(this.feet.A, this.feet.B, this.ankles.A, this.ankles.B, ...this.links, ...this.jointBalls, ...this.carriers);
    this.carrierFrames = this.carriers.map(() => ({ position: new THREE.Vector3(), side: new THREE.Vector3() }));
    this.soles = { A: [0, 0, 0], B: [0, 0, 0] };
  }

  // Draw from joint angles: `sole` (mm) of the `anchored` foot, that foot's facing `theta`.
  setJoints(anchored, sole, theta, joints, carriersClosed = []) {
    const c = chainFromJoints(this.model, anchored, sole, theta, joints);
    const psi = c.psi;
    const other = anchored === 'B' ? 'A' : 'B';
    this.soles[anchored] = c.sole0;
    this.soles[other] = c.sole1;
    const ankle = { [anchored]: c.ankle0, [other]: c.ankle1 };
    for (const f of ['A', 'B']) {
      const s = this.soles[f];
      this.feet[f].position.set(s[0], s[1], s[2] + 8);
      placeRod(this.ankles[f], s, ankle[f]);
    }
    this.feet[anchored].rotation.set(0, 0, theta);
    this.feet[other].rotation.set(0, 0, c.otherFacing);
    // link_a runs from ankle A to the middle joint whichever foot is anchored
    placeRod(this.links[0], ankle.A, c.mid);
    placeRod(this.links[1], c.mid, ankle.B);
    const at = [ankle.A, ankle.A, c.mid, ankle.B, ankle.B];
    this.jointBalls.forEach((b, n) => b.position.set(...at[n]));
    const legA = new THREE.Vector3(...c.mid).sub(new THREE.Vector3(...ankle.A));
    const side = new THREE.Vector3(-Math.sin(psi), Math.cos(psi), 0);
    this.carriers.forEach((m, k) => {
      const along = m.userData.along;
      const p = new THREE.Vector3(...ankle.A).addScaledVector(legA, along).addScaledVector(side, 34);
      m.position.copy(p);
      m.quaternion.setFromUnitVectors(UP, side.clone().negate());
      m.material = carriersClosed[k] ? this.closed : this.open;
      this.carrierFrames[k].position.copy(p).addScaledVector(side, 20);
      this.carrierFrames[k].side.copy(side);
    });
    this.group.userData.joints = joints.slice();
    this.group.userData.anchored = anchored;
    this.group.userData.soles = { A: this.soles.A.slice(), B: this.soles.B.slice() };
  }
}

// Pose of a robot in playback at time t: the soles, anchored foot, facing and the five joints.
export function playbackPose(plan, model, robot, t) {
  const at = plan.segmentAt(robot, t);
  const lift = (dz) => 40 + 0.5 * Math.abs(dz);
  if (at && at.seg.kind === 'move' && !at.idle && at.u < 1) {
    const { seg, u } = at;
    const before = seg.before;
    const swing = seg.step.move.swingFoot === 'FOOT_B' ? 'B' : 'A';
    const anchored = swing === 'A' ? 'B' : 'A';
    const p0 = plan.vertexMm(before[anchored === 'A' ? 'a' : 'b']);
    const s0 = plan.vertexMm(before[swing === 'A' ? 'a' : 'b']);
    const s1 = plan.vertexMm(seg.after[swing === 'A' ? 'a' : 'b']);
    const a0 = Math.atan2(s0[1] - p0[1], s0[0] - p0[0]);
    const a1 = Math.atan2(s1[1] - p0[1], s1[0] - p0[0]);
    const r0 = Math.hypot(s0[0] - p0[0], s0[1] - p0[1]);
    const r1 = Math.hypot(s1[0] - p0[0], s1[1] - p0[1]);
    const ang = a0 + wrap(a1 - a0) * u;
    const r = r0 + (r1 - r0) * u;
    const z = s0[2] + (s1[2] - s0[2]) * u + Math.sin(Math.PI * u) * lift(s1[2] - s0[2]);
    const sw = [p0[0] + r * Math.cos(ang), p0[1] + r * Math.sin(ang), z];
    const theta = before.theta[anchored];
    const yawSwing0 = wrap(a0 + Math.PI - before.theta[swing]);
    const sa = anchored === 'A' ? p0 : sw, sb = anchored === 'A' ? sw : p0;
    const joints = jointsFor(model, anchored, sa, sb, wrap(ang - theta), yawSwing0 * (1 - u));
    return { anchored, sole: p0, theta, joints, stepId: seg.step.id ?? 0, kind: seg.kind };
  }
  const pose = at ? (at.u >= 1 && !at.idle ? at.seg.after : at.seg.before) : robot.start;
  return staticPose(plan, model, pose, at ? at.seg.step.id ?? 0 : 0, at?.idle ? 'idle' : at?.seg.kind ?? 'idle');
}

// Joints of a robot standing still in a (plan.js) pose state.
export function staticPose(plan, model, pose, stepId = 0, kind = 'idle') {
  const anchored = pose.anchored;
  const other = anchored === 'A' ? 'B' : 'A';
  const sa = plan.vertexMm(pose.a), sb = plan.vertexMm(pose.b);
  const s0 = anchored === 'A' ? sa : sb, s1 = anchored === 'A' ? sb : sa;
  const psi = Math.atan2(s1[1] - s0[1], s1[0] - s0[0]);
  const joints = jointsFor(model, anchored, sa, sb, wrap(psi - pose.theta[anchored]), wrap(psi + Math.PI - pose.theta[other]));
  return { anchored, sole: s0, theta: pose.theta[anchored], joints, stepId, kind };
}
