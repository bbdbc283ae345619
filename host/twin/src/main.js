// The page: load the robot model and plan from the server, wire the view, playback, live mode,
// editing and panels together, and expose `window.twin` (the scene graph and controls) for the
// browser tests.

import { Relay, getJSON } from './api.js';
import { Editor } from './editor.js';
import { showFigures, showLegend, showSteps } from './figures.js';
import { LiveMode } from './live.js';
import { loadMesh } from './mesh.js';
import { Plan } from './plan.js';
import { View } from './scene.js';
import { Timeline } from './timeline.js';
import { World } from './world.js';

const $ = (id) => document.getElementById(id);

function notify(text, error = false) {
  const el = $('message');
  el.textContent = text;
  el.className = error ? 'error' : '';
}

async function start() {
  const model = await getJSON('/api/model');
  if (!model) throw new Error('the server has no robot model');
  const view = new View($('view'));
  const world = new World(view, model);
  const relay = new Relay();
  let mode = 'plan';
  const current = new Map();

  const timeline = new Timeline({ play: $('play'), speed: $('speed'), scrub: $('scrub'), clock: $('clock') }, (t) => {
    if (mode !== 'plan' || !world.plan) return;
    const poses = world.showAt(t);
    for (const [id, p] of poses) current.set(id, { stepId: p.kind === 'idle' && t <= 0 ? 0 : p.stepId });
    stepsDirty = true;
  });
  let stepsDirty = false;
  view.onFrame.push((now) => {
    timeline.tick(now);
    if (stepsDirty && world.plan && mode === 'plan') { showSteps($('steps').querySelector('ul'), world.plan, current); stepsDirty = false; }
  });

  const live = new LiveMode(world, relay, {
    start: $('live-start'), pause: $('live-pause'), resume: $('live-resume'), abort: $('live-abort'),
    clear: $('live-clear'), table: $('live-robots').querySelector('tbody'), events: $('live-events'),
  });
  relay.on('step_event', (m) => {
    if (mode === 'live' && world.plan) {
      const s = live.state(m.robot);
      current.set(m.robot, { stepId: s.stepId || s.lastDone, note: m.step_event.kind === 'STEP_REALIGNING' ? 'realigning' : '' });
      showSteps($('steps').querySelector('ul'), world.plan, current);
    }
  });
  const editor = new Editor(view, model, relay, {
    save: $('save-setup'), replan: $('replan'), carry: $('carry'), name: $('setup-name'), counts: $('edit-counts'),
  }, notify);

  function showPlan(plan) {
    world.load(plan);
    showFigures($('figures').querySelector('dl'), plan);
    showLegend($('legend').querySelector('ul'), plan);
    timeline.pause();
    timeline.t = 0;
    timeline.setDuration(plan.duration);
    editor.fromPlan(plan);
    live.reset();
    if (mode === 'live') live.setActive(true);
  }

  function loadPlanJSON(json) {
    const plan = new Plan(json);
    showPlan(plan);
    return plan;
  }

  function setMode(m) {
    mode = m;
    for (const b of document.querySelectorAll('#mode-tabs button')) b.classList.toggle('on', b.dataset.mode === m);
    $('edit-panel').hidden = m !== 'edit';
    $('live-panel').hidden = m !== 'live';
    $('timeline').style.visibility = m === 'plan' ? 'visible' : 'hidden';
    editor.setActive(m === 'edit');
    for (const name of ['blocks', 'robots', 'feeds']) view.layers[name].visible = m !== 'edit';
    live.setActive(m === 'live');
    if (m === 'plan') timeline.seek(timeline.t);
  }
  for (const b of document.querySelectorAll('#mode-tabs button')) b.addEventListener('click', () => setMode(b.dataset.mode));

  relay.on('connection', (m) => {
    $('connection').textContent = m.open ? 'relay connected' : 'relay offline';
    $('connection').className = m.open ? '' : 'dim';
  });
  relay.on('plan', (m) => { loadPlanJSON(m.plan); notify('new plan loaded'); });
  relay.on('replanned', (m) => notify(`re-planned: ${m.placements} placements`));
  relay.on('saved', (m) => notify(`saved ${m.name}`));
  // the relay's own errors carry `message`; a robot's refusal carries its Error body
  relay.on('error', (m) => notify(m.message ?? `${m.robot}: ${m.error?.code ?? 'error'} (${m.error?.detail ?? ''})`, true));
  relay.connect();

  $('show-stairs').addEventListener('change', (e) => world.setStairsVisible(e.target.checked));
  $('show-voxels').addEventListener('change', (e) => world.setVoxelsVisible(e.target.checked));
  $('show-mesh').addEventListener('change', (e) => { view.layers.mesh.visible = e.target.checked; });
  $('open-json').addEventListener('change', async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    try {
      const json = JSON.parse(await file.text());
      // a Structure file (milabot voxelize) has grid and voxels at the top; wrap it as a setup
      const plan = loadPlanJSON(json.grid || json.voxels ? { version: 1, structure: json } : json);
      notify(`opened ${file.name}: ${plan.blocks.length} blocks, ${plan.voxels.length} voxels`);
      if (!plan.robots.length) setMode('edit');
    } catch (error) {
      notify(`${file.name}: ${error.message}`, true);
    }
  });
  $('open-mesh').addEventListener('change', async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    try {
      const mesh = loadMesh(view.layers.mesh, await file.arrayBuffer(), file.name);
      $('show-mesh').disabled = false;
      notify(`mesh ${file.name}: ${mesh.userData.triangles} triangles`);
    } catch (error) {
      notify(`${file.name}: ${error.message}`, true);
    }
  });

  const planJSON = await getJSON('/api/plan');
  if (planJSON) loadPlanJSON(planJSON);
  else {
    loadPlanJSON({ version: 1, structure: { grid: { pitchMm: model.pitch_mm, shape: [8, 8, 4] } } });
    notify('no plan loaded: open one, or build a setup in Edit and re-plan');
  }

  window.twin = {
    view, world, timeline, live, editor, relay,
    loadPlanJSON, setMode,
    get mode() { return mode; },
    summary() {
      return { mode, time: timeline.t, duration: timeline.duration, ended: timeline.ended, frames: view.frames, ...world.summary() };
    },
  };
  document.body.dataset.ready = 'true';
}

start().catch((error) => {
  notify(`the twin failed to start: ${error.message}`, true);
  console.error(error);
});
