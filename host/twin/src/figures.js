// The side panels: the plan's figures (build time, throughput, counts), the legend of block
// types present (stairs marked temporary, feeds, robots) and every robot's current step.

import { FEED_COLOUR, STAIR_COLOUR, typeColour } from './blocks.js';
import { ROBOT_COLOURS } from './robots.js';
import { clock } from './timeline.js';

const hex = (c) => `#${c.toString(16).padStart(6, '0')}`;
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

export function showFigures(dl, plan) {
  const m = plan.metrics;
  const structure = plan.blocks.filter((b) => b.role === 'structure');
  const volume = plan.voxels.length * plan.pitch ** 3;
  const makespan = m.makespanS ?? plan.duration;
  const throughput = m.throughputMm3PerMin ?? (makespan ? volume / (makespan / 60) : 0);
  const rows = [
    ['build time', makespan ? clock(makespan) : '–', 'build-time'],
    ['throughput', `${Math.round(throughput).toLocaleString('en')} mm³/min`, 'throughput'],
    ['placements', m.placements ?? structure.length, 'placements'],
    ['stair blocks', m.stairsBlocks ?? plan.blocks.length - structure.length, 'stairs'],
    ['trips', m.trips ?? '–', 'trips'],
    ['robots', plan.robots.length, 'robots'],
    ['voxels', plan.voxels.length, 'voxels'],
    ['carry / trip', plan.carry || '–', 'carry'],
  ];
  if (m.boundHit) rows.push(['bound hit', m.boundHit, 'bound']);
  if ((plan.json.infeasible ?? []).length) rows.push(['infeasible', plan.json.infeasible.length, 'infeasible']);
  dl.innerHTML = rows.map(([k, v, id]) => `<dt>${k}</dt><dd data-figure="${id}">${esc(v)}</dd>`).join('');
}

export function showLegend(ul, plan) {
  const counts = new Map();
  for (const b of plan.blocks) if (b.role === 'structure') counts.set(b.type, (counts.get(b.type) ?? 0) + 1);
  const stairs = plan.blocks.filter((b) => b.role === 'stair').length;
  const items = [...counts].map(([t, n]) => `<li data-type="${esc(t)}"><span class="swatch" style="background:${hex(typeColour(t))}"></span>${esc(t)} × ${n}</li>`);
  if (stairs) items.push(`<li data-type="stair"><span class="swatch stair" style="background-color:${hex(STAIR_COLOUR)}"></span>stair (temporary) × ${stairs}</li>`);
  if (plan.feeds.length) items.push(`<li data-type="feed"><span class="swatch" style="background:${hex(FEED_COLOUR)}"></span>feed × ${plan.feeds.length}</li>`);
  plan.robots.forEach((r, n) => items.push(`<li data-type="robot"><span class="swatch" style="background:${hex(ROBOT_COLOURS[n % ROBOT_COLOURS.length])}"></span>robot ${esc(r.id)}</li>`));
  ul.innerHTML = items.join('');
}

export function describeStep(step) {
  if (!step) return 'idle';
  const k = Object.keys(step).find((x) => !['id', 'expected', 'durationMs'].includes(x)) ?? 'none';
  const a = step[k] ?? {};
  const detail = {
    move: () => (a.kind ?? 'MOVE').replace('MOVE_', '').toLowerCase(),
    pick: () => `carrier ${a.carrier ?? 0} ← block ${a.blockId ?? 0}`,
    place: () => `block ${a.blockId ?? 0} from carrier ${a.carrier ?? 0}`,
    grip: () => (a.foot ?? '').replace('FOOT_', 'foot '),
    release: () => (a.foot ?? '').replace('FOOT_', 'foot '),
    stomp: () => (a.foot ?? '').replace('FOOT_', 'foot '),
    waitSync: () => `token ${a.token ?? 0}`,
  }[k];
  return `#${step.id ?? 0} ${k}${detail ? ' ' + detail() : ''}`;
}

export function showSteps(ul, plan, current) {
  ul.innerHTML = plan.robots.map((r) => {
    const c = current.get(r.id) ?? {};
    const seg = c.stepId ? plan.stepOf(r.id, c.stepId) : null;
    return `<li data-robot="${esc(r.id)}"><b>${esc(r.id)}</b> ${esc(seg ? describeStep(seg.step) : 'idle')}${c.note ? ` <i>${esc(c.note)}</i>` : ''}</li>`;
  }).join('');
}
