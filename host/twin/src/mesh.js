// The input mesh, shown for reference (toggle): an STL file, millimetres, z up, set on the floor.

import * as THREE from 'three';
import { STLLoader } from 'three/addons/loaders/STLLoader.js';

export function loadMesh(layer, buffer, name) {
  const geo = new STLLoader().parse(buffer);
  if (!geo.attributes.position || geo.attributes.position.count === 0) throw new Error(`${name} has no triangles`);
  geo.computeBoundingBox();
  const box = geo.boundingBox;
  geo.translate(0, 0, -box.min.z);
  geo.computeVertexNormals();
  const mesh = new THREE.Mesh(geo, new THREE.MeshStandardMaterial({ color: 0xadb5bd, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false }));
  mesh.name = `mesh:${name}`;
  mesh.userData = { kind: 'mesh', triangles: geo.attributes.position.count / 3 };
  layer.clear();
  layer.add(mesh);
  return mesh;
}
