// The page draws what the robot reports: kinematics.js against the master's forward kinematics
// (firmware/master_wifi/core/kinematics.cpp `forward`, restated below from its documented
// convention: yaw_a = beta - psi_a, pitch_a = s0 - s1, pitch_mid = s1 - s2, pitch_b = s2 - s3,
// yaw_b = psi_b - beta - pi). No browser: kinematics.js is a plain ES module.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { chainFromJoints, jointsFor, wrap } from '../src/kinematics.js';

const MODEL = { ankle_height_mm: 50, links_mm: [140, 140], pitch_mm: 65 };

// The master's forward(): foot B's sole point and world yaw from foot A's frame and the joints.
function masterForward(a, q) {
  const h = MODEL.ankle_height_mm, [la, lb] = MODEL.links_mm;
  const beta = a.yaw + q[0];
  const s1 = Math.PI / 2 - q[1], s2 = s1 - q[2], s3 = s2 - q[3];
  const u = la * Math.cos(s1) + lb * Math.cos(s2) + h * Math.cos(s3);
  const w = h + la * Math.sin(s1) + lb * Math.sin(s2) + h * Math.sin(s3);
  return { x: a.x + u * Math.cos(beta), y: a.y + u * Math.sin(beta), z: a.z + w, yaw: wrap(beta + Math.PI + q[4]) };
}

function rng(seed) {
  let s = seed;
  return () => { s = (s * 1103515245 + 12345) % 2147483648; return s / 2147483648; };
}

const close = (a, b, tol, what) => assert.ok(Math.abs(a - b) < tol, `${what}: ${a} vs ${b}`);
const closeAngle = (a, b, tol, what) => assert.ok(Math.abs(wrap(a - b)) < tol, `${what}: ${a} vs ${b}`);

test('a reported joint vector is drawn where the master puts the feet, whichever foot is anchored', () => {
  const r = rng(7);
  for (let n = 0; n < 200; n++) {
    const a = { x: 500 * r(), y: 500 * r(), z: 65 * Math.floor(4 * r()), yaw: (Math.PI / 2) * Math.floor(4 * r()) };
    const q = [2 * Math.PI * r() - Math.PI, 2 * r() - 0.2, 2 * r() - 1, 2 * r() - 1, 2 * Math.PI * r() - Math.PI];
    const b = masterForward(a, q);
    // anchored A: from A's sole and facing, the chain must end at B's sole, B facing b.yaw
    const fromA = chainFromJoints(MODEL, 'A', [a.x, a.y, a.z], a.yaw, q);
    [b.x, b.y, b.z].forEach((v, k) => close(fromA.sole1[k], v, 1e-6, `anchored A, sole B[${k}]`));
    closeAngle(fromA.otherFacing, b.yaw, 1e-9, 'anchored A, facing of B');
    // anchored B (foot B flat: its sole is below its ankle only when the chain ends flat)
    const flat = [...q];
    flat[3] = Math.PI - q[1] - q[2]; // pitch_a + pitch_mid + pitch_b = pi: both soles flat
    const bf = masterForward(a, flat);
    const fromB = chainFromJoints(MODEL, 'B', [bf.x, bf.y, bf.z], bf.yaw, flat);
    [a.x, a.y, a.z].forEach((v, k) => close(fromB.sole1[k], v, 1e-6, `anchored B, sole A[${k}]`));
    closeAngle(fromB.otherFacing, a.yaw, 1e-9, 'anchored B, facing of A');
  }
});

test('the joints the page plans for a stance are the ones the master computes for it', () => {
  // stance: A at (0, 0, 0) facing +x, B two pitches along +y at level 1 facing back towards A;
  // then the same with foot A turned (yaw joints non-zero on both ends)
  const p = MODEL.pitch_mm;
  for (const [facingA, facingB] of [[Math.PI / 2, -Math.PI / 2], [0, Math.PI], [Math.PI / 2, 0]]) {
    const sa = [0, 0, 0], sb = [0, 2 * p, p];
    const dir = Math.atan2(sb[1] - sa[1], sb[0] - sa[0]);
    for (const anchored of ['A', 'B']) {
      const [fa, fb] = [wrap(dir - facingA), wrap(dir + Math.PI - facingB)];
      const q = jointsFor(MODEL, anchored, sa, sb, anchored === 'A' ? fa : fb, anchored === 'A' ? fb : fa);
      // the master's convention for this stance
      closeAngle(q[0], dir - facingA, 1e-9, `${anchored}: yaw_a = beta - psi_a`);
      closeAngle(q[4], facingB - dir - Math.PI, 1e-9, `${anchored}: yaw_b = psi_b - beta - pi`);
      close(q[1] + q[2] + q[3], Math.PI, 1e-9, `${anchored}: flat soles`);
      const b = masterForward({ x: sa[0], y: sa[1], z: sa[2], yaw: facingA }, q);
      [b.x, b.y, b.z].forEach((v, k) => close(v, sb[k], 1e-6, `${anchored}: master FK of the page's joints, B[${k}]`));
      closeAngle(b.yaw, facingB, 1e-9, `${anchored}: master FK facing of B`);
    }
  }
});
