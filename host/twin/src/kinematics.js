// The robot's kinematics in the twin's convention (docs/twin.md, "Kinematics").
//
// Chain from the anchored foot: sole -> ankle (ankle_height_mm up the foot normal) -> yaw ->
// pitch -> link 1 -> pitch_mid -> link 2 -> pitch -> ankle -> yaw -> other sole. A pitch angle is
// measured from the foot's normal towards the other foot, so pitch_a + pitch_mid + pitch_b = pi
// when both feet are flat on one level. Joints in telemetry are in the order
// [yaw_a, pitch_a, pitch_mid, pitch_b, yaw_b] whichever foot is anchored.
//
// The joint vector is the master's (firmware/master_wifi/core/kinematics.h, what robots report):
//   yaw_a = beta - psi_a,  yaw_b = psi_b - beta - pi
// with beta the heading of the chain plane from A towards B and psi a foot's world facing. Inside
// this file a foot's "facing yaw" is (direction from that foot towards the other) - (its facing):
// yaw_a itself for foot A, -yaw_b for foot B (`footYaws`, `jointsFor` convert).

export const HEADINGS = ['HEADING_PLUS_X', 'HEADING_PLUS_Y', 'HEADING_MINUS_X', 'HEADING_MINUS_Y'];

export function headingIndex(h) {
  if (typeof h === 'number') return h;
  const i = HEADINGS.indexOf(h ?? 'HEADING_PLUS_X');
  return i < 0 ? 0 : i;
}

export function headingAngle(h) { return headingIndex(h) * Math.PI / 2; }

export function wrap(a) {
  const t = (a + Math.PI) % (2 * Math.PI);
  return (t < 0 ? t + 2 * Math.PI : t) - Math.PI;
}

// Pitches (anchored first) that put the ankle tops at `a` and `b` (mm, [x, y, z]).
export function ik(a, b, l1, l2) {
  const du = Math.hypot(b[0] - a[0], b[1] - a[1]);
  const dz = b[2] - a[2];
  let d = Math.max(1e-6, Math.hypot(du, dz));
  const reach = d <= l1 + l2;
  d = Math.min(d, l1 + l2 - 1e-6);
  const clamp = (v) => Math.max(-1, Math.min(1, v));
  const beta = Math.acos(clamp((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d)));
  const gamma = Math.acos(clamp((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2)));
  const elev = Math.atan2(dz, du);
  const p0 = Math.PI / 2 - (elev + beta);
  const pm = Math.PI - gamma;
  return { p0, pm, p1: Math.PI - p0 - pm, reach };
}

// Points of the chain from the anchored sole `s0` along body direction `psi` (radians about z).
export function fk(model, s0, psi, p0, pm, p1) {
  const h = model.ankle_height_mm;
  const [l1, l2] = model.links_mm;
  const u = [Math.cos(psi), Math.sin(psi)];
  const dir = (ang) => [Math.sin(ang) * u[0], Math.sin(ang) * u[1], Math.cos(ang)];
  const add = (p, d, s) => [p[0] + d[0] * s, p[1] + d[1] * s, p[2] + d[2] * s];
  const ankle0 = [s0[0], s0[1], s0[2] + h];
  const mid = add(ankle0, dir(p0), l1);
  const ankle1 = add(mid, dir(p0 + pm), l2);
  const sole1 = add(ankle1, dir(p0 + pm + p1), h);
  return { sole0: s0, ankle0, mid, ankle1, sole1 };
}

// Joint vector [yaw_a, pitch_a, pitch_mid, pitch_b, yaw_b] (the master's) for soles at `sa`, `sb`
// (mm) and the two feet's facing yaws (anchored foot's first).
export function jointsFor(model, anchored, sa, sb, yawAnchor, yawOther) {
  const h = model.ankle_height_mm;
  const [l1, l2] = model.links_mm;
  const [s0, s1] = anchored === 'B' ? [sb, sa] : [sa, sb];
  const r = ik([s0[0], s0[1], s0[2] + h], [s1[0], s1[1], s1[2] + h], l1, l2);
  return anchored === 'B'
    ? [yawOther, r.p1, r.pm, r.p0, -yawAnchor]
    : [yawAnchor, r.p0, r.pm, r.p1, -yawOther];
}

// The facing yaws {A, B} of a joint vector (see the top: yaw_b is counted the other way).
export function footYaws(joints) {
  return { A: joints[0], B: -joints[4] };
}

// The chain of a joint vector drawn from the `anchored` foot's sole `sole` (mm) facing `theta`:
// the points (fk), the body direction `psi` and the other foot's facing.
export function chainFromJoints(model, anchored, sole, theta, joints) {
  const [, pa, pm, pb] = joints;
  const yaw = footYaws(joints);
  const other = anchored === 'B' ? 'A' : 'B';
  const [p0, p1] = anchored === 'B' ? [pb, pa] : [pa, pb];
  const psi = theta + yaw[anchored];
  return { ...fk(model, sole, psi, p0, pm, p1), psi, otherFacing: psi + Math.PI - yaw[other] };
}
