// Blocks coloured by type, stairs marked temporary (translucent, hatched edges), feeds and the
// voxel grid. Everything is in millimetres, z up; voxel (i, j, k) spans
// origin + [i, i+1] x [j, j+1] x [k, k+1] pitches.

import * as THREE from 'three';

// The catalogue of host/milabot/structure.py (name: size_x, size_y, layers), used when a plan
// does not list its block types.
export const CATALOGUE = {
  '4x2x2': [2, 4, 2], '2x3x2': [2, 3, 2], '2x2x2': [2, 2, 2], '2x4': [2, 4, 1], '2x3': [2, 3, 1],
  '2x2': [2, 2, 1], '1x1': [1, 1, 1], '2x4-base': [2, 4, 1], '2x3-base': [2, 3, 1],
  '2x2-base': [2, 2, 1], '1x1-base': [1, 1, 1],
};

export const TYPE_COLOURS = {
  '4x2x2': 0x4263eb, '2x3x2': 0x15aabf, '2x2x2': 0x40c057, '2x4': 0x7950f2, '2x3': 0xe64980,
  '2x2': 0xfab005, '1x1': 0x868e96, '2x4-base': 0x91a7ff, '2x3-base': 0xfaa2c1,
  '2x2-base': 0xffe066, '1x1-base': 0xced4da,
};
export const STAIR_COLOUR = 0xff922b;
export const FEED_COLOUR = 0x12b886;

export function blockExtent(block, types = {}) {
  const t = types[block.type];
  const [sx, sy, layers] = t ? [t.sizeX, t.sizeY, t.layers] : CATALOGUE[block.type] ?? [1, 1, 1];
  return block.rotation % 2 === 0 ? [sx, sy, layers] : [sy, sx, layers];
}

export function typeColour(name) {
  if (name in TYPE_COLOURS) return TYPE_COLOURS[name];
  let h = 0;
  for (const c of name) h = (h * 31 + c.charCodeAt(0)) >>> 0;
  return new THREE.Color().setHSL((h % 360) / 360, 0.55, 0.55).getHex();
}

const materials = new Map();
function material(key, make) {
  if (!materials.has(key)) materials.set(key, make());
  return materials.get(key);
}

// One block mesh with its edges; `userData` says what it is (for the tests and picking).
export function blockMesh(block, pitch) {
  const [ex, ey, ez] = block.extent;
  const gap = 2;
  const geo = new THREE.BoxGeometry(ex * pitch - gap, ey * pitch - gap, ez * pitch - gap);
  const stair = block.role === 'stair';
  const mat = stair
    ? material('stair', () => new THREE.MeshStandardMaterial({ color: STAIR_COLOUR, transparent: true, opacity: 0.45, roughness: 0.8, depthWrite: false }))
    : material(`t:${block.type}`, () => new THREE.MeshStandardMaterial({ color: typeColour(block.type), roughness: 0.65, metalness: 0.05 }));
  const mesh = new THREE.Mesh(geo, mat);
  mesh.castShadow = !stair;
  mesh.receiveShadow = true;
  const edges = new THREE.LineSegments(
    new THREE.EdgesGeometry(geo),
    stair
      ? material('stair-edge', () => new THREE.LineDashedMaterial({ color: 0x7a3b00, dashSize: 12, gapSize: 8 }))
      : material('edge', () => new THREE.LineBasicMaterial({ color: 0x1b1f24, transparent: true, opacity: 0.35 })),
  );
  if (stair) edges.computeLineDistances();
  mesh.add(edges);
  mesh.name = `block:${block.id}`;
  mesh.userData = { kind: 'block', id: block.id, type: block.type, role: block.role, temporary: stair };
  mesh.userData.size = [ex * pitch, ey * pitch, ez * pitch];
  return mesh;
}

// Centre (mm) of a block whose minimum voxel is `origin`.
export function blockCentre(block, origin, pitch, at = block.origin) {
  return block.extent.map((e, i) => origin[i] + (at[i] + e / 2) * pitch);
}

export function feedMesh(feed, origin, pitch) {
  const g = new THREE.Group();
  const pad = new THREE.Mesh(
    new THREE.BoxGeometry(pitch * 1.6, pitch * 1.6, 6),
    material('feed', () => new THREE.MeshStandardMaterial({ color: FEED_COLOUR, roughness: 0.7 })),
  );
  pad.position.z = 3;
  const post = new THREE.Mesh(new THREE.CylinderGeometry(6, 6, pitch * 2.5, 8), pad.material);
  post.rotation.x = Math.PI / 2;
  post.position.z = pitch * 1.25;
  const flag = new THREE.Mesh(new THREE.BoxGeometry(40, 4, 26), pad.material);
  flag.position.set(20, 0, pitch * 2.3);
  g.add(pad, post, flag);
  const c = feed.cell;
  g.position.set(origin[0] + (c[0] + 0.5) * pitch, origin[1] + (c[1] + 0.5) * pitch, origin[2] + c[2] * pitch);
  g.name = `feed:${feed.id}`;
  g.userData = { kind: 'feed', id: feed.id };
  return g;
}

// All voxels as one instanced mesh of slightly shrunk wire-ish cubes.
export function voxelMesh(voxels, origin, pitch, { colour = 0x5c7cfa, opacity = 0.35, name = 'voxels' } = {}) {
  const geo = new THREE.BoxGeometry(pitch * 0.94, pitch * 0.94, pitch * 0.94);
  const mat = new THREE.MeshStandardMaterial({ color: colour, transparent: true, opacity, depthWrite: opacity > 0.9 });
  const mesh = new THREE.InstancedMesh(geo, mat, Math.max(1, voxels.length));
  mesh.count = voxels.length;
  const m = new THREE.Matrix4();
  voxels.forEach((v, n) => {
    m.makeTranslation(origin[0] + (v[0] + 0.5) * pitch, origin[1] + (v[1] + 0.5) * pitch, origin[2] + (v[2] + 0.5) * pitch);
    mesh.setMatrixAt(n, m);
  });
  mesh.instanceMatrix.needsUpdate = true;
  mesh.computeBoundingSphere();
  mesh.name = name;
  mesh.userData = { kind: 'voxels', voxels };
  return mesh;
}
